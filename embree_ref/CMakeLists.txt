# isect::embree_ref — the Embree oracle: the same primitives as Embree scenes (docs/embree.md).
add_library(isect_embree_ref STATIC src/handles.cpp src/scene.cpp src/trace.cpp src/callbacks.cpp)
target_include_directories(isect_embree_ref PUBLIC include PRIVATE src)
target_link_libraries(isect_embree_ref PUBLIC isect_kernels isect_dispatch isect_reference embree TBB::tbb)
