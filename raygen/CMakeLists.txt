# isect::raygen — reproducible ray distributions (counter-based, from (seed, index)).
add_library(isect_raygen STATIC src/raygen.cpp)
target_include_directories(isect_raygen PUBLIC include)
target_link_libraries(isect_raygen PUBLIC isect_kernels)
