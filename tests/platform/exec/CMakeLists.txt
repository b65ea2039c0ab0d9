# Portable: also runs on the Cortex-M7 (QEMU) in the bare-metal build.
loom_add_doctest(test_platform_exec SOURCES histogram_test.cpp executive_test.cpp interval_meter_test.cpp LIBS loom::exec LABELS portable)
# Host only: reads the sources.
loom_add_doctest(test_platform_exec_freestanding SOURCES freestanding_test.cpp LIBS loom::exec)
if(LOOM_HAVE_ALLOC_COUNTER)
  loom_add_doctest(test_platform_exec_alloc SOURCES executive_alloc_test.cpp LIBS loom::exec loom_alloc_counter)
endif()

# These tests are compiled with the firmware flags (-fno-exceptions, loom_add_doctest); keep
# REQUIRE & co. working (doctest's DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS).
foreach(t test_platform_exec test_platform_exec_alloc test_platform_exec_freestanding)
  if(TARGET ${t})
    target_compile_definitions(${t} PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  endif()
endforeach()
