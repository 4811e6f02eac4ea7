cmake_minimum_required(VERSION 3.25)
project(Stride VERSION 0.1.0 DESCRIPTION "Hybrid dynamical systems and walking-robot stability"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_SHARED_LIBS "Build Stride's libraries as shared libraries" ON)
option(STRIDE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(STRIDE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(STRIDE_BUILD_APPS "Build the stride command line program" ON)
option(STRIDE_WERROR "Treat warnings in Stride's own code as errors" ON)

include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(Boost 1.70 REQUIRED)
find_package(NLopt 2.7 REQUIRED)

# Warnings for Stride's own targets (third-party headers come in as SYSTEM includes).
# -Wno-restrict: GCC 12 false positive on string concatenation (GCC bug 105329).
add_library(stride_warnings INTERFACE)
target_compile_options(stride_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-restrict $<$<BOOL:${STRIDE_WERROR}>:-Werror>)
install(TARGETS stride_warnings EXPORT StrideTargets)

if(STRIDE_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(hybrid)
add_subdirectory(models)
add_subdirectory(analysis)
add_subdirectory(studies)
if(STRIDE_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(STRIDE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
add_subdirectory(examples)
if(STRIDE_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# --- package ---------------------------------------------------------------------------
include(CMakePackageConfigHelpers)
set(STRIDE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Stride)
install(EXPORT StrideTargets NAMESPACE Stride:: DESTINATION ${STRIDE_CMAKE_DIR})
configure_package_config_file(cmake/StrideConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/StrideConfig.cmake INSTALL_DESTINATION ${STRIDE_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/StrideConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/StrideConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/StrideConfigVersion.cmake
        DESTINATION ${STRIDE_CMAKE_DIR})
