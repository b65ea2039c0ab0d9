# Benchmarks (Google Benchmark): one folder per area. Not tests: scripts/bench*
# and scripts/report run them, and build them by name, so they are not part of
# "all" -- except the callgrind counters whose counts the result checks compare
# (tests/docs: test_docs_results_core, _panda-kinematics, _cubby-cycle, _collision-scaling).
if(NOT LOOM_BUILD_BENCHMARKS OR LOOM_BARE_METAL)
  return()
endif()
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "loom: Google Benchmark not found, tests/bench skipped (apt-get install libbenchmark-dev)")
  return()
endif()
set_property(DIRECTORY PROPERTY EXCLUDE_FROM_ALL ON)
loom_add_subfolders(${CMAKE_CURRENT_SOURCE_DIR})
foreach(counter loom_bench_core_count loom_callgrind_panda loom_bench_cubby_cycle loom_bench_collision_scaling)
  if(TARGET ${counter})
    set_target_properties(${counter} PROPERTIES EXCLUDE_FROM_ALL OFF)
  endif()
endforeach()
