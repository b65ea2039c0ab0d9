# loom-sim: the simulated Panda on SocketCAN interfaces or in-process with a built-in master (host-only, Linux).
if(LOOM_BARE_METAL OR NOT TARGET loom::socketcan)
  return()
endif()
add_executable(loom-sim main.cpp virtual_master.cpp)
target_link_libraries(loom-sim PRIVATE loom::sim loom::socketcan loom::command_line)
target_compile_options(loom-sim PRIVATE -Wall -Wextra)
