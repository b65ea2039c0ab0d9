# loom::command_line: how loom's host programs read their command line (CLI11),
# header-only. Programs only (platform/programs, sim/programs).
add_library(loom_command_line INTERFACE)
add_library(loom::command_line ALIAS loom_command_line)
target_include_directories(loom_command_line INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(loom_command_line INTERFACE loom::cli11)
