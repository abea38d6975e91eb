# A consumer of an installed isect: find_package(isect) and link isect::dispatch.
cmake_minimum_required(VERSION 3.25)
project(isect_consumer CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(isect REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE isect::dispatch)
