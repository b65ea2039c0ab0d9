// Internal consistency of the rigid-body algorithms (no external reference).
#include <doctest/doctest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "loom/sim/dynamics/integrator.hpp"
#include "loom/sim/dynamics/panda_model.hpp"
#include "loom/test/effort.hpp"
#include "random_states.hpp"
#if defined(LOOM_HAVE_ALLOC_COUNTER)
#include "loom/test/alloc_counter.hpp"
#endif

using namespace loom;
using namespace loom::sim;
using namespace loom::sim::dynamics;

TEST_CASE("ABA accelerations equal CRBA mass matrix solve with RNEA bias to 1e-10") {
  for (bool friction : {false, true}) {
    const dynamics::Model model = dynamics::make_model({.with_hand = true, .friction = friction});
    dynamics::Data data;
    simtest::JointStateSampler sampler(7);
    double worst = 0;
    for (int n = 0; n < 1000; ++n) {
      const simtest::RandomJointState s = sampler.next();
      rnea(model, data, s.q, s.qd, dynamics::JointVector::Zero());
      const dynamics::JointVector bias = data.tau;
      crba(model, data, s.q);
      const dynamics::JointVector tau_net = s.tau - friction_torque(model, s.qd);
      const dynamics::JointVector expected = data.mass.ldlt().solve(tau_net - bias);
      const dynamics::JointVector& qdd = forward_dynamics(model, data, s.q, s.qd, s.tau);
      worst = std::max(worst, (qdd - expected).cwiseAbs().maxCoeff());
    }
    MESSAGE("friction " << friction << ": max |qdd_ABA - qdd_CRBA| = " << worst << " rad/s^2");
    CHECK(worst < 1e-10);
  }
}

TEST_CASE("RNEA of the ABA acceleration returns the applied torque (inverse of forward dynamics)") {
  const dynamics::Model model = dynamics::make_model();
  dynamics::Data data;
  simtest::JointStateSampler sampler(11);
  for (int n = 0; n < 200; ++n) {
    const simtest::RandomJointState s = sampler.next();
    aba(model, data, s.q, s.qd, s.tau);
    const dynamics::JointVector qdd = data.qdd;
    rnea(model, data, s.q, s.qd, qdd);
    CHECK((data.tau - s.tau).cwiseAbs().maxCoeff() < 1e-10);
  }
}

TEST_CASE("mass matrix is symmetric positive definite and equals RNEA columns") {
  const dynamics::Model model = dynamics::make_model();
  dynamics::Data data;
  simtest::JointStateSampler sampler(3);
  for (int n = 0; n < 100; ++n) {
    const simtest::RandomJointState s = sampler.next();
    crba(model, data, s.q);
    const Mat<7, 7> m = data.mass;
    CHECK((m - m.transpose()).cwiseAbs().maxCoeff() == 0.0);
    CHECK(Eigen::SelfAdjointEigenSolver<Mat<7, 7>>(m).eigenvalues().minCoeff() > 0);
    for (int j = 0; j < 7; ++j) {
      rnea(model, data, s.q, dynamics::JointVector::Zero(), dynamics::JointVector::Unit(j), false);
      CHECK((data.tau - m.col(j)).cwiseAbs().maxCoeff() < 1e-12);
    }
  }
}

TEST_CASE("gravity torque equals the gradient of the potential energy (central differences, 1e-6 Nm)") {
  const dynamics::Model model = dynamics::make_model();
  dynamics::Data data;
  simtest::JointStateSampler sampler(5);
  for (int n = 0; n < 20; ++n) {
    const simtest::RandomJointState s = sampler.next();
    rnea(model, data, s.q, dynamics::JointVector::Zero(), dynamics::JointVector::Zero(), true);
    const dynamics::JointVector g = data.tau;
    for (int j = 0; j < 7; ++j) {
      const Scalar h = 1e-6;
      dynamics::JointVector qp = s.q, qm = s.q;
      qp[j] += h;
      qm[j] -= h;
      const Scalar dU = (energy(model, data, qp, dynamics::JointVector::Zero()).potential -
                         energy(model, data, qm, dynamics::JointVector::Zero()).potential) /
                        (2 * h);
      CHECK(std::abs(dU - g[j]) < 1e-6);
    }
  }
}

TEST_CASE("hand payload reproduces the published gravity torque at the docs echo_robot_state pose (0.1 Nm)") {
  // panda_reference.md 3.5: Gaz p-hat + 0.73 kg hand, computed at the docs' q:
  // [0, -4.560, -0.264, 21.878, 0.659, 2.201, -0.000] Nm (measured tau_J J4 = 21.81 Nm).
  const dynamics::Model model = dynamics::make_model();
  dynamics::Data data;
  const dynamics::JointVector q =
      (dynamics::JointVector() << 0.0167305, -0.762614, -0.0207622, -2.34352, -0.0305686, 1.53975, 0.753872)
          .finished();
  rnea(model, data, q, dynamics::JointVector::Zero(), dynamics::JointVector::Zero(), true);
  const dynamics::JointVector expected =
      (dynamics::JointVector() << 0, -4.560, -0.264, 21.878, 0.659, 2.201, 0).finished();
  MESSAGE("g(q) = " << data.tau.transpose());
  // The reference used libfranka's flange-frame CoM; ours is in the hand frame (~7 mm apart),
  // and J1 is not exactly 0 here (q1 != 0 makes no difference about a vertical axis: it is 0).
  CHECK((data.tau - expected).cwiseAbs().maxCoeff() < 0.1);
}

