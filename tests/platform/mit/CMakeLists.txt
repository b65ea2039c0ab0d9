loom_add_doctest(test_platform_mit SOURCES mit_test.cpp LIBS loom::mit LABELS portable)
# Compiled with the firmware flags (-fno-exceptions, loom_add_doctest): keep REQUIRE working.
target_compile_definitions(test_platform_mit PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
if(TARGET loom::can)
  loom_add_doctest(test_platform_mit_virtual_bus SOURCES mit_virtual_bus_test.cpp LIBS loom::mit loom::can)
  target_compile_definitions(test_platform_mit_virtual_bus PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
endif()
