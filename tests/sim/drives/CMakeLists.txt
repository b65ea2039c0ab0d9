# Tests of the virtual CiA 402 drive (sim/drives) frame by frame, without the arm or bus timing.
if(LOOM_BARE_METAL OR NOT TARGET loom::sim_drives)
  return()
endif()
loom_add_doctest(test_sim_drives_setpoint_order SOURCES setpoint_order_test.cpp LIBS loom::sim_drives)
