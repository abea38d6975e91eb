cmake_minimum_required(VERSION 3.25)
project(isect VERSION 0.1.0 DESCRIPTION "SIMD ray-intersection kernels cross-validated against Embree" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ISECT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ISECT_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(ISECT_BUILD_TOOLS "Build the reference, oracle, campaign libraries and the isect CLI" ON)
option(ISECT_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only; see docs/reliability.md)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Floating-point contraction would fuse a*b+c where a kernel did not write an FMA and break
# watertightness and bit-identity across widths: off everywhere.
add_compile_options(-ffp-contract=off -Wall -Wextra)

find_package(glm REQUIRED)

include(GNUInstallDirs)
add_subdirectory(kernels)

if(ISECT_BUILD_TOOLS)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(GMP REQUIRED IMPORTED_TARGET gmp gmpxx)
  pkg_check_modules(MPFR REQUIRED IMPORTED_TARGET mpfr)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(TBB REQUIRED)
  find_package(embree 3 REQUIRED)
  add_subdirectory(reference)
  add_subdirectory(raygen)
  add_subdirectory(io)
  add_subdirectory(embree_ref)
  add_subdirectory(campaign)
  add_subdirectory(perf)
  add_subdirectory(report)
  add_subdirectory(cli)
endif()

if(ISECT_BUILD_TESTS AND ISECT_BUILD_TOOLS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(ISECT_BUILD_FUZZERS AND ISECT_BUILD_TOOLS)
  enable_testing()
  add_subdirectory(fuzz)
endif()

if(ISECT_BUILD_BENCHMARKS AND ISECT_BUILD_TOOLS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()

# find_package(isect) after cmake --install: isect::kernels (headers) and isect::dispatch.
include(CMakePackageConfigHelpers)
install(EXPORT isectTargets NAMESPACE isect:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/isect)
configure_package_config_file(cmake/isectConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/isectConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/isect)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/isectConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/isectConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/isectConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/isect)
