loom_add_doctest(test_platform_cia402 SOURCES cia402_test.cpp LIBS loom::cia402 LABELS portable)
# Compiled with the firmware flags (-fno-exceptions, loom_add_doctest): keep REQUIRE working.
target_compile_definitions(test_platform_cia402 PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
if(TARGET loom::can)
  loom_add_doctest(test_platform_cia402_virtual_bus SOURCES over_virtual_bus_test.cpp LIBS loom::cia402 loom::can)
  target_compile_definitions(test_platform_cia402_virtual_bus PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  # The drive group against the controller tests' ideal drives, on the Panda's plan.
  if(TARGET loom::panda_bus_plan)
    loom_add_doctest(test_platform_cia402_drive_group SOURCES drive_group_test.cpp
      LIBS loom::cia402 loom::can loom::panda_bus_plan)
    target_include_directories(test_platform_cia402_drive_group PRIVATE ${PROJECT_SOURCE_DIR}/tests/platform/controller)
    target_compile_definitions(test_platform_cia402_drive_group PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  endif()
endif()
# The vcan suite: the same protocols over a real kernel CAN stack (scripts/vcan);
# skipped (exit 77) where no vcan can be had.
if(TARGET loom::socketcan AND NOT LOOM_BARE_METAL AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
  add_executable(test_platform_protocols_vcan protocols_vcan_test.cpp)
  target_link_libraries(test_platform_protocols_vcan PRIVATE loom::cia402 loom::mit loom::socketcan loom_test_support loom_firmware_flags)
  target_compile_definitions(test_platform_protocols_vcan PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  set_target_properties(test_platform_protocols_vcan PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  loom_add_vcan_test_command(NAME test_platform_protocols_vcan PROGRAM test_platform_protocols_vcan
    COMMAND $<TARGET_FILE:test_platform_protocols_vcan>)
endif()
if(LOOM_HAVE_ALLOC_COUNTER AND TARGET loom::can)
  loom_add_doctest(test_platform_protocols_alloc SOURCES protocols_alloc_test.cpp
    LIBS loom::cia402 loom::mit loom::can loom_alloc_counter)
  target_compile_definitions(test_platform_protocols_alloc PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
endif()
# A DCF turned into a table at build time (loom_add_dcf_header, platform/canopen) and compared
# with the built-in start-up writes it describes.
loom_add_dcf_header(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/loom/dcf/panda_joint1.hpp NAME panda_joint1
  DCF ${PROJECT_SOURCE_DIR}/tests/data/canopen/loom_panda_joint1.dcf)
loom_add_doctest(test_platform_cia402_dcf SOURCES dcf_test.cpp LIBS loom::cia402 loom::panda_bus_plan LABELS portable)
target_include_directories(test_platform_cia402_dcf PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(test_platform_cia402_dcf PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
