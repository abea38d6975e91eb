# isect::report — the speed–accuracy report (`isect report`, `isect tradeoff`): the campaign over
# every part, the derived tables (frontiers, recommendations), Markdown, and the plots drawn by
# scripts/render_report.py, which is compiled in so that an installed isect needs no source tree.
set(ISECT_RENDER_SCRIPT ${PROJECT_SOURCE_DIR}/scripts/render_report.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ISECT_RENDER_SCRIPT})
file(READ ${ISECT_RENDER_SCRIPT} ISECT_RENDER_SCRIPT_TEXT)
configure_file(src/render_script.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/render_script.cpp @ONLY)

add_library(isect_report STATIC src/campaign.cpp src/derive.cpp src/analysis.cpp src/markdown.cpp src/plots.cpp
            ${CMAKE_CURRENT_BINARY_DIR}/render_script.cpp)
target_include_directories(isect_report PUBLIC include)
target_link_libraries(isect_report PUBLIC isect_campaign isect_perf nlohmann_json::nlohmann_json TBB::tbb)
