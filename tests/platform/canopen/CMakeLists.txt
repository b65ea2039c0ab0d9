loom_add_doctest(test_platform_canopen SOURCES canopen_test.cpp LIBS loom::canopen LABELS portable)
# Compiled with the firmware flags (-fno-exceptions, loom_add_doctest): keep REQUIRE working.
target_compile_definitions(test_platform_canopen PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
add_subdirectory(fuzz)

if(NOT LOOM_BARE_METAL AND NOT LOOM_SANITIZE)
  # nm audit of the four protocol libraries: no heap, exception or RTTI symbols
  # (of the production build: sanitizer instrumentation adds its own runtime calls).
  add_test(NAME test_platform_protocols_heap_audit
           COMMAND sh ${PROJECT_SOURCE_DIR}/tests/core/audit_no_heap.sh ${CMAKE_NM} 2
                   $<TARGET_FILE:loom_canopen> $<TARGET_FILE:loom_cia402> $<TARGET_FILE:loom_mit>
                   $<TARGET_FILE:loom_busplan>)
endif()
