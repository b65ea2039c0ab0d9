# loom-replay: replay data (docs/replay.md) from any trajectory CSV with t_s, q1..q7 columns
# (loom-sim --log over vcan, where the controller runs in another process). Host-only.
# (sim/replay comes after sim/programs in folder order: test for what it needs.)
if(LOOM_BARE_METAL OR NOT TARGET loom::controller)
  return()
endif()
add_executable(loom-replay main.cpp)
target_link_libraries(loom-replay PRIVATE loom::sim_replay loom::panda)
target_compile_options(loom-replay PRIVATE -Wall -Wextra)
install(TARGETS loom-replay RUNTIME DESTINATION bin OPTIONAL)
