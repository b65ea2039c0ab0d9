// loom's Panda kinematics against Orocos KDL, side by side in one run. Cases are
// in panda_bench_cases.hpp. Report ratios with scripts/bench-panda; the absolute
// times depend on the machine.
#include <benchmark/benchmark.h>

#include "panda_bench_cases.hpp"

namespace {

template <typename Case>
void run_case(benchmark::State& state) {
  Case c;  // host-only setup, may allocate (KDL)
  int i = 0;
  for (auto _ : state) {
    c.run(i++);
    benchmark::ClobberMemory();
  }
  benchmark::DoNotOptimize(c.sink);
}

}  // namespace

BENCHMARK_TEMPLATE(run_case, loom::bench::LoomFlange)->Name("a_flange_pose_jacobian/loom");
BENCHMARK_TEMPLATE(run_case, loom::bench::KdlFlange)->Name("a_flange_pose_jacobian/kdl");
BENCHMARK_TEMPLATE(run_case, loom::bench::LoomSpheres)->Name("b_collision_points_59/loom");
BENCHMARK_TEMPLATE(run_case, loom::bench::LoomSpheres6)->Name("b6_collision_points_59_6d/loom");
BENCHMARK_TEMPLATE(run_case, loom::bench::KdlSpheres)->Name("b_collision_points_59/kdl");

BENCHMARK_MAIN();
