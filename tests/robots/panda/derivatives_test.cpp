// Point Jacobians and Jdot*qd of the velocity recursion against finite
// differences of the forward pass itself.
#include <doctest/doctest.h>

#include <vector>

#include "loom/robots/panda/kinematics.hpp"
#include "random_configs.hpp"

using namespace loom::panda;
using V7 = Eigen::Matrix<double, 7, 1>;

namespace {

/// The points checked: every collision-sphere centre, plus each frame's
/// origin and an off-axis point on every moving frame. Host-only (vector).
std::vector<PointOnFrame<double>> test_points() {
  std::vector<PointOnFrame<double>> pts;
  for (const auto& p : collision_sphere_centers<double>()) pts.push_back(p);
  for (int f = 1; f < frame_count; ++f) {
    pts.push_back({static_cast<Frame>(f), Vec3<double>::Zero()});
    pts.push_back({static_cast<Frame>(f), Vec3<double>(0.05, -0.07, 0.11)});
  }
  return pts;
}

PandaKinematicsData<double> pass(const V7& q, const V7& qd) {
  PandaKinematicsData<double> d;
  REQUIRE(forward_kinematics(PandaModel{}, d, q, qd) == loom::Status::ok);
  return d;
}

constexpr int kConfigs = 200;

}  // namespace

TEST_CASE("point Jacobians (linear and angular) match central differences of the pose to 1e-8") {
  // h = 1e-6 rad: truncation ~h^2 |x'''| ~ 1e-12, rounding ~ eps/h ~ 2e-10.
  const double h = 1e-6, tol = 1e-8;
  loom::test::PandaConfigSampler sampler(3);
  const auto points = test_points();
  for (int c = 0; c < kConfigs; ++c) {
    const V7 q = sampler.position();
    const auto d0 = pass(q, V7::Zero());
    std::array<PandaKinematicsData<double>, 7> plus, minus;
    for (int j = 0; j < 7; ++j) {
      plus[j] = pass(q + h * V7::Unit(j), V7::Zero());
      minus[j] = pass(q - h * V7::Unit(j), V7::Zero());
    }
    double worst = 0;
    for (const auto& p : points) {
      Eigen::Matrix<double, 6, 7> J;
      point_jacobian(d0, p, J);
      const int f = frame_index(p.frame);
      for (int j = 0; j < 7; ++j) {
        const Vec3<double> dx = (point_position(plus[j], p) - point_position(minus[j], p)) / (2 * h);
        // dR/dq_j R^T = skew(omega_j): read omega_j off the skew matrix.
        const Mat3<double> W =
            (plus[j].rotation[f] - minus[j].rotation[f]) / (2 * h) * d0.rotation[f].transpose();
        const Vec3<double> dw(W(2, 1), W(0, 2), W(1, 0));
        worst = std::max(worst, (J.col(j).head<3>() - dx).cwiseAbs().maxCoeff());
        worst = std::max(worst, (J.col(j).tail<3>() - dw).cwiseAbs().maxCoeff());
      }
      Eigen::Matrix<double, 3, 7> J3;
      point_position_jacobian(d0, p, J3);
      CHECK(J3 == J.topRows<3>());
    }
    INFO("config " << c << ": worst Jacobian difference " << worst);
    CHECK(worst <= tol);
  }
}

TEST_CASE("Jdot*qd from the velocity recursion matches differences of J(q + h qd) qd to 1e-6 relative") {
  // Central difference along qd: (J(q + h qd) - J(q - h qd)) qd / 2h, h = 1e-6 s.
  // Relative to |Jdot qd|, floored at 1e-2 (m/s^2 or rad/s^2) where the bias
  // itself is nearly zero.
  const double h = 1e-6, rel = 1e-6, floor = 1e-2;
  loom::test::PandaConfigSampler sampler(4);
  const auto points = test_points();
  for (int c = 0; c < kConfigs; ++c) {
    const V7 q = sampler.position();
    const V7 qd = sampler.velocity();
    const auto d0 = pass(q, qd);
    const auto dp = pass(q + h * qd, V7::Zero());
    const auto dm = pass(q - h * qd, V7::Zero());
    double worst = 0;
    for (const auto& p : points) {
      Eigen::Matrix<double, 6, 7> Jp, Jm;
      point_jacobian(dp, p, Jp);
      point_jacobian(dm, p, Jm);
      const Eigen::Matrix<double, 6, 1> fd = (Jp - Jm) * qd / (2 * h);
      const Eigen::Matrix<double, 6, 1> bias = point_bias_acceleration(d0, p);
      worst = std::max(worst, (bias.head<3>() - fd.head<3>()).norm() / std::max(fd.head<3>().norm(), floor));
      worst = std::max(worst, (bias.tail<3>() - fd.tail<3>()).norm() / std::max(fd.tail<3>().norm(), floor));
      PointState<double> st;
      point_state(d0, p, st);
      CHECK((st.Jdot_qd - bias.head<3>()).cwiseAbs().maxCoeff() <= 1e-15);
    }
    INFO("config " << c << ": worst relative Jdot*qd difference " << worst);
    CHECK(worst <= rel);
  }
}

TEST_CASE("velocities of the recursion equal J qd for every point and frame to 1e-12") {
  loom::test::PandaConfigSampler sampler(5);
  const auto points = test_points();
  for (int c = 0; c < kConfigs; ++c) {
    const V7 q = sampler.position();
    const V7 qd = sampler.velocity();
    const auto d = pass(q, qd);
    for (const auto& p : points) {
      PointState<double> st;
      point_state(d, p, st);
      Eigen::Matrix<double, 6, 7> J;
      point_jacobian(d, p, J);
      CHECK((st.xd - J.topRows<3>() * qd).cwiseAbs().maxCoeff() <= 1e-12);
      CHECK((d.angular_velocity_rad_s[frame_index(p.frame)] - J.bottomRows<3>() * qd).cwiseAbs().maxCoeff() <=
            1e-12);
      CHECK((st.x - point_position(d, p)).cwiseAbs().maxCoeff() == 0.0);
      CHECK((st.J - J.topRows<3>()).cwiseAbs().maxCoeff() == 0.0);
    }
  }
}

TEST_CASE("Jacobian columns of joints after a point's frame are zero") {
  loom::test::PandaConfigSampler sampler(6);
  const auto d = pass(sampler.position(), sampler.velocity());
  for (int f = 0; f < frame_count; ++f) {
    Eigen::Matrix<double, 6, 7> J;
    J.setConstant(7.0);
    point_jacobian(d, PointOnFrame<double>{static_cast<Frame>(f), Vec3<double>(0.1, 0.2, 0.3)}, J);
    const int n = moving_joint_count(static_cast<Frame>(f));
    for (int j = 0; j < 7; ++j) {
      INFO("frame " << f << " joint " << j + 1);
      if (j >= n)
        CHECK(J.col(j).isZero(0.0));
      else
        CHECK_FALSE(J.col(j).isZero(1e-3));
    }
  }
}