TEST_CASE(
    "total energy is conserved without friction and torque: 10 s drift RK4 < 1e-8 J, Euler < 10% of E0 "
    "(1 s under sanitizers and emulation)") {
  // From a fast random state (E0 = 61.9 J). Measured drift over 10 s at 10 kHz: RK4 5.2e-10 J,
  // semi-implicit Euler 2.64 J on x86-64 and 4.01 J on aarch64 (where GCC fuses multiply-adds:
  // the 10 s motion is chaotic, so a different rounding gives a different trajectory).
  // Semi-implicit Euler in (q, qd) is not symplectic when M depends on q, so its error is
  // first order in h (checked below), not bounded: its bound here is a sanity bound.
  const dynamics::Model model = dynamics::make_model();
  dynamics::Data data;
  simtest::JointStateSampler sampler(42);
  const simtest::RandomJointState s = sampler.next();
  for (dynamics::IntegrationMethod method : {dynamics::IntegrationMethod::rk4, dynamics::IntegrationMethod::semi_implicit_euler}) {
    dynamics::ChainState<7> state{s.q, s.qd};
    const Scalar e0 = energy(model, data, state.q, state.qd).total();
    Scalar worst = 0;
    const int cycles = test::scaled_count(10000);
    for (int cycle = 0; cycle < cycles; ++cycle) {  // 10 s of 1 ms cycles, 10 substeps each
      dynamics::integrate_cycle(model, data, state, dynamics::JointVector::Zero(), 1e-3, 10, method);
      if (cycle % 10 == 9)
        worst = std::max(worst, std::abs(energy(model, data, state.q, state.qd).total() - e0));
    }
    MESSAGE(std::string(to_string(method))
            << ": E0 = " << e0 << " J, max |E - E0| over " << cycles / 1000 << " s = " << worst << " J");
    CHECK(worst < (method == dynamics::IntegrationMethod::rk4 ? 1e-8 : 0.1 * e0));
  }
}

TEST_CASE(
    "semi-implicit Euler energy error is first order in the step (10x smaller step, 5-20x smaller drift)") {
  const dynamics::Model model = dynamics::make_model();
  dynamics::Data data;
  simtest::JointStateSampler sampler(42);
  const simtest::RandomJointState s = sampler.next();
  Scalar drift[2] = {0, 0};
  const int substeps[2] = {10, 100};
  for (int k = 0; k < 2; ++k) {
    dynamics::ChainState<7> state{s.q, s.qd};
    const Scalar e0 = energy(model, data, state.q, state.qd).total();
    for (int cycle = 0; cycle < 1000; ++cycle) {
      dynamics::integrate_cycle(model, data, state, dynamics::JointVector::Zero(), 1e-3, substeps[k],
                      dynamics::IntegrationMethod::semi_implicit_euler);
      drift[k] = std::max(drift[k], std::abs(energy(model, data, state.q, state.qd).total() - e0));
    }
  }
  MESSAGE("1 s drift at 10 kHz " << drift[0] << " J, at 100 kHz " << drift[1] << " J");
  CHECK(drift[0] / drift[1] > 5);
  CHECK(drift[0] / drift[1] < 20);
}

TEST_CASE("friction dissipates energy: with Gaz friction total energy never increases at zero torque") {
  const dynamics::Model model = dynamics::make_model({.with_hand = true, .friction = true});
  dynamics::Data data;
  simtest::JointStateSampler sampler(9);
  const simtest::RandomJointState s = sampler.next();
  dynamics::ChainState<7> state{s.q, s.qd};
  Scalar previous = energy(model, data, state.q, state.qd).total();
  for (int cycle = 0; cycle < 2000; ++cycle) {
    dynamics::integrate_cycle(model, data, state, dynamics::JointVector::Zero(), 1e-3, 10, dynamics::IntegrationMethod::rk4);
    const Scalar e = energy(model, data, state.q, state.qd).total();
    // Gaz's smooth model has a small offset (phi3) so tau_f(qd) qd can be < 0 in a narrow band
    // around qd = 0: allow 1e-6 J per cycle.
    CHECK(e <= previous + 1e-6);
    previous = e;
  }
}

TEST_CASE("integration is deterministic bit for bit") {
  const dynamics::Model model = dynamics::make_model({.with_hand = true, .friction = true});
  dynamics::Data d1, d2;
  simtest::JointStateSampler sampler(1);
  const simtest::RandomJointState s = sampler.next();
  dynamics::ChainState<7> a{s.q, s.qd}, b{s.q, s.qd};
  for (int c = 0; c < 500; ++c) {
    dynamics::integrate_cycle(model, d1, a, s.tau, 1e-3, 10, dynamics::IntegrationMethod::semi_implicit_euler);
    dynamics::integrate_cycle(model, d2, b, s.tau, 1e-3, 10, dynamics::IntegrationMethod::semi_implicit_euler);
  }
  CHECK(a.q == b.q);
  CHECK(a.qd == b.qd);
}

#if defined(LOOM_HAVE_ALLOC_COUNTER)
TEST_CASE("dynamics algorithms and integration do not allocate") {
  const dynamics::Model model = dynamics::make_model({.with_hand = true, .friction = true});
  dynamics::Data data;
  dynamics::ChainState<7> state;
  state.q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
  loom::test::AllocationWindow window;
  for (int c = 0; c < 100; ++c) {
    dynamics::integrate_cycle(model, data, state, dynamics::JointVector::Zero(), 1e-3, 10, dynamics::IntegrationMethod::rk4);
    crba(model, data, state.q);
    rnea(model, data, state.q, state.qd, dynamics::JointVector::Zero());
  }
  CHECK(window.allocations() == 0);
}
#endif
