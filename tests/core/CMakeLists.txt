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
  if(LOOM_HAVE_ALLOC_COUNTER)
    loom_core_test(test_core_no_allocation SOURCES alloc_test.cpp LIBS loom::core loom_alloc_counter)
  endif()

  # nm audit of the core library for heap, exception and RTTI symbols. The
  # explicit instantiations in core/src give it real code (at least 100 code
  # symbols are required, so an empty library fails the audit too).
  # (Of the production build only: sanitizer instrumentation adds its own runtime calls.)
  set(LOOM_CORE_AUDIT ${CMAKE_CURRENT_SOURCE_DIR}/audit_no_heap.sh)
  if(NOT LOOM_SANITIZE)
    add_test(NAME test_core_heap_audit COMMAND sh ${LOOM_CORE_AUDIT} ${CMAKE_NM} 100 $<TARGET_FILE:loom_core>)
  endif()
  # The same audit on a deliberately allocating library must fail.
  add_library(loom_core_audit_fixture STATIC audit_fixture/allocating.cpp)
  add_test(NAME test_core_heap_audit_detects_allocation
           COMMAND sh ${LOOM_CORE_AUDIT} ${CMAKE_NM} 1 $<TARGET_FILE:loom_core_audit_fixture>)
  set_tests_properties(test_core_heap_audit_detects_allocation PROPERTIES WILL_FAIL TRUE)
  # The fixture must exist when ctest runs: build it with the tests.
  add_dependencies(test_core_status loom_core_audit_fixture)
endif()
