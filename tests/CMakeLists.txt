# tests/ mirrors the source tree: tests/<layer>/<part> (tests/core, tests/robots/panda,
# tests/platform/can, tests/sim/drives, tests/sim/programs/paper, ...), tests/examples for examples/;
# tests/layering checks the tree as a whole (every include points down the layers).
# Host tests link doctest from Debian; the bare-metal build has its own runner
# (toolchains/cortex-m7) and uses only tests that are marked portable there.
if(LOOM_BARE_METAL OR CMAKE_CROSSCOMPILING)
  # Cross builds: the host's doctest package would put all of /usr/include on
  # the cross compiler's path; the single header is all that is needed.
  find_path(LOOM_DOCTEST_INCLUDE doctest/doctest.h PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
  add_library(loom_doctest_headers INTERFACE)
  # Only doctest's own folder, never all of /usr/include (MACHINE_NOTES.md).
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/doctest-include/doctest)
  file(COPY ${LOOM_DOCTEST_INCLUDE}/doctest/doctest.h DESTINATION ${CMAKE_BINARY_DIR}/doctest-include/doctest)
  target_include_directories(loom_doctest_headers INTERFACE ${CMAKE_BINARY_DIR}/doctest-include)
  # Tests are compiled with the firmware flags (-fno-exceptions, loom_add_doctest): keep REQUIRE & co.
  target_compile_definitions(loom_doctest_headers INTERFACE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  if(LOOM_BARE_METAL)
    # doctest on the target (MACHINE_NOTES.md): no signals, no threads, no colours.
    target_compile_definitions(loom_doctest_headers INTERFACE DOCTEST_CONFIG_NO_POSIX_SIGNALS
      DOCTEST_CONFIG_NO_MULTITHREADING DOCTEST_CONFIG_COLORS_NONE)
  endif()
else()
  find_package(doctest REQUIRED)
  add_library(loom_doctest_headers INTERFACE)
  target_link_libraries(loom_doctest_headers INTERFACE doctest::doctest)
  # As in the cross builds: tests are compiled with the firmware flags.
  target_compile_definitions(loom_doctest_headers INTERFACE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
endif()
add_subdirectory(support)
if(LOOM_CORE_ONLY)
  # The float check build has only core/ and robots/: only their tests.
  add_subdirectory(core)
  add_subdirectory(robots)
elseif(LOOM_BARE_METAL)
  # sim/ is host-only: there is nothing of it to test on the target.
  loom_add_subfolders(${CMAKE_CURRENT_SOURCE_DIR} support sim)
elseif("sim" IN_LIST LOOM_TEST_LABELS_NOT_BUILT)
  # The simulator is a host tool: the aarch64 controller build tests the
  # library (core, robots, platform; the controller against the simulated arm
  # included) and leaves the simulator's own tests to the host builds, but for
  # those of loom-panda, the controller program it ships.
  loom_add_subfolders(${CMAKE_CURRENT_SOURCE_DIR} support sim)
  add_subdirectory(sim/programs/panda)
else()
  loom_add_subfolders(${CMAKE_CURRENT_SOURCE_DIR} support)
endif()
