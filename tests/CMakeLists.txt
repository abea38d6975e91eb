# Every tests/*_test.cpp is one GoogleTest executable, registered with ctest test by test.
include(GoogleTest)
file(GLOB ISECT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src IN LISTS ISECT_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  # GoogleTest macros inside if/else trip GCC 12's -Wdangling-else.
  target_compile_options(${name} PRIVATE -Wno-dangling-else)
  if(name STREQUAL "scalar_o3_test")
    # The scalar entry points as a -O3 user build compiles them, whatever this build's type.
    target_compile_options(${name} PRIVATE -O3)
  endif()
  target_link_libraries(${name} PRIVATE isect_report isect_perf isect_campaign isect_io isect_embree_ref isect_reference isect_raygen
                        isect_dispatch GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE ISECT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             ISECT_CLI_PATH="$<TARGET_FILE:isect>")
  add_dependencies(${name} isect)
  if(name STREQUAL "perf_test")
    # Its timer tests compare durations: they run with nothing else beside them.
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()

# find_package(isect) after cmake --install, from a separate consumer project.
# The consumer is compiled with this build's flags (a sanitizer build's library needs its runtime).
add_test(NAME InstallConsumer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/run.sh ${PROJECT_BINARY_DIR}
         ${CMAKE_CURRENT_SOURCE_DIR}/install "${CMAKE_CXX_FLAGS}")
set_tests_properties(InstallConsumer PROPERTIES TIMEOUT 300)

# The suite as a machine without AVX-512 (or without AVX2) runs it: the wider ISAs skip visibly.
foreach(cap avx2 sse4)
  add_test(NAME BoxKernelsMaxIsa_${cap} COMMAND box_kernels_test)
  set_tests_properties(BoxKernelsMaxIsa_${cap} PROPERTIES ENVIRONMENT ISECT_MAX_ISA=${cap} TIMEOUT 300)
endforeach()

# simd_lanes_test compares the lane operations of every width: one object per ISA, with its flags.
foreach(isa RANGE 0 3)
  add_library(isect_lanes_${isa} OBJECT simd_lanes/lanes_isa.cpp)
  target_compile_definitions(isect_lanes_${isa} PRIVATE LANES_ISA=${isa})
  target_compile_options(isect_lanes_${isa} PRIVATE ${ISECT_ISA_FLAGS_${isa}})
  target_link_libraries(isect_lanes_${isa} PRIVATE isect_kernels)
  target_sources(simd_lanes_test PRIVATE $<TARGET_OBJECTS:isect_lanes_${isa}>)
endforeach()
