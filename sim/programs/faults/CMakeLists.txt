# loom-faults: the fault campaign's table (or --json), host-only.
if(LOOM_BARE_METAL OR NOT TARGET loom::sim_faults)
  return()
endif()
add_executable(loom-faults main.cpp)
target_link_libraries(loom-faults PRIVATE loom::sim_faults loom::command_line)
target_compile_options(loom-faults PRIVATE -Wall -Wextra)
# OPTIONAL: the aarch64 preset leaves sim/programs out of "all" (see
# ../CMakeLists.txt); `cmake --install` then skips loom-faults unless built by name.
install(TARGETS loom-faults RUNTIME DESTINATION bin OPTIONAL)
