# The `stride` command line program: `stride simulate`, `stride report`, `stride models`.
find_package(tomlplusplus 3 REQUIRED)

add_executable(stride_cli
  main.cpp
  claims.cpp
  json.cpp
  output.cpp
  report.cpp
  run.cpp
  scenario.cpp)
set_target_properties(stride_cli PROPERTIES OUTPUT_NAME stride)
target_link_libraries(stride_cli PRIVATE Stride::models Stride::analysis tomlplusplus::tomlplusplus
                                         stride_warnings)
# Where `stride report` finds the shipped scenarios/ and scripts/ without arguments. The
# installed copies (share/stride, below) are the fallback when the source tree is gone.
target_compile_definitions(stride_cli PRIVATE
  STRIDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STRIDE_INSTALL_DATADIR="${CMAKE_INSTALL_DATADIR}/stride"
  STRIDE_VERSION="${PROJECT_VERSION}")

install(TARGETS stride_cli RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios DESTINATION ${CMAKE_INSTALL_DATADIR}/stride
        FILES_MATCHING PATTERN "*.toml")
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/render_report.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/stride/scripts)

if(STRIDE_BUILD_TESTS)
  # The top level enables testing only after adding apps/, so enable it here as well for the
  # CTestTestfile of this directory to be generated.
  enable_testing()
  add_subdirectory(tests)
endif()
