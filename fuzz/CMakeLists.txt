# libFuzzer targets (docs/reliability.md). Configure with clang and the sanitizers on every library,
# e.g. the `fuzz` preset:
#   CMAKE_CXX_COMPILER=clang++-14
#   CMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
# Each target adds -fsanitize=fuzzer at link time, which brings libFuzzer's main().
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ISECT_BUILD_FUZZERS needs clang (libFuzzer); configure with the `fuzz` preset "
                      "or CMAKE_CXX_COMPILER=clang++-14 (package clang-14 and libclang-rt-14-dev)")
endif()

# What the targets share: input decoding and the family checks against the exact reference.
add_library(isect_fuzz_common STATIC src/family_check.cpp)
target_include_directories(isect_fuzz_common PUBLIC src)
target_link_libraries(isect_fuzz_common PUBLIC isect_dispatch isect_reference isect_io isect_embree_ref)

# Tiny meshes that scene JSON inputs may name with a relative "file" path.
set(ISECT_FUZZ_MESH_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

set(ISECT_FUZZ_TARGETS fuzz_box fuzz_triangle fuzz_quadric fuzz_watertight fuzz_rays_csv fuzz_scene_json fuzz_off fuzz_obj fuzz_ply)
foreach(name IN LISTS ISECT_FUZZ_TARGETS)
  add_executable(${name} src/${name}.cpp)
  target_link_libraries(${name} PRIVATE isect_fuzz_common)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE ISECT_FUZZ_MESH_DIR="${ISECT_FUZZ_MESH_DIR}")
  # The committed corpus replays as a test: every file must pass the target's checks.
  add_test(NAME FuzzCorpus_${name}
           COMMAND ${name} -runs=0 -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=25
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(FuzzCorpus_${name} PROPERTIES TIMEOUT 300)
endforeach()
target_link_libraries(fuzz_watertight PRIVATE isect_raygen)
# The watertight target can fail: with the Moller variants swapped in (no leak promise) its corpus
# has rays that escape through a vertex of the tessellated cube.
add_test(NAME FuzzWatertightFindsMollerLeaks
         COMMAND fuzz_watertight -runs=0 -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/expected-
                 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/fuzz_watertight)
set_tests_properties(FuzzWatertightFindsMollerLeaks PROPERTIES ENVIRONMENT ISECT_FUZZ_LEAKY=1
                     PASS_REGULAR_EXPRESSION "fuzz_watertight: leak: the ray from the centre escapes \\[kernel=triangle.moller" TIMEOUT 300)

# Writes the seed corpus (scripts/fuzz-long.sh --seeds, docs/reliability.md): cases from the ray
# distributions and frozen regression cases, encoded the way the targets decode them.
add_executable(fuzz_make_seeds src/make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE isect_fuzz_common isect_raygen)
