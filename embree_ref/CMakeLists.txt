# isect::embree_ref — the Embree oracle: the same primitives as Embree scenes.
add_library(isect_embree_ref STATIC src/embree_ref.cpp)
target_include_directories(isect_embree_ref PUBLIC include)
target_link_libraries(isect_embree_ref PUBLIC isect_kernels embree TBB::tbb)
