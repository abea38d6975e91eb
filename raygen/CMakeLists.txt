# isect::raygen — reproducible ray distributions (counter-based, from (seed, index)).
file(GLOB ISECT_RAYGEN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(isect_raygen STATIC ${ISECT_RAYGEN_SOURCES})
target_include_directories(isect_raygen PUBLIC include)
target_link_libraries(isect_raygen PUBLIC isect_kernels)
