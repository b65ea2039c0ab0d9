# loom-busplan (host program); its table and JSON: ../busplan_report.
add_executable(loom-busplan main.cpp)
target_link_libraries(loom-busplan PRIVATE loom::busplan_report loom::panda_bus_plan loom::command_line)
