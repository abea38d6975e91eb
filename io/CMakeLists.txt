# isect::io — scene JSON, rays CSV, trace-result writers, float text that round-trips.
file(GLOB ISECT_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(isect_io STATIC ${ISECT_IO_SOURCES})
add_library(isect::io ALIAS isect_io)
target_include_directories(isect_io PUBLIC include)
target_link_libraries(isect_io PUBLIC isect_kernels isect_dispatch nlohmann_json::nlohmann_json)
