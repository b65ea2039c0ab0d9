# sim/faults: the fault campaign -- the Panda controller and the
# simulated arm in lockstep on the in-process virtual bus, driven through bus,
# drive, hostile-input, bad-command and process faults with the safety
# invariants checked every cycle. Host-only (the case list and its reports
# allocate; the per-cycle path does not).
if(LOOM_BARE_METAL OR NOT TARGET loom::controller OR NOT TARGET loom::sim)
  return()
endif()
# The campaign library serves the campaign tests and loom-faults (tests/sim);
# where neither is built it is built only on request.
if("sim" IN_LIST LOOM_TEST_LABELS_NOT_BUILT)
  set_property(DIRECTORY PROPERTY EXCLUDE_FROM_ALL ON)
endif()
loom_sim_library(loom_sim_faults sim_faults SOURCES src/invariants.cpp src/harness.cpp src/campaign.cpp src/case_recorder.cpp
  DEPS loom::sim loom::sim_replay loom::controller loom::canopen loom::cia402 loom::can loom::core)
