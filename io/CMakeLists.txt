# isect::io — scene JSON, rays CSV, float formatting that round-trips.
add_library(isect_io STATIC src/io.cpp)
target_include_directories(isect_io PUBLIC include)
target_link_libraries(isect_io PUBLIC isect_kernels isect_dispatch nlohmann_json::nlohmann_json)
