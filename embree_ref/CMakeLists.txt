# isect::embree_ref — the Embree oracle: the same primitives as Embree scenes (docs/embree.md).
file(GLOB ISECT_EMBREE_REF_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(isect_embree_ref STATIC ${ISECT_EMBREE_REF_SOURCES})
target_include_directories(isect_embree_ref PUBLIC include PRIVATE src)
target_link_libraries(isect_embree_ref PUBLIC isect_kernels isect_dispatch isect_reference embree TBB::tbb)
