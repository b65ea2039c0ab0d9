// The Panda's gravity torque is the gradient of its potential energy
// V(q) = sum_i m_i g z_ci(q): central differences of V at random configurations
// (h = 1e-6 rad: truncation ~h^2, rounding ~eps V / h, both < 1e-7 Nm here).
#include "loom/robots/panda/gravity.hpp"

#include <doctest/doctest.h>

#include <cmath>

#include "random_configs.hpp"

using namespace loom;
using namespace loom::panda;

namespace {
double potential(const PandaModel& model, PandaKinematicsData<Scalar>& d, const Vec<dof>& q) {
  (void)forward_kinematics(model, d, q);
  double v = 0;
  for (const BodyMass& b : body_masses) {
    const PointOnFrame<Scalar> com{b.frame, Vec3<Scalar>(Scalar(b.com_m[0]), Scalar(b.com_m[1]), Scalar(b.com_m[2]))};
    v += b.mass_kg * standard_gravity_m_s2 * double(point_position(d, com).z());
  }
  return v;
}
}  // namespace

TEST_CASE("gravity_torque is the gradient of the potential energy (central differences, 1e-6 Nm)") {
  const PandaModel model;
  PandaKinematicsData<Scalar> d;
  test::PandaConfigSampler configs(5);
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const Vec<dof> q = configs.position().cast<Scalar>();
    Vec<dof> tau;
    REQUIRE(gravity_torque(model, d, q, tau) == Status::ok);
    // In single precision a step of 1e-6 rad is below the resolution of q: a larger step, and a
    // tolerance for the potential's rounding (about 1e-7 of 30 J) over it.
    const double h = sizeof(Scalar) == 8 ? 1e-6 : 1e-2;
    for (int j = 0; j < dof; ++j) {
      Vec<dof> qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      const double fd = (potential(model, d, qp) - potential(model, d, qm)) / (2 * h);
      worst = std::max(worst, std::abs(fd - double(tau(j))));
    }
  }
  MESSAGE("worst difference " << worst << " Nm");
  CHECK(worst < (sizeof(Scalar) == 8 ? 1e-6 : 1e-2));
}

TEST_CASE("gravity_torque: the first joint's axis is vertical, so it carries no gravity torque; NaN is refused") {
  const PandaModel model;
  PandaKinematicsData<Scalar> d;
  Vec<dof> tau = Vec<dof>::Constant(7);
  const Vec<dof> q = (Vec<dof>() << 0.3, -0.5, 0.2, -2.0, 0.1, 1.6, 0.7).finished();
  REQUIRE(gravity_torque(model, d, q, tau) == Status::ok);
  CHECK(std::abs(tau(0)) < 1e-12);
  CHECK(std::abs(tau(1)) > 1.0);  // the shoulder holds the arm
  Vec<dof> bad = q;
  bad(3) = std::nan("");
  const Vec<dof> before = tau;
  CHECK(gravity_torque(model, d, bad, tau) == Status::non_finite_input);
  CHECK(tau == before);
}
