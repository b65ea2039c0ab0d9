// Time per control cycle of the full three-layer Panda cubby fabric with all 59
// collision points, side by side with the layer-1
// fabric and the kinematics pass alone, in one run. `--callgrind N` instead
// runs N cycles of one case between callgrind's start/stop markers, for an
// instruction count per cycle (valgrind --tool=callgrind --instr-atstart=no).
#include <benchmark/benchmark.h>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "cubby_bench_state.hpp"

namespace {
using loom::Scalar;
using loom::Vec;
namespace panda = loom::panda;

using Case = loom::bench::CubbyBenchState;

void fabric_cycle(benchmark::State& state, int layers) {
  const Case c(layers);
  panda::CubbyFabricData data;
  for (auto _ : state) {
    // the measured call: inputs finite, its status checked by the tests
    (void)panda::evaluate_cubby_fabric(c.model, data, c.goal, c.q, c.qd);
    benchmark::DoNotOptimize(data.solve.qdd);
  }
}
void BM_cubby_fabric_layers_1_3(benchmark::State& s) { fabric_cycle(s, 3); }
void BM_cubby_fabric_layer_1(benchmark::State& s) { fabric_cycle(s, 1); }
void BM_kinematics_59_points(benchmark::State& state) {
  const Case c(3);
  panda::PandaKinematicsData<Scalar> d;
  std::array<loom::TaskState<3, panda::dof>, panda::collision_point_count> points;
  for (auto _ : state) {
    // the measured call: inputs finite, its status checked by the tests
    (void)panda::forward_kinematics(c.model.kinematics, d, c.q, c.qd);
    panda::point_states(d, c.model.collision_points, points);
    benchmark::DoNotOptimize(points[0].J);
  }
}
BENCHMARK(BM_cubby_fabric_layers_1_3);
BENCHMARK(BM_cubby_fabric_layer_1);
BENCHMARK(BM_kinematics_59_points);

int callgrind_cycles(int layers, long n) {
  loom::bench::callgrind_cubby_cycles(Case(layers), n);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc >= 3 && std::strcmp(argv[1], "--callgrind") == 0)
    return callgrind_cycles(argc >= 4 ? std::atoi(argv[3]) : 3, std::atol(argv[2]));
  if (argc >= 2 && std::strcmp(argv[1], "--help") == 0) {
    std::printf("usage: loom_bench_cubby_cycle [benchmark options] | --callgrind N [LAYERS]\n");
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
