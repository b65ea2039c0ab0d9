# loom-busplan (platform/programs/busplan): its command line, table and JSON.
if(TARGET loom-busplan)
  loom_program_command(loom_busplan_command loom-busplan)
  add_test(NAME test_platform_busplan_cli
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/busplan_cli_test.sh ${loom_busplan_command})
  set_tests_properties(test_platform_busplan_cli PROPERTIES TIMEOUT 60)
endif()
