# Portable: also runs on the Cortex-M7 (QEMU) in the bare-metal build, where
# the Panda limits come from literals (no files there) instead of the CSV.
loom_add_doctest(test_platform_supervisor SOURCES supervisor_test.cpp stop_trajectory_test.cpp executive_supervisor_test.cpp
                 trajectory_meter_test.cpp
                 LIBS loom::supervisor loom::exec LABELS portable)
if(LOOM_BARE_METAL)
  target_compile_definitions(test_platform_supervisor PRIVATE LOOM_TEST_LIMITS_FROM_LITERALS=1)
endif()
if(LOOM_HAVE_ALLOC_COUNTER)
  loom_add_doctest(test_platform_supervisor_alloc SOURCES supervisor_alloc_test.cpp LIBS loom::supervisor loom::exec
                   loom_alloc_counter)
endif()

# These tests are compiled with the firmware flags (-fno-exceptions, loom_add_doctest); keep
# REQUIRE & co. working (doctest's DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS).
foreach(t test_platform_supervisor test_platform_supervisor_alloc)
  if(TARGET ${t})
    target_compile_definitions(${t} PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  endif()
endforeach()
