#include "loom/robots/planar3/planar_fabric.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "loom/core/speed_control.hpp"
#if defined(LOOM_TEST_COUNT_ALLOCATIONS)
#include "loom/test/alloc_counter.hpp"
#endif

using loom::PolicyForm;
using loom::Scalar;
using loom::Vec;
namespace p3 = loom::planar3;

namespace {
constexpr bool is_float = sizeof(Scalar) == sizeof(float);
constexpr Scalar rel_tol = is_float ? Scalar(1e-3) : Scalar(1e-10);

p3::PlanarScene<1> scene() {
  p3::PlanarScene<1> s;
  s.target = Vec<2>(Scalar(0.75), Scalar(0.22));
  s.obstacles[0] = p3::Circle{Vec<2>(Scalar(0.75), Scalar(0.5)), Scalar(0.15)};
  s.joint_limit = std::numbers::pi_v<Scalar> / 2 + Scalar(0.01);
  return s;
}
}  // namespace

TEST_CASE("planar fabric has 1 attractor, 1 default, 6 limit, 9 obstacle and 1 execution attachments") {
  CHECK(p3::PlanarFabric<1>::size == 18);
  CHECK(p3::PlanarFabric<0>::size == 9);
}

TEST_CASE(
    "geometric planar fabric: geometry vanishes at rest and is HD2; Lagrangian keeps its limit force at "
    "rest") {
  const Vec<3> q(Scalar(1.4), Scalar(-1.5), Scalar(-1.2));  // joint 1 within 0.08 rad of its lower limit
  const Vec<3> qd(Scalar(0.3), Scalar(-0.4), Scalar(0.2));
  p3::PlanarFabricParams params;
  const auto geometric = p3::make_planar_fabric(scene(), params);
  p3::PlanarFabric<1>::Data data;
  CHECK(loom::is_usable(loom::evaluate(geometric, data, q, Vec<3>::Zero())));
  CHECK(data.channels.geometry.Mpi.norm() == 0);
  CHECK(loom::is_usable(loom::evaluate(geometric, data, q, qd)));
  const Vec<3> slow = data.channels.geometry.Mpi;
  CHECK(loom::is_usable(loom::evaluate(geometric, data, q, Scalar(2) * qd)));
  const Vec<3> fast = data.channels.geometry.Mpi;
  CHECK(slow.norm() > 0);
  CHECK((fast - Scalar(4) * slow).norm() <= rel_tol * fast.norm());

  params.form = PolicyForm::lagrangian;
  const auto lagrangian = p3::make_planar_fabric(scene(), params);
  CHECK(loom::is_usable(loom::evaluate(lagrangian, data, q, Vec<3>::Zero())));
  // Joint 1 (index 1) near its lower limit: the Lagrangian limit term pushes it up at rest.
  params.limit.alpha_2 = 0;
  params.limit.alpha_1 = 0;
  p3::PlanarFabric<1>::Data without;
  CHECK(loom::is_usable(loom::evaluate(p3::make_planar_fabric(scene(), params), without, q, Vec<3>::Zero())));
  CHECK(data.channels.forcing.Mpi[1] - without.channels.forcing.Mpi[1] > Scalar(1));
}

TEST_CASE(
    "planar fabric: at the target at rest the geometric fabric's forcing is zero (the target is an "
    "equilibrium)") {
  // Pick q, put the target at its end effector.
  const Vec<3> q(Scalar(1.2), Scalar(-1.0), Scalar(-0.8));
  auto s = scene();
  s.target = p3::link_point_position(p3::ArmModel{}, q, 2, Scalar(1));
  s.obstacles[0].center = Vec<2>(Scalar(-0.9), Scalar(-0.9));  // clear of the arm at q
  const auto fabric = p3::make_planar_fabric(s, p3::PlanarFabricParams{});
  p3::PlanarFabric<1>::Data data;
  CHECK(loom::is_usable(loom::evaluate(fabric, data, q, Vec<3>::Zero())));
  CHECK(data.channels.forcing.Mpi.norm() <= (is_float ? Scalar(1e-4) : Scalar(1e-12)));
  CHECK(data.channels.geometry.Mpi.norm() == 0);
}

#if defined(LOOM_TEST_COUNT_ALLOCATIONS)
TEST_CASE("planar fabric evaluation plus speed-control solve allocates nothing over 10000 cycles") {
  const auto fabric = p3::make_planar_fabric(scene(), p3::PlanarFabricParams{});
  p3::PlanarFabric<1>::Data data;
  Vec<3> q(Scalar(1.4), Scalar(-1.4), Scalar(-1.4));
  const Vec<3> qd(Scalar(0.1), Scalar(0.1), Scalar(0.1));
  const loom::SpeedControlParams speed{};
  Scalar sum = 0;
  int usable = 0;
  loom::test::AllocationWindow window;
  for (int i = 0; i < 10000; ++i) {
    q[0] += Scalar(1e-6);
    usable += loom::is_usable(loom::evaluate(fabric, data, q, qd)) ? 1 : 0;
    sum += loom::solve_with_speed_control(data.channels, qd, Scalar(0.2), speed).qdd[0];
  }
  CHECK(window.allocations() == 0);
  CHECK(usable == 10000);
  CHECK(std::isfinite(sum));
}
#endif
