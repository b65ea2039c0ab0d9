# sim/replay: what a replay page needs of a Panda run (host-only): the run's scene, collision
# model and sampled state, with the commanded trajectory's limit ratios, as JSON beside its CSV
# (format: docs/replay.md). scripts/replay turns such files into one HTML page.
if(LOOM_BARE_METAL OR NOT TARGET loom::controller)
  return()
endif()
loom_sim_library(loom_sim_replay sim_replay SOURCES src/controller_replay.cpp src/replay_recorder.cpp
  DEPS loom::controller loom::panda loom::sim_scene loom::core)
