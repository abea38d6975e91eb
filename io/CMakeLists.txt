# isect::io — scene JSON, rays CSV, trace-result writers, float text that round-trips.
add_library(isect_io STATIC src/error.cpp src/float_text.cpp src/rays_csv.cpp src/scene_json.cpp
                            src/trace_output.cpp src/describe.cpp)
add_library(isect::io ALIAS isect_io)
target_include_directories(isect_io PUBLIC include)
target_link_libraries(isect_io PUBLIC isect_kernels isect_dispatch nlohmann_json::nlohmann_json)
