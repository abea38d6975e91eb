# isect — the command-line tool. Every cli/src/*.cpp is part of it; subcommands are listed in
# cli/src/main.cpp (kCommands).
file(GLOB ISECT_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_executable(isect ${ISECT_CLI_SOURCES})
target_compile_definitions(isect PRIVATE ISECT_VERSION="${PROJECT_VERSION}")
target_link_libraries(isect PRIVATE isect_report isect_campaign isect_perf isect_io isect_dispatch nlohmann_json::nlohmann_json)
install(TARGETS isect RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
