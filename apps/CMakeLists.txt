# The `stride` command line program: `stride simulate`, `report`, `models`, `orbit`, `floquet`,
# `basin`, `continue`.
find_package(tomlplusplus 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 2 CONFIG REQUIRED)

add_executable(stride_cli
  main.cpp
  analysis_commands.cpp
  analysis_output.cpp
  basin_command.cpp
  claims.cpp
  command_line.cpp
  commands.cpp
  help_text.cpp
  json.cpp
  output.cpp
  python_script.cpp
  report.cpp
  report_stability.cpp
  run.cpp
  mpi_basin.cpp
  scenario.cpp
  scenario_analysis.cpp
  scenario_solver.cpp
  scenario_toml.cpp
  stability.cpp
  study.cpp
  render_bauer.cpp
  render_bauer_structure.cpp
  render_farrell.cpp
  render_hzd.cpp
  render_swing.cpp
  render_vslip.cpp
  structure_command.cpp
  structure_result.cpp
  study_registry.cpp)
set_target_properties(stride_cli PROPERTIES OUTPUT_NAME stride)
target_link_libraries(stride_cli PRIVATE Stride::studies tomlplusplus::tomlplusplus
                                         CLI11::CLI11 nlohmann_json::nlohmann_json stride_warnings)
# Optional MPI (Debian's OpenMPI: libopenmpi-dev, openmpi-bin): `stride basin` under mpirun
# spreads the samples over the ranks. The library stays MPI-free; only mpi_basin.cpp uses it.
option(STRIDE_ENABLE_MPI "Build `stride basin` with MPI support when OpenMPI is found" ON)
if(STRIDE_ENABLE_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(STRIDE_ENABLE_MPI AND MPI_CXX_FOUND)
  message(STATUS "stride: MPI support for `stride basin` (MPI ${MPI_CXX_VERSION})")
  target_compile_definitions(stride_cli PRIVATE STRIDE_WITH_MPI OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
  target_link_libraries(stride_cli PRIVATE MPI::MPI_CXX)
  set(STRIDE_CLI_HAS_MPI ON)
else()
  message(STATUS "stride: no MPI found, `stride basin` runs in one process")
  set(STRIDE_CLI_HAS_MPI OFF)
endif()

# Where `stride report` finds the shipped scenarios/ and scripts/ without arguments. The
# installed copies (share/stride, below) are the fallback when the source tree is gone.
target_compile_definitions(stride_cli PRIVATE
  STRIDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STRIDE_INSTALL_DATADIR="${CMAKE_INSTALL_DATADIR}/stride"
  STRIDE_VERSION="${PROJECT_VERSION}")

install(TARGETS stride_cli RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios DESTINATION ${CMAKE_INSTALL_DATADIR}/stride
        FILES_MATCHING PATTERN "*.toml" PATTERN "*.json")
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/render_report.py ${PROJECT_SOURCE_DIR}/scripts/plot_basin.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/stride/scripts)

if(STRIDE_BUILD_TESTS)
  # The top level enables testing only after adding apps/, so enable it here as well for the
  # CTestTestfile of this directory to be generated.
  enable_testing()
  add_subdirectory(tests)
endif()
# GCC 12 false positive on Eigen's empty vector in copied option structs (see studies/CMakeLists.txt).
set_source_files_properties(study_registry.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
