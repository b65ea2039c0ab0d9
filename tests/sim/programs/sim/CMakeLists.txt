# loom-sim's in-process mode (--virtual) from the command line: CiA 402 and MIT actuators,
# the built-in master reaching its target, the watchdogs when it goes silent, the frame trace.
# Runs the program under the emulator in cross builds (loom_program_command).
if(TARGET loom-sim)
  loom_program_command(loom_sim_command loom-sim)
  add_test(NAME test_sim_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/sim_cli_test.sh ${loom_sim_command})
  set_tests_properties(test_sim_cli PROPERTIES TIMEOUT 120)
endif()
