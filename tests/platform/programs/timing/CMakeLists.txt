if(LOOM_BARE_METAL OR NOT TARGET loom-timing)
  return()
endif()
set(timing_src ${PROJECT_SOURCE_DIR}/platform/programs/timing)
loom_add_doctest(test_platform_timing_parse SOURCES cyclictest_parse_test.cpp ${timing_src}/cyclictest.cpp)
target_include_directories(test_platform_timing_parse PRIVATE ${timing_src})

# The program end to end, briefly: its exit status and its JSON line (timing_json_check.py),
# never its numbers' size.
find_program(LOOM_PYTHON3 python3)
loom_program_command(loom_timing_command loom-timing)
set(timing_check ${LOOM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/timing_json_check.py)
add_test(NAME test_platform_timing_json
         COMMAND ${timing_check} ${loom_timing_command} --duration 0.05 --no-rt --workload synthetic --json)
set_tests_properties(test_platform_timing_json PROPERTIES TIMEOUT 60)
find_program(LOOM_CYCLICTEST cyclictest)
if(LOOM_CYCLICTEST)
  add_test(NAME test_platform_timing_vs_cyclictest
           COMMAND ${timing_check} --vs-cyclictest ${loom_timing_command} --duration 0.05 --rounds 1 --no-rt
                   --priority 0 --vs-cyclictest --json)
  set_tests_properties(test_platform_timing_vs_cyclictest PROPERTIES TIMEOUT 60)
endif()
add_test(NAME test_platform_timing_rejects_bad_option
         COMMAND ${timing_check} --usage-error ${loom_timing_command} --workload teapot)
set_tests_properties(test_platform_timing_rejects_bad_option PROPERTIES TIMEOUT 30)
