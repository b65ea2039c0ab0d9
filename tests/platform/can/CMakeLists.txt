# Tests of platform/can: frames, timing, the virtual bus and its faults. The
# bus contract header (include/) is shared with tests/platform/socketcan.
add_library(loom_can_contract INTERFACE)
target_include_directories(loom_can_contract INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(loom_can_contract INTERFACE loom::can loom_test_support)

loom_add_doctest(test_platform_can_frame SOURCES frame_test.cpp LIBS loom::can LABELS portable)
loom_add_doctest(test_platform_can_virtual_bus_timing SOURCES virtual_bus_timing_test.cpp LIBS loom::can LABELS portable)
loom_add_doctest(test_platform_can_virtual_bus SOURCES virtual_bus_test.cpp LIBS loom_can_contract)
loom_add_doctest(test_platform_can_virtual_bus_faults SOURCES virtual_bus_faults_test.cpp LIBS loom::can)
if(LOOM_HAVE_ALLOC_COUNTER)
  loom_add_doctest(test_platform_can_virtual_bus_alloc SOURCES virtual_bus_alloc_test.cpp
    LIBS loom::can loom_alloc_counter)
endif()

# These tests are compiled with the firmware flags (-fno-exceptions, loom_add_doctest);
# keep REQUIRE (a failed REQUIRE still ends the test case, see doctest's
# DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS).
foreach(t test_platform_can_frame test_platform_can_virtual_bus_timing test_platform_can_virtual_bus test_platform_can_virtual_bus_faults
          test_platform_can_virtual_bus_alloc)
  if(TARGET ${t})
    target_compile_definitions(${t} PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  endif()
endforeach()
