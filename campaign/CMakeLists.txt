# isect::campaign — agreement campaigns (kernel vs exact reference vs Embree), JSON results, merge.
add_library(isect_campaign STATIC src/fuzz.cpp src/leaks.cpp src/sphere_sweep.cpp src/checkpoint.cpp src/extremes.cpp
            src/reintersect.cpp)
target_include_directories(isect_campaign PUBLIC include)
target_link_libraries(isect_campaign PUBLIC isect_dispatch isect_reference isect_raygen isect_embree_ref isect_io
                      nlohmann_json::nlohmann_json TBB::tbb)

# The sphere error sweeps of docs/quadric.md (scripts/update-quadric-doc.sh).
add_executable(isect-sphere-sweep tools/sphere_sweep_main.cpp)
target_link_libraries(isect-sphere-sweep PRIVATE isect_campaign)
