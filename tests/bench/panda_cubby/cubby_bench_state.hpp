#pragma once
// The state the cubby-cycle benchmarks measure at: the motion generator run
// 1.5 s from front-mid-left toward right-low (after 3 s to reach
// front-mid-left from the second default configuration), so every layer of
// the cubby fabric is active and the arm is between two shelves.
#include <valgrind/callgrind.h>

#include <cstdio>

#include "loom/robots/panda/motion_generator.hpp"

namespace loom::bench {

struct CubbyBenchState {
  panda::CubbyFabricModel model;
  panda::CubbyGoal goal;
  Vec<panda::dof> q, qd;
  explicit CubbyBenchState(int layers = 3) {
    panda::CubbyFabricParams p;
    p.layers = layers;
    model = panda::make_cubby_fabric_model({}, p);
    const int from = model.scene.find("front-mid-left"), to = model.scene.find("right-low");
    panda::CubbyMotionGenerator gen(model);
    gen.reset(model.default_configurations[1]);
    gen.set_goal({model.scene.cubbies[from].target, from});
    // Settling the arm: the status is that of the tests' same tour.
    for (int i = 0; i < 3000; ++i) (void)gen.step(Scalar(1e-3));
    goal = {model.scene.cubbies[to].target, to};
    gen.set_goal(goal);
    for (int i = 0; i < 1500; ++i) (void)gen.step(Scalar(1e-3));
    q = gen.position();
    qd = gen.velocity();
  }
};

/// N cubby cycles at the state between callgrind's start/stop markers (valgrind
/// --tool=callgrind --instr-atstart=no counts only those); prints one result.
inline void callgrind_cubby_cycles(const CubbyBenchState& c, long n) {
  panda::CubbyFabricData data;
  CALLGRIND_START_INSTRUMENTATION;
  // The measured call: inputs finite, its status checked by the tests.
  for (long i = 0; i < n; ++i) (void)panda::evaluate_cubby_fabric(c.model, data, c.goal, c.q, c.qd);
  CALLGRIND_STOP_INSTRUMENTATION;
  std::printf("%ld cycles, qdd[0] = %g\n", n, double(data.solve.qdd(0)));
}

}  // namespace loom::bench
