#pragma once
// The state the cubby-cycle benchmarks measure at: the motion generator run
// 1.5 s from front-mid-left toward right-low (after 3 s to reach
// front-mid-left from the second default configuration), so every layer of
// the cubby fabric is active and the arm is between two shelves.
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
    for (int i = 0; i < 3000; ++i) gen.step(Scalar(1e-3));
    goal = {model.scene.cubbies[to].target, to};
    gen.set_goal(goal);
    for (int i = 0; i < 1500; ++i) gen.step(Scalar(1e-3));
    q = gen.position();
    qd = gen.velocity();
  }
};

}  // namespace loom::bench
