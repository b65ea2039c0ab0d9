# tests/platform/controller: the Panda controller in lockstep
# against ideal drives and the simulated arm, its allocation count, and its
# robot-neutral tour sequencer alone.
# The Panda's bus plan: every build, the Cortex-M7 included (portable).
loom_add_doctest(test_platform_panda_bus_plan SOURCES panda_bus_plan_test.cpp LIBS loom::panda_bus_plan
                 LABELS portable)
if(NOT TARGET loom::controller)
  return()
endif()
loom_add_doctest(test_platform_controller_sequencer SOURCES target_sequencer_test.cpp LIBS loom::controller)
target_compile_definitions(test_platform_controller_sequencer PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
loom_add_doctest(test_platform_controller SOURCES controller_test.cpp LIBS loom::controller TIMEOUT 600)
target_compile_definitions(test_platform_controller PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
if(LOOM_HAVE_ALLOC_COUNTER)
  loom_add_doctest(test_platform_controller_alloc SOURCES alloc_test.cpp
    LIBS loom::controller loom_alloc_counter TIMEOUT 600)
  target_compile_definitions(test_platform_controller_alloc PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
endif()
# Against sim's simulated arm (virtual drives + dynamics), when sim is built.
if(TARGET loom::sim)
  loom_add_doctest(test_platform_controller_sim SOURCES sim_lockstep_test.cpp
    LIBS loom::controller loom::sim TIMEOUT 600)
  target_compile_definitions(test_platform_controller_sim PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  # Six whole tours (42 s in release, past the 600 s timeout under ASan): release only.
  loom_add_doctest(test_platform_controller_speeds SOURCES sim_speeds_test.cpp
    LIBS loom::controller loom::sim LABELS experiment TIMEOUT 600)
  target_compile_definitions(test_platform_controller_speeds PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
endif()
