# Tests of the fault campaign (sim/faults): every case with its expected
# outcome and the safety invariants, a short soak with the allocation counter in
# the normal suite, and the 1,000,000-cycle soak behind the label "extended".
# Labels for scripts/test: "campaign" (the cases: 35 s in release, 400 s under ASan)
# and "experiment" (the short soak) run in the release build only.
if(LOOM_BARE_METAL OR NOT TARGET loom::sim_faults)
  return()
endif()
loom_add_doctest(test_sim_faults SOURCES campaign_test.cpp LIBS loom::sim_faults LABELS campaign TIMEOUT 600)
loom_add_doctest(test_sim_faults_drives SOURCES drive_fixes_test.cpp LIBS loom::sim_faults TIMEOUT 300)
loom_add_doctest(test_sim_scene_file_matches_fabric SOURCES scene_file_test.cpp LIBS loom::sim_faults TIMEOUT 60)
loom_add_doctest(test_sim_faults_supervisor SOURCES supervisor_tracking_test.cpp LIBS loom::supervisor TIMEOUT 60)
# One soak program, two lengths (environment LOOM_SOAK_CYCLES).
if(LOOM_HAVE_ALLOC_COUNTER)
  loom_add_doctest(test_sim_faults_soak SOURCES soak_test.cpp LIBS loom::sim_faults loom_alloc_counter
    LABELS experiment TIMEOUT 600)
  target_compile_definitions(test_sim_faults_soak PRIVATE LOOM_HAVE_COUNTER=1)
else()
  loom_add_doctest(test_sim_faults_soak SOURCES soak_test.cpp LIBS loom::sim_faults LABELS experiment TIMEOUT 600)
endif()
add_test(NAME test_sim_faults_soak_extended COMMAND test_sim_faults_soak WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(test_sim_faults_soak_extended PROPERTIES LABELS "extended;experiment" TIMEOUT 1800
  ENVIRONMENT LOOM_SOAK_CYCLES=1000000)
get_test_property(test_sim_faults_soak DISABLED soak_disabled)
if(soak_disabled)
  set_tests_properties(test_sim_faults_soak_extended PROPERTIES DISABLED ON)
endif()
# The vcan subset: loom-sim and loom-panda as two processes on a real kernel CAN
# stack (scripts/vcan, user-mode Linux here): a drive fault, the simulator killed and
# 1 % of the drives' frames lost, mid-motion (faults_vcan_test.sh). Alone, as
# test_platform_panda_vcan: a guest sharing the two cores misses its 10 ms deadlines
# and stops on stale feedback.
if(TARGET loom-panda AND TARGET loom-sim)
  loom_add_vcan_test_command(NAME test_sim_faults_vcan RUN_SERIAL
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/faults_vcan_test.sh $<TARGET_FILE:loom-sim> $<TARGET_FILE:loom-panda>)
endif()
# The invariant checker fires: one planted violation of each invariant (no simulation, < 1 s).
loom_add_doctest(test_sim_faults_invariants SOURCES invariants_test.cpp LIBS loom::sim_faults TIMEOUT 60)
