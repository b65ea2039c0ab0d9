# Tests of core/ (tests mirror the source tree). Tolerances scale with
# loom::Scalar, so the same tests run in the double and the float build.
# The tests are compiled with the firmware flags (-fno-exceptions, loom_add_doctest), so doctest runs
# without exceptions here (REQUIRE is still available, it ends the test case).
function(loom_core_test name)
  loom_add_doctest(${name} ${ARGN})
  target_compile_definitions(${name} PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
endfunction()

loom_core_test(test_core_status SOURCES status_test.cpp LIBS loom::core LABELS portable)
loom_core_test(test_core_terms SOURCES terms_test.cpp LIBS loom::core LABELS portable)
loom_core_test(test_core_spec SOURCES spec_test.cpp LIBS loom::core)
loom_core_test(test_core_speed_control SOURCES speed_control_test.cpp LIBS loom::core)

if(NOT LOOM_BARE_METAL)
  # A failed LOOM_DEMAND traps: the test watches a forked child die of it (POSIX host only).
  loom_core_test(test_core_demand SOURCES demand_test.cpp LIBS loom::core)
  if(LOOM_HAVE_ALLOC_COUNTER)
    loom_core_test(test_core_no_allocation SOURCES alloc_test.cpp LIBS loom::core loom_alloc_counter)
  endif()
  # The heap audit of core (objdump over its real code) is tests/audit.
endif()
