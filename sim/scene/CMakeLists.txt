# sim/scene: boxes and cubby shelves from a scene file, arm-vs-scene contact events (host-only).
if(LOOM_BARE_METAL)
  return()
endif()
loom_sim_library(loom_sim_scene sim_scene SOURCES src/scene.cpp DEPS loom::sim_dynamics loom::panda)
