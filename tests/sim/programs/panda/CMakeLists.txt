# loom-panda (sim/programs/panda): its command line, and the controller and the
# simulator as two processes over a real kernel CAN stack.
if(TARGET loom-panda)
  loom_program_command(loom_panda_command loom-panda)
  add_test(NAME test_platform_panda_cli
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/panda_cli_test.sh ${loom_panda_command})
  set_tests_properties(test_platform_panda_cli PROPERTIES TIMEOUT 60)
endif()
# The two processes over a real kernel CAN stack (scripts/vcan; exit 77 where no vcan can be had).
if(TARGET loom-panda AND TARGET loom-sim)
  # The two processes keep a 10 ms period under user-mode Linux only with the cores to themselves.
  loom_add_vcan_test_command(NAME test_platform_panda_vcan RUN_SERIAL
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/panda_vcan_test.sh $<TARGET_FILE:loom-sim> $<TARGET_FILE:loom-panda>)
  # The SYNCs on the wire (candump) against the controller's report of their intervals.
  loom_add_vcan_test_command(NAME test_platform_panda_sync_vcan RUN_SERIAL
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/panda_sync_vcan_test.sh $<TARGET_FILE:loom-sim> $<TARGET_FILE:loom-panda>)
  # The same with MIT-mode actuators on both sides.
  loom_add_vcan_test_command(NAME test_platform_panda_mit_vcan RUN_SERIAL
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/panda_mit_vcan_test.sh $<TARGET_FILE:loom-sim> $<TARGET_FILE:loom-panda>)
endif()
