# isect::campaign — fuzz campaigns (kernel vs exact vs Embree), timing harness, JSON results.
add_library(isect_campaign STATIC src/campaign.cpp)
target_include_directories(isect_campaign PUBLIC include)
target_link_libraries(isect_campaign PUBLIC isect_dispatch isect_reference isect_raygen isect_embree_ref isect_io TBB::tbb)
