#pragma once
// Seeded random joint states for the dynamics tests (host-only test helper).
#include <random>

#include "loom/sim/dynamics/panda_model.hpp"

namespace loom::sim::simtest {

// Franka docs, "Limits for Panda": q_min, q_max, dq_max (rad, rad/s).
inline const dynamics::JointVector q_min =
    (dynamics::JointVector() << -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973).finished();
inline const dynamics::JointVector q_max =
    (dynamics::JointVector() << 2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973).finished();
inline const dynamics::JointVector qd_max =
    (dynamics::JointVector() << 2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61).finished();

struct RandomJointState {
  dynamics::JointVector q, qd, qdd, tau;
};

class JointStateSampler {
 public:
  explicit JointStateSampler(std::uint64_t seed) : rng_(seed) {}
  RandomJointState next() {
    RandomJointState s;
    for (int i = 0; i < dynamics::dof; ++i) {
      s.q[i] = uniform(q_min[i], q_max[i]);
      s.qd[i] = uniform(-qd_max[i], qd_max[i]);
      s.qdd[i] = uniform(-10, 10);
      s.tau[i] = uniform(-20, 20);
    }
    return s;
  }

 private:
  Scalar uniform(Scalar lo, Scalar hi) { return std::uniform_real_distribution<Scalar>(lo, hi)(rng_); }
  std::mt19937_64 rng_;
};

}  // namespace loom::sim::simtest
