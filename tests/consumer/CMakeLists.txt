# A downstream project that uses an installed Stride through find_package.
cmake_minimum_required(VERSION 3.25)
project(stride_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(Stride 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE Stride::hybrid Stride::models Stride::analysis Stride::studies)
