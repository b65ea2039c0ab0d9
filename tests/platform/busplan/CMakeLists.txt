loom_add_doctest(test_platform_busplan SOURCES busplan_test.cpp LIBS loom::busplan LABELS portable)
# Compiled with the firmware flags (-fno-exceptions, loom_add_doctest): keep REQUIRE working.
target_compile_definitions(test_platform_busplan PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
