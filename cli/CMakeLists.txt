add_executable(isect src/main.cpp)
target_link_libraries(isect PRIVATE isect_campaign isect_io isect_dispatch)
install(TARGETS isect RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
