add_library(stride_hybrid
  src/cvode_backend.cpp
  src/guard_monitor.cpp
  src/hybrid_system.cpp
  src/odeint_backend.cpp
  src/port_hamiltonian.cpp
  src/simulator.cpp
  src/trajectory.cpp)
add_library(Stride::hybrid ALIAS stride_hybrid)
set_target_properties(stride_hybrid PROPERTIES EXPORT_NAME hybrid OUTPUT_NAME stride_hybrid)
target_include_directories(stride_hybrid PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(stride_hybrid
  PUBLIC Eigen3::Eigen
  PRIVATE stride_warnings Boost::headers
          SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunmatrixband
          SUNDIALS::sunmatrixsparse SUNDIALS::sunlinsoldense SUNDIALS::sunlinsolband
          SUNDIALS::sunlinsolklu SUNDIALS::sunnonlinsolfixedpoint)
install(TARGETS stride_hybrid EXPORT StrideTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# Boost 1.74's uBLAS (used by odeint's rosenbrock4) calls std::allocator::construct, which
# C++20 removed; this one translation unit is compiled as C++17 (it includes no C++20 header).
set_source_files_properties(src/odeint_backend.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")
