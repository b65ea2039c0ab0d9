# loom-faults (sim/programs/faults): its command line and table.
if(TARGET loom-faults)
  loom_program_command(loom_faults_command loom-faults)
  add_test(NAME test_sim_faults_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/faults_cli_test.sh ${loom_faults_command})
  set_tests_properties(test_sim_faults_cli PROPERTIES TIMEOUT 120)
endif()
