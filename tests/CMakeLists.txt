# Every tests/*_test.cpp is one GoogleTest executable, registered with ctest test by test.
include(GoogleTest)
file(GLOB ISECT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src IN LISTS ISECT_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE isect_campaign isect_io isect_embree_ref isect_reference isect_raygen
                        isect_dispatch GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE ISECT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             ISECT_CLI_PATH="$<TARGET_FILE:isect>")
  add_dependencies(${name} isect)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
