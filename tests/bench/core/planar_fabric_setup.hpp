#pragma once
// The representative 3-DoF fabric of the core benchmarks: the paper's planar
// arm (robots/planar3) with one obstacle (9 repelled link points), six joint
// limits, default configuration, end-effector attractor and execution energy:
// 18 attachments, geometric form, speed control at the root.
#include "loom/core/core.hpp"
#include "loom/robots/planar3/planar_fabric.hpp"

namespace loom::bench {

inline planar3::PlanarScene<1> bench_scene() {
  planar3::PlanarScene<1> scene;
  scene.target = Vec<2>(Scalar(-0.6), Scalar(0.5));
  scene.obstacles[0].center = Vec<2>(Scalar(0.1), Scalar(0.9));
  scene.obstacles[0].radius = Scalar(0.1);
  return scene;
}

using BenchFabric = planar3::PlanarFabric<1>;

/// One control cycle's maths: forward + backward pass, root solve with speed
/// control. Returns qdd.
inline Vec<3> fabric_cycle(const BenchFabric& fabric, BenchFabric::Data& data, const SpeedControlParams& p,
                           const Vec<3>& q, const Vec<3>& qd) {
  // the measured call: inputs finite, its status checked by the tests
  (void)evaluate(fabric, data, q, qd);
  return solve_with_speed_control(data.channels, qd, std::get<0>(data.states).x.norm(), p).qdd;
}

/// A reference computation of known, fixed cost measured in the same run: the
/// 3x3 LDLT solve that is one part of the root solve.
inline Vec<3> reference_solve(const Mat<3, 3>& M, const Vec<3>& b) {
  Vec<3> x;
  // the measured call: inputs finite, its status checked by the tests
  (void)solve_metric(M, b, x);
  return x;
}

}  // namespace loom::bench
