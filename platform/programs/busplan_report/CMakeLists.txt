# loom::busplan_report: the bus plan as a table and as JSON, header-only, for the host programs
# that print the plan they use (loom-busplan, loom-panda). Programs only: it uses nlohmann-json.
add_library(loom_busplan_report INTERFACE)
add_library(loom::busplan_report ALIAS loom_busplan_report)
target_include_directories(loom_busplan_report INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(loom_busplan_report INTERFACE loom::busplan loom::json)
