# sim/arm: loom::sim, the simulated Panda (dynamics + virtual drives on CAN buses). Host-only.
if(LOOM_BARE_METAL)
  return()
endif()
loom_sim_library(loom_sim sim SOURCES src/simulated_arm.cpp
  DEPS loom::sim_dynamics loom::sim_drives loom::sim_scene loom::panda_bus_plan loom::busplan loom::can loom::core)
