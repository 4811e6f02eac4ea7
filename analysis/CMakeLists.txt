add_library(stride_analysis
  src/basin.cpp
  src/basin_checkpoint.cpp
  src/checkpoint_io.cpp
  src/continuation.cpp
  src/derivative_free.cpp
  src/kinsol_orbit.cpp
  src/nonlinear_program.cpp
  src/parallel.cpp
  src/periodic_orbit.cpp
  src/poincare.cpp
  src/sampling.cpp
  src/variational.cpp)
add_library(Stride::analysis ALIAS stride_analysis)
set_target_properties(stride_analysis PROPERTIES EXPORT_NAME analysis OUTPUT_NAME stride_analysis)
target_include_directories(stride_analysis PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(stride_analysis PUBLIC stride_hybrid
  PRIVATE stride_warnings SUNDIALS::kinsol SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense NLopt::nlopt)
install(TARGETS stride_analysis EXPORT StrideTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
