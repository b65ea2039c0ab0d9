# Benchmarks of robots/panda against Orocos KDL. Run them with scripts/bench-panda
# (or scripts/report panda-kinematics); the parent folder already checked
# LOOM_BUILD_BENCHMARKS and found Google Benchmark.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(LOOM_BENCH_KDL QUIET IMPORTED_TARGET orocos-kdl)
endif()
if(NOT LOOM_BENCH_KDL_FOUND)
  message(STATUS "loom: orocos-kdl not found, Panda benchmarks skipped (apt-get install liborocos-kdl-dev)")
  return()
endif()

# Google Benchmark, loom and KDL side by side in one run.
add_executable(loom_bench_panda panda_kinematics_bench.cpp)
target_link_libraries(loom_bench_panda PRIVATE loom::panda PkgConfig::LOOM_BENCH_KDL benchmark::benchmark)
target_include_directories(loom_bench_panda PRIVATE ${PROJECT_SOURCE_DIR}/tests/robots/panda)

# N calls of one case between callgrind's start/stop markers, for an
# instruction count per call (valgrind --tool=callgrind --instr-atstart=no).
add_executable(loom_callgrind_panda panda_callgrind.cpp)
target_link_libraries(loom_callgrind_panda PRIVATE loom::panda PkgConfig::LOOM_BENCH_KDL)
target_include_directories(loom_callgrind_panda PRIVATE ${PROJECT_SOURCE_DIR}/tests/robots/panda)
# The baseline computes what loom computes: positions, 6x7 Jacobians and Jdot*qd of the 59
# sphere centres agree within 1e-9 over every benchmark input (a comparison of unequal work
# would mean nothing).
add_test(NAME test_bench_panda_kdl_baseline_matches COMMAND loom_callgrind_panda --check)
set_tests_properties(test_bench_panda_kdl_baseline_matches PROPERTIES TIMEOUT 60)
