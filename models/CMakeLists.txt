# Every model family is a folder of src/ (classic/, multibody/, control/, ...); new files are
# picked up when CMake re-runs.
file(GLOB STRIDE_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/*/*.cpp)
add_library(stride_models ${STRIDE_MODEL_SOURCES})
add_library(Stride::models ALIAS stride_models)
set_target_properties(stride_models PROPERTIES EXPORT_NAME models OUTPUT_NAME stride_models)
target_include_directories(stride_models PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(stride_models PUBLIC stride_hybrid PRIVATE stride_warnings Boost::headers)
install(TARGETS stride_models EXPORT StrideTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
