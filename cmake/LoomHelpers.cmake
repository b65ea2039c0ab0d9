# Helpers shared by every layer's CMakeLists.

# loom_add_layer(dir): add a layer folder. A layer's CMakeLists.txt (if any)
# runs first; then every immediate subfolder with its own CMakeLists.txt is
# added, so each part of a layer owns its build file and nobody edits a shared
# list to add one.
function(loom_add_layer dir)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  else()
    loom_add_subfolders(${CMAKE_CURRENT_SOURCE_DIR}/${dir})
  endif()
endfunction()

# Extra arguments name subfolders to leave out (added by hand).
function(loom_add_subfolders parent)
  file(GLOB children RELATIVE ${parent} ${parent}/*)
  list(SORT children)
  foreach(child IN LISTS children)
    if(IS_DIRECTORY ${parent}/${child} AND EXISTS ${parent}/${child}/CMakeLists.txt
       AND NOT "${child}" IN_LIST ARGN)
      add_subdirectory(${parent}/${child})
    endif()
  endforeach()
endfunction()

# loom_firmware_library(name alias SOURCES... DEPS ...) -- a firmware library,
# exported as loom::<alias>: its sources are compiled with loom::firmware_flags
# (no exceptions, no RTTI, the conversion warnings), which stay private to it; a
# header-only one (no SOURCES) leaves them to whoever compiles its headers.
# LOOM_SCALAR_FLOAT (the type of loom::Scalar) is part of its interface.
function(loom_firmware_library name alias)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  if(ARG_SOURCES)
    add_library(${name} STATIC ${ARG_SOURCES})
    set(scope PUBLIC)
  else()
    add_library(${name} INTERFACE)
    set(scope INTERFACE)
  endif()
  add_library(loom::${alias} ALIAS ${name})
  set_target_properties(${name} PROPERTIES EXPORT_NAME ${alias})
  target_include_directories(${name} ${scope}
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(${name} ${scope} ${ARG_DEPS})
  if(ARG_SOURCES)
    target_link_libraries(${name} PRIVATE loom_firmware_flags)
  endif()
  if(LOOM_SCALAR_FLOAT)
    target_compile_definitions(${name} ${scope} LOOM_SCALAR_FLOAT=1)
  endif()
  install(TARGETS ${name} EXPORT loomTargets ARCHIVE DESTINATION lib LIBRARY DESTINATION lib)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION include)
endfunction()

# loom_add_doctest(name SOURCES ... LIBS ... [LABELS ...] [NO_MAIN] [TIMEOUT s])
# One test executable, one ctest entry named like the executable. The working
# directory is the source root so tests may read their data under tests/data.
function(loom_add_doctest name)
  cmake_parse_arguments(ARG "NO_MAIN" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  # Bare metal: only tests labelled "portable" (no files, no OS) run on the
  # target (QEMU mps2-an500, through CMAKE_CROSSCOMPILING_EMULATOR). The others
  # still exist as targets and tests (so their CMakeLists may set properties on
  # them) but are not built and are reported by ctest as "Not Run (Disabled)".
  # LOOM_TEST_LABELS_NOT_BUILT (presets asan and aarch64: the closed-loop
  # experiments and the fault campaign, which scripts/test runs in the release
  # build only): tests with one of these labels are not built either, since
  # ctest would not run them; they are reported as disabled the same way.
  set(not_built OFF)
  foreach(label IN LISTS ARG_LABELS)
    if(label IN_LIST LOOM_TEST_LABELS_NOT_BUILT)
      set(not_built ON)
    endif()
  endforeach()
  if(not_built OR (LOOM_BARE_METAL AND NOT "portable" IN_LIST ARG_LABELS))
    add_executable(${name} EXCLUDE_FROM_ALL ${ARG_SOURCES})
    foreach(lib IN LISTS ARG_LIBS)
      if(TARGET ${lib})
        target_link_libraries(${name} PRIVATE ${lib})
      endif()
    endforeach()
    add_test(NAME ${name} COMMAND ${name})
    if(not_built)
      set_tests_properties(${name} PROPERTIES DISABLED ON LABELS "${ARG_LABELS}")
    else()
      set_tests_properties(${name} PROPERTIES DISABLED ON LABELS "${ARG_LABELS};host_only")
    endif()
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  if(LOOM_BARE_METAL)
    target_link_libraries(${name} PRIVATE loom_target_test_runtime)
  endif()
  if(NOT ARG_NO_MAIN)
    target_link_libraries(${name} PRIVATE loom_doctest_main)
  endif()
  # Tests compile loom's headers under the firmware flags, as its libraries do.
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} loom_test_support loom_firmware_flags)
  # (Not for NO_MAIN tests: they define DOCTEST_CONFIG_IMPLEMENT before doctest.h.)
  if(TARGET loom_test_pch AND NOT ARG_NO_MAIN)
    target_precompile_headers(${name} REUSE_FROM loom_test_pch)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()

# loom_program_command(out_var target): how a test script runs the program
# `target`. Natively that is the program itself; in a cross build it is a small
# generated wrapper (build/run/<target>) that runs the program under
# CMAKE_CROSSCOMPILING_EMULATOR, since the CI machines have no binfmt.
function(loom_program_command out_var target)
  if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
    list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)
    set(wrapper ${CMAKE_BINARY_DIR}/run/${target})
    # (FILE_PERMISSIONS must follow CONTENT: CMake 3.25 aborts otherwise.)
    file(GENERATE OUTPUT ${wrapper}
         CONTENT "#!/bin/sh\nexec ${emulator} $<TARGET_FILE:${target}> \"$@\"\n"
         FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
    set(${out_var} ${wrapper} PARENT_SCOPE)
  else()
    set(${out_var} $<TARGET_FILE:${target}> PARENT_SCOPE)
  endif()
endfunction()

# loom_add_vcan_test(NAME name COMMAND ...): a test that needs a real kernel
# CAN stack, run under scripts/vcan (user-mode Linux where the host kernel has
# no CAN) and skipped (exit 77) where none can be had. A cross-built binary
# cannot run natively in the host's user-mode Linux, so in a cross build the
# test is registered as an explicit skip with the reason: the host build runs it.
# PROGRAM target: the test's own executable; a cross build leaves it out of
# "all" (it can never run here), to be built by name for a target with CAN.
# RUN_SERIAL: nothing else runs beside it (for timing-sensitive runs: a guest
# kernel sharing two cores with other tests misses its deadlines).
function(loom_add_vcan_test_command)
  cmake_parse_arguments(ARG "RUN_SERIAL" "NAME;PROGRAM" "COMMAND" ${ARGN})
  if(CMAKE_CROSSCOMPILING)
    set(built_by_name "")
    if(ARG_PROGRAM)
      set_target_properties(${ARG_PROGRAM} PROPERTIES EXCLUDE_FROM_ALL ON)
      set(built_by_name " (to run it on such a target: cmake --build ${CMAKE_BINARY_DIR} --target ${ARG_PROGRAM})")
    endif()
    add_test(NAME ${ARG_NAME} COMMAND sh -c
      "echo 'SKIP: vcan tests of a cross build (${CMAKE_SYSTEM_PROCESSOR}) need a target kernel with CAN; the host build runs them${built_by_name}'; exit 77")
  else()
    add_test(NAME ${ARG_NAME} COMMAND ${PROJECT_SOURCE_DIR}/scripts/vcan -- ${ARG_COMMAND}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endif()
  set_tests_properties(${ARG_NAME} PROPERTIES SKIP_RETURN_CODE 77 LABELS vcan TIMEOUT 900)
  if(ARG_RUN_SERIAL)
    set_tests_properties(${ARG_NAME} PROPERTIES RUN_SERIAL TRUE)
  endif()
endfunction()
