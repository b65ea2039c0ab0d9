# Tests of robots/panda. Those that read tests/data/panda
# (the working directory is the source root) are host-only; the derivative and
# task-map tests need no files and also run on the Cortex-M7 (label portable).

# The tests are compiled with the firmware flags (-fno-exceptions, loom_add_doctest), so
# doctest's REQUIRE family needs its no-exceptions mode (a failed REQUIRE then
# ends the test program, which still fails the test).
function(loom_panda_test name)
  loom_add_doctest(${name} ${ARGN})
  target_compile_definitions(${name} PRIVATE DOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
endfunction()

loom_panda_test(test_panda_derivatives SOURCES derivatives_test.cpp LIBS loom::panda LABELS portable)
loom_panda_test(test_panda_task_maps SOURCES task_maps_test.cpp LIBS loom::panda LABELS portable)
loom_panda_test(test_panda_gravity SOURCES gravity_test.cpp LIBS loom::panda LABELS portable)
# The benchmark fabric of the generated-code comparison against its recorded evaluations
# (comparison_fabric_reference.hpp, written by record_comparison_reference, built by name).
loom_panda_test(test_panda_comparison_fabric SOURCES comparison_fabric_test.cpp LIBS loom::panda LABELS portable)
# The cubby experiment parts (scene, terms, fabric, motion generator).
loom_add_doctest(test_panda_cubby_scene SOURCES cubby_scene_test.cpp LIBS loom::panda)
set(fabric_libs loom::panda)
if(LOOM_HAVE_ALLOC_COUNTER)
  list(APPEND fabric_libs loom_alloc_counter)
endif()
loom_add_doctest(test_panda_cubby_fabric SOURCES cubby_fabric_test.cpp LIBS ${fabric_libs})
if(LOOM_HAVE_ALLOC_COUNTER)
  target_compile_definitions(test_panda_cubby_fabric PRIVATE LOOM_TEST_ALLOCATIONS=1)
endif()
loom_panda_test(test_panda_cubby_collision SOURCES cubby_collision_test.cpp LIBS loom::panda)

if(LOOM_BARE_METAL)
  return()
endif()
if(NOT LOOM_SCALAR_FLOAT)
  add_executable(record_comparison_reference EXCLUDE_FROM_ALL record_comparison_reference.cpp)
  target_link_libraries(record_comparison_reference PRIVATE loom::panda)
endif()
loom_panda_test(test_panda_model SOURCES model_test.cpp LIBS loom::panda)
loom_panda_test(test_panda_fk_vectors SOURCES fk_vectors_test.cpp LIBS loom::panda)
loom_panda_test(test_panda_reach SOURCES reach_test.cpp LIBS loom::panda)

if(LOOM_HAVE_ALLOC_COUNTER)
  loom_panda_test(test_panda_no_allocation SOURCES no_allocation_test.cpp
                  LIBS loom::panda loom_alloc_counter)
endif()

# KDL is a test-only reference (Debian liborocos-kdl-dev). Its CMake config sets
# variables only, so use pkg-config.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(LOOM_KDL QUIET IMPORTED_TARGET orocos-kdl)
endif()
if(LOOM_KDL_FOUND)
  loom_panda_test(test_panda_vs_kdl SOURCES kdl_test.cpp LIBS loom::panda PkgConfig::LOOM_KDL)
else()
  message(WARNING "orocos-kdl not found (apt-get install liborocos-kdl-dev): test_panda_vs_kdl not built")
endif()
