# tests/platform/controller: the Panda controller in lockstep
# against ideal drives, its allocation count, and the loom-panda CLI; its
# robot-neutral tour sequencer alone.
if(NOT TARGET loom::controller)
  return()
endif()
loom_add_doctest(test_platform_controller_sequencer SOURCES target_sequencer_test.cpp LIBS loom::controller)
target_compile_definitions(test_platform_controller_sequencer PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
loom_add_doctest(test_platform_controller SOURCES controller_test.cpp point_name_test.cpp LIBS loom::controller TIMEOUT 600)
target_compile_definitions(test_platform_controller PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
if(LOOM_HAVE_ALLOC_COUNTER)
  loom_add_doctest(test_platform_controller_alloc SOURCES alloc_test.cpp
    LIBS loom::controller loom_alloc_counter TIMEOUT 600)
  target_compile_definitions(test_platform_controller_alloc PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
endif()
if(TARGET loom-panda)
  loom_program_command(loom_panda_command loom-panda)
  add_test(NAME test_platform_panda_cli
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/panda_cli_test.sh ${loom_panda_command})
  set_tests_properties(test_platform_panda_cli PROPERTIES TIMEOUT 60)
endif()
# Against sim's simulated arm (virtual drives + dynamics), when sim is built.
if(TARGET loom::sim)
  loom_add_doctest(test_platform_controller_sim SOURCES sim_lockstep_test.cpp sim_mit_test.cpp
    LIBS loom::controller loom::sim TIMEOUT 600)
  target_compile_definitions(test_platform_controller_sim PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  # Six whole tours (42 s in release, past the 600 s timeout under ASan): release only.
  loom_add_doctest(test_platform_controller_speeds SOURCES sim_speeds_test.cpp
    LIBS loom::controller loom::sim LABELS experiment TIMEOUT 600)
  target_compile_definitions(test_platform_controller_speeds PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
endif()
# The two processes over a real kernel CAN stack (scripts/vcan; exit 77 where no vcan can be had).
if(TARGET loom-panda AND TARGET loom-sim)
  # The two processes keep a 10 ms period under user-mode Linux only with the cores to themselves.
  loom_add_vcan_test_command(NAME test_platform_panda_vcan RUN_SERIAL
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/panda_vcan_test.sh $<TARGET_FILE:loom-sim> $<TARGET_FILE:loom-panda>)
  # The same with MIT-mode actuators on both sides.
  loom_add_vcan_test_command(NAME test_platform_panda_mit_vcan RUN_SERIAL
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/panda_mit_vcan_test.sh $<TARGET_FILE:loom-sim> $<TARGET_FILE:loom-panda>)
endif()
