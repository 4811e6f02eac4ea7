add_library(stride_models
  src/classic/bouncing_ball.cpp
  src/classic/impact_chain.cpp
  src/classic/rimless_wheel.cpp
  src/registry.cpp)
add_library(Stride::models ALIAS stride_models)
set_target_properties(stride_models PROPERTIES EXPORT_NAME models OUTPUT_NAME stride_models)
target_include_directories(stride_models PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(stride_models PUBLIC stride_hybrid PRIVATE stride_warnings)
install(TARGETS stride_models EXPORT StrideTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
