find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(GoogleTest)

# One executable per source folder; the tree mirrors the library's.
function(stride_add_test_executable name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE Stride::models Stride::analysis Stride::studies stride_warnings GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

stride_add_test_executable(hybrid_tests
  hybrid/autodiff_test.cpp
  hybrid/dual_test.cpp
  hybrid/bouncing_ball_test.cpp
  hybrid/event_semantics_test.cpp
  hybrid/observer_test.cpp
  hybrid/edge_cases_test.cpp
  hybrid/cvode_roberts_test.cpp
  hybrid/port_hamiltonian_test.cpp
  hybrid/system_test.cpp)
# Tests of model families live in tests/models/<family>/ and are picked up automatically.
file(GLOB STRIDE_MODEL_FAMILY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/models/*/*_test.cpp)
stride_add_test_executable(models_tests
  models/impact_chain_test.cpp models/parameters_test.cpp ${STRIDE_MODEL_FAMILY_TESTS})
target_link_libraries(models_tests PRIVATE nlohmann_json::nlohmann_json)
# Studies (one per paper): their numbers, from tests/studies/*_test.cpp.
file(GLOB STRIDE_STUDY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/studies/*_test.cpp)
if(STRIDE_STUDY_TESTS)
  stride_add_test_executable(studies_tests ${STRIDE_STUDY_TESTS})
endif()
stride_add_test_executable(analysis_tests
  analysis/basin_test.cpp
  analysis/continuation_test.cpp
  analysis/derivative_free_test.cpp
  analysis/nonlinear_program_test.cpp
  analysis/orbit_test.cpp
  analysis/parallel_test.cpp
  analysis/poincare_test.cpp
  analysis/sampling_test.cpp)

# find_package(Stride) from a separate project against an installed copy.
add_test(NAME package.find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSTRIDE_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(package.find_package_consumer PROPERTIES TIMEOUT 600)
