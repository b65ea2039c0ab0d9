#include "loom/robots/planar3/kinematics.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#if defined(LOOM_TEST_COUNT_ALLOCATIONS)
#include "loom/test/alloc_counter.hpp"
#endif

using loom::Scalar;
using loom::TaskState;
using loom::Vec;
namespace p3 = loom::planar3;

namespace {

// Tolerances scale with the scalar type (the float build runs these tests too).
constexpr bool is_float = sizeof(Scalar) == sizeof(float);
constexpr Scalar exact_tol = is_float ? Scalar(2e-5) : Scalar(1e-12);
constexpr Scalar fd_step = is_float ? Scalar(1e-2) : Scalar(1e-5);
constexpr Scalar fd_tol = is_float ? Scalar(2e-2) : Scalar(1e-7);
constexpr Scalar pi = std::numbers::pi_v<Scalar>;

Vec<3> random_vec(std::mt19937& rng, double span) {
  std::uniform_real_distribution<double> u(-span, span);
  return Vec<3>(Scalar(u(rng)), Scalar(u(rng)), Scalar(u(rng)));
}

}  // namespace

TEST_CASE(
    "planar3 forward kinematics puts the straight arm on the x axis and the default pose where expected") {
  const p3::ArmModel arm{};
  TaskState<2, 3> s;
  const auto ee = p3::end_effector_map(arm);
  CHECK(ee.evaluate(Vec<3>::Zero(), Vec<3>::Zero(), s) == loom::Status::ok);
  CHECK(std::abs(s.x[0] - arm.reach_m()) < exact_tol);
  CHECK(std::abs(s.x[1]) < exact_tol);
  // Default configuration [pi/2, -pi/2, -pi/2]: link 0 up, link 1 to +x, link 2 down.
  const Vec<3> q_default(pi / 2, -pi / 2, -pi / 2);
  CHECK(ee.evaluate(q_default, Vec<3>::Zero(), s) == loom::Status::ok);
  const auto& l = arm.link_length_m;
  CHECK(std::abs(s.x[0] - l[1]) < exact_tol);
  CHECK(std::abs(s.x[1] - (l[0] - l[2])) < exact_tol);
  const auto joints = p3::joint_positions(arm, q_default);
  CHECK((joints[1] - Vec<2>(0, l[0])).norm() < exact_tol);
  CHECK((joints[3] - s.x).norm() < exact_tol);
}

TEST_CASE("planar3 link-point Jacobian and Jdot*qd match central finite differences") {
  const p3::ArmModel arm{};
  std::mt19937 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec<3> q = random_vec(rng, 3.0), qd = random_vec(rng, 2.0);
    const int link = trial % 3;
    const Scalar fraction = Scalar(0.25) + Scalar(0.25) * Scalar(trial % 4);
    const p3::LinkPointMap map{arm, link, fraction};
    TaskState<2, 3> s, sp, sm;
    CHECK(map.evaluate(q, qd, s) == loom::Status::ok);
    CHECK((s.x - p3::link_point_position(arm, q, link, fraction)).norm() < exact_tol);
    CHECK((s.xd - s.J * qd).norm() < exact_tol);
    for (int j = 0; j < 3; ++j) {
      Vec<3> dq = Vec<3>::Zero();
      dq[j] = fd_step;
      REQUIRE(map.evaluate(q + dq, qd, sp) == loom::Status::ok);
      REQUIRE(map.evaluate(q - dq, qd, sm) == loom::Status::ok);
      const Vec<2> column = (sp.x - sm.x) / (2 * fd_step);
      CHECK((column - s.J.col(j)).norm() < fd_tol);
    }
    // Jdot qd = d/dt (J(q(t))) qd along q(t) = q + t qd.
    REQUIRE(map.evaluate(q + fd_step * qd, qd, sp) == loom::Status::ok);
    REQUIRE(map.evaluate(q - fd_step * qd, qd, sm) == loom::Status::ok);
    const Vec<2> jdot_qd = (sp.J - sm.J) * qd / (2 * fd_step);
    CHECK((jdot_qd - s.Jdot_qd).norm() < fd_tol * (1 + qd.squaredNorm()));
  }
}

TEST_CASE("planar3 maps reject NaN inputs and bad link indices with a status and a zero output") {
  const p3::ArmModel arm{};
  TaskState<2, 3> s;
  Vec<3> q = Vec<3>::Zero();
  q[1] = std::numeric_limits<Scalar>::quiet_NaN();
  CHECK(p3::end_effector_map(arm).evaluate(q, Vec<3>::Zero(), s) == loom::Status::non_finite_input);
  CHECK(s.J.isZero());
  CHECK(s.x.allFinite());
  CHECK(p3::LinkPointMap{arm, 3, 1}.evaluate(Vec<3>::Zero(), Vec<3>::Zero(), s) ==
        loom::Status::out_of_range);
  CHECK(p3::LinkPointMap{arm, 1, Scalar(1.5)}.evaluate(Vec<3>::Zero(), Vec<3>::Zero(), s) ==
        loom::Status::out_of_range);
}

#if defined(LOOM_TEST_COUNT_ALLOCATIONS)
TEST_CASE("planar3 kinematics allocate nothing over 10000 evaluations") {
  const p3::ArmModel arm{};
  TaskState<2, 3> s;
  Vec<3> q(Scalar(0.1), Scalar(0.2), Scalar(0.3));
  Scalar sum = 0;
  int ok = 0;
  loom::test::AllocationWindow window;
  for (int i = 0; i < 10000; ++i) {
    q[0] += Scalar(1e-4);
    ok += p3::LinkPointMap{arm, i % 3, Scalar(0.5)}.evaluate(q, q, s) == loom::Status::ok ? 1 : 0;
    sum += s.x[0];
  }
  CHECK(window.allocations() == 0);
  CHECK(ok == 10000);
  CHECK(std::isfinite(sum));
}
#endif
