// Time per control cycle of the full three-layer Panda cubby fabric with all 59
// collision points, side by side with the layer-1
// fabric and the kinematics pass alone, in one run. `--callgrind N` instead
// runs N cycles of one case between callgrind's start/stop markers, for an
// instruction count per cycle (valgrind --tool=callgrind --instr-atstart=no).
#include <benchmark/benchmark.h>
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "loom/robots/panda/motion_generator.hpp"

namespace {
using loom::Scalar;
using loom::Vec;
namespace panda = loom::panda;

/// A state on the way between two cubbies: the generator run 1.5 s from
/// front-mid-left toward right-low, so every layer is active.
struct Case {
  panda::CubbyFabricModel model;
  panda::CubbyGoal goal;
  Vec<panda::dof> q, qd;
  explicit Case(int layers) {
    panda::CubbyFabricParams p;
    p.layers = layers;
    model = panda::make_cubby_fabric_model({}, p);
    const int from = model.scene.find("front-mid-left"), to = model.scene.find("right-low");
    panda::CubbyMotionGenerator gen(model);
    gen.reset(model.default_configurations[1]);
    gen.set_goal({model.scene.cubbies[from].target, from});
    // settling the arm: the status is that of the tests' same tour
    for (int i = 0; i < 3000; ++i) (void)gen.step(Scalar(1e-3));
    goal = {model.scene.cubbies[to].target, to};
    gen.set_goal(goal);
    for (int i = 0; i < 1500; ++i) (void)gen.step(Scalar(1e-3));
    q = gen.position();
    qd = gen.velocity();
  }
};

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
  const Case c(layers);
  panda::CubbyFabricData data;
  CALLGRIND_START_INSTRUMENTATION;
  // the measured call: inputs finite, its status checked by the tests
  for (long i = 0; i < n; ++i) (void)panda::evaluate_cubby_fabric(c.model, data, c.goal, c.q, c.qd);
  CALLGRIND_STOP_INSTRUMENTATION;
  std::printf("%ld cycles, qdd[0] = %g\n", n, double(data.solve.qdd(0)));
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
