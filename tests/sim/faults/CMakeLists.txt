# Tests of the fault campaign (sim/faults): every case with its expected outcome and
# the safety invariants, a short soak with the allocation counter in the normal suite,
# and ten 1,000,000-cycle soaks (seeds 1-10) behind the label "extended".
# Labels for scripts/test: "campaign" (the cases: 35 s in release, 400 s under ASan)
# and "experiment" (the short soak) run in the release build only.
if(LOOM_BARE_METAL OR NOT TARGET loom::sim_faults)
  return()
endif()
loom_add_doctest(test_sim_faults SOURCES campaign_test.cpp LIBS loom::sim_faults LABELS campaign TIMEOUT 600)
loom_add_doctest(test_sim_faults_drives SOURCES drive_fixes_test.cpp LIBS loom::sim_faults TIMEOUT 300)
# loom-faults --out: cases on models of their own recorded after the case (three short runs).
loom_add_doctest(test_sim_faults_recorder SOURCES case_recorder_test.cpp LIBS loom::sim_faults TIMEOUT 300)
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
# The extended soak: seeds 1-10, 1,000,000 cycles each, one test per seed (they run in parallel
# under ctest -j), each writing its result to soak/seed-N.json in the build tree. Under the
# sanitizers and emulation a tenth of the cycles (as tests/support effort.hpp scales long runs).
get_test_property(test_sim_faults_soak DISABLED soak_disabled)
set(extended_soak_cycles 1000000)
if(LOOM_SANITIZE OR CMAKE_CROSSCOMPILING)
  set(extended_soak_cycles 100000)
endif()
foreach(seed RANGE 1 10)
  add_test(NAME test_sim_faults_soak_seed_${seed} COMMAND test_sim_faults_soak WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(test_sim_faults_soak_seed_${seed} PROPERTIES LABELS "extended;experiment" TIMEOUT 3600
    ENVIRONMENT "LOOM_SOAK_CYCLES=${extended_soak_cycles};LOOM_SOAK_SEED=${seed};LOOM_SOAK_JSON=${CMAKE_BINARY_DIR}/soak/seed-${seed}.json"
    FIXTURES_REQUIRED loom_soak_dir)
  if(soak_disabled)
    set_tests_properties(test_sim_faults_soak_seed_${seed} PROPERTIES DISABLED ON)
  endif()
endforeach()
add_test(NAME test_sim_faults_soak_dir COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/soak)
set_tests_properties(test_sim_faults_soak_dir PROPERTIES FIXTURES_SETUP loom_soak_dir LABELS "extended;experiment")
# Over a real kernel CAN stack (scripts/vcan, user-mode Linux here): loom-sim and loom-panda
# as two processes, a fault injected mid-motion, the campaign's verdict for it
# (faults_vcan_test.sh). test_sim_faults_vcan: a drive fault, the simulator killed, 1 % of
# the drives' frames lost. test_sim_faults_vcan_hostile: a third node on the bus (can-utils):
# unknown identifiers at a high rate, wrong lengths, FD frames on classic identifiers,
# unsolicited SDO answers, an EMCY, another master's NMT stop. test_sim_faults_vcan_spoof: a
# spoofed feedback PDO, skipped (with what happened) where the controller does not check for
# two differing feedback frames from one node in one period. Each alone (RUN_SERIAL): a
# guest sharing the two cores misses its 10 ms deadlines and stops on stale feedback.
if(TARGET loom-panda AND TARGET loom-sim)
  loom_add_vcan_test_command(NAME test_sim_faults_vcan RUN_SERIAL
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/faults_vcan_test.sh $<TARGET_FILE:loom-sim> $<TARGET_FILE:loom-panda>)
  loom_add_vcan_test_command(NAME test_sim_faults_vcan_hostile RUN_SERIAL
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/faults_vcan_test.sh $<TARGET_FILE:loom-sim> $<TARGET_FILE:loom-panda>
      hostile-ids hostile-length hostile-fd hostile-sdo emcy hostile-nmt)
  loom_add_vcan_test_command(NAME test_sim_faults_vcan_spoof RUN_SERIAL
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/faults_vcan_test.sh $<TARGET_FILE:loom-sim> $<TARGET_FILE:loom-panda>
      spoof)
endif()
# The invariant checker fires: one planted violation of each invariant (no simulation, < 1 s).
loom_add_doctest(test_sim_faults_invariants SOURCES invariants_test.cpp LIBS loom::sim_faults TIMEOUT 60)
