# Tests of platform/socketcan. test_platform_socketcan needs no CAN; the vcan
# tests run under scripts/vcan (a real kernel CAN stack, in user-mode Linux
# where the host kernel has none) and are skipped (exit 77) where that is
# impossible -- reported as skipped by ctest and scripts/test, never as passed.
if(LOOM_BARE_METAL OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()

loom_add_doctest(test_platform_socketcan SOURCES socketcan_host_test.cpp LIBS loom::socketcan)
target_compile_definitions(test_platform_socketcan PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)

# One binary per UML boot (about 5 s each): all socketcan behaviour in one,
# the tool interoperability in the other.
function(loom_add_vcan_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE loom::socketcan loom_can_contract loom_test_support loom_firmware_flags)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  loom_add_vcan_test_command(NAME ${name} PROGRAM ${name} COMMAND $<TARGET_FILE:${name}>)
endfunction()
loom_add_vcan_test(test_platform_socketcan_vcan socketcan_vcan_test.cpp)
if(LOOM_HAVE_ALLOC_COUNTER)
  target_link_libraries(test_platform_socketcan_vcan PRIVATE loom_alloc_counter)
  target_compile_definitions(test_platform_socketcan_vcan PRIVATE LOOM_TEST_COUNT_ALLOCATIONS=1)
endif()
loom_add_vcan_test(test_platform_socketcan_interop socketcan_interop_test.cpp)

# The same SocketCAN test program under valgrind's memcheck inside user-mode Linux, with a
# planted uninitialised read that must be reported (memcheck_vcan.sh). Not in a sanitizer
# build (ASan and valgrind do not mix) nor a cross build (no UML for it here).
if(NOT LOOM_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
  add_executable(loom_socketcan_memcheck_fixture memcheck_fixture.cpp)
  set_target_properties(loom_socketcan_memcheck_fixture PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  loom_add_vcan_test_command(NAME test_platform_socketcan_vcan_memcheck
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/memcheck_vcan.sh $<TARGET_FILE:test_platform_socketcan_vcan>
            $<TARGET_FILE:loom_socketcan_memcheck_fixture>)
endif()
