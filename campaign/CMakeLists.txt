# isect::campaign — agreement campaigns (kernel vs exact reference vs Embree), JSON results, merge.
add_library(isect_campaign STATIC src/fuzz.cpp src/leaks.cpp)
target_include_directories(isect_campaign PUBLIC include)
target_link_libraries(isect_campaign PUBLIC isect_dispatch isect_reference isect_raygen isect_embree_ref isect_io
                      nlohmann_json::nlohmann_json TBB::tbb)
