# Stride::studies: one paper study each (validated options in, a plain result struct out), on
# top of the models and the analysis layer. No Markdown, JSON, CLI or process types in here:
# apps/ renders the results.
add_library(stride_studies
  src/claim.cpp
  src/text.cpp
  src/solver.cpp
  src/stability.cpp
  src/slip_analysis.cpp
  src/hzd_study.cpp
  src/hzd_verification.cpp
  src/farrell_verification.cpp
  src/farrell_gait_solve.cpp
  src/farrell_study.cpp
  src/farrell_claims.cpp
  src/bauer_study.cpp
  src/bauer_claims.cpp
  src/bauer_structure.cpp
  src/bauer_structure_study.cpp
  src/bauer_structure_checkpoint.cpp
  src/bauer_structure_table.cpp
  src/visser_vslip.cpp
  src/visser_swing.cpp
  src/visser_sweeps.cpp
  src/visser_options.cpp
  src/study_options.cpp)
add_library(Stride::studies ALIAS stride_studies)
set_target_properties(stride_studies PROPERTIES EXPORT_NAME studies OUTPUT_NAME stride_studies)
target_include_directories(stride_studies PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(stride_studies PUBLIC stride_models stride_analysis PRIVATE stride_warnings)
install(TARGETS stride_studies EXPORT StrideTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# GCC 12 reports Eigen's empty atol_vector inside a default-constructed SimulatorOptions as
# maybe-uninitialized when the schema copies option structs (a false positive, GCC bug 105562).
set_source_files_properties(src/study_options.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
