loom_add_doctest(test_platform_canopen SOURCES canopen_test.cpp LIBS loom::canopen LABELS portable)
# Compiled with the firmware flags (-fno-exceptions, loom_add_doctest): keep REQUIRE working.
target_compile_definitions(test_platform_canopen PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
add_subdirectory(fuzz)

# The heap audits of canopen, cia402, mit and busplan are tests/audit.
