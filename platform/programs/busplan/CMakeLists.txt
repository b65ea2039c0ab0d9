# loom-busplan (host program) and the host-only plan report used by it and the controller.
add_library(loom_busplan_report INTERFACE)
add_library(loom::busplan_report ALIAS loom_busplan_report)
target_include_directories(loom_busplan_report INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(loom_busplan_report INTERFACE loom::busplan loom::json)
add_executable(loom-busplan main.cpp)
target_link_libraries(loom-busplan PRIVATE loom_busplan_report loom::panda_bus_plan loom::command_line)
