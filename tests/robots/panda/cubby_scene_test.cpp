// Properties of the cubby scene geometry (robots/panda/cubby_scene.hpp).
#include "loom/robots/panda/cubby_scene.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>

using loom::Scalar;
using loom::Vec;
namespace panda = loom::panda;

namespace {
constexpr Scalar tol = sizeof(Scalar) == 8 ? Scalar(1e-7) : Scalar(2e-3);
}

TEST_CASE("box distance gradient matches central finite differences of the distance") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const panda::OrientedBox box =
      panda::OrientedBox::make(Vec<3>(0.3, -0.2, 0.5), Vec<3>(0.1, 0.2, 0.05), Scalar(0.4));
  for (int i = 0; i < 500; ++i) {
    const Vec<3> p = box.center + Vec<3>(Scalar(u(rng)) * Scalar(0.4), Scalar(u(rng)) * Scalar(0.4),
                                         Scalar(u(rng)) * Scalar(0.3));
    const panda::BoxDistance d = panda::distance_to_box(box, p);
    const Scalar h = sizeof(Scalar) == 8 ? Scalar(1e-6) : Scalar(1e-3);
    Vec<3> fd;
    for (int k = 0; k < 3; ++k) {
      Vec<3> e = Vec<3>::Zero();
      e(k) = h;
      fd(k) = (panda::distance_to_box(box, p + e).distance - panda::distance_to_box(box, p - e).distance) /
              (2 * h);
    }
    // Skip points within 2h of a medial surface (gradient undefined there).
    const Vec<3> fd_unit = fd.normalized();
    if (std::abs(fd.norm() - 1) > Scalar(1e-2)) continue;
    CHECK((fd_unit - d.gradient).norm() < Scalar(1e-2));
    // The closest point lies on the surface: distance from it along the gradient reproduces p.
    CHECK((d.closest + d.distance * d.gradient - p).norm() < tol * 10);
  }
}

TEST_CASE("every reachable target lies inside its cubby, clear of every wall") {
  const panda::CubbyScene scene = panda::make_cubby_scene();
  int reachable = 0;
  for (const panda::Cubby& c : scene.cubbies) {
    if (!c.reachable) continue;
    ++reachable;
    const panda::BoxDistance d = scene.distance(c.target);
    CHECK(d.distance > Scalar(0.12));  // 0.15 half-width minus half a wall, minus rounding
    CHECK((c.target - c.opening_center).dot(c.outward) == doctest::Approx(-panda::CubbyLayout::target_depth));
    CHECK((c.waypoint - c.opening_center).dot(c.outward) ==
          doctest::Approx(panda::CubbyLayout::waypoint_offset));
    CHECK(scene.distance(c.waypoint).distance > Scalar(0.1));
  }
  CHECK(reachable == static_cast<int>(panda::reachable_cubby_count));
  CHECK(scene.find("front-mid-center") >= 0);
  CHECK(scene.find("no-such-cubby") == -1);
}

TEST_CASE("moving the base moves the scene rigidly the other way") {
  const panda::BasePose base{Scalar(-0.1), Scalar(0.1), Scalar(M_PI / 6)};
  const panda::CubbyScene world = panda::make_cubby_scene();
  const panda::CubbyScene moved = panda::make_cubby_scene(base);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  const Scalar c = std::cos(base.yaw), s = std::sin(base.yaw);
  for (int i = 0; i < 200; ++i) {
    const Vec<3> p_base(Scalar(u(rng)), Scalar(u(rng)), Scalar(0.5 + 0.5 * u(rng)));
    const Vec<3> p_world(c * p_base.x() - s * p_base.y() + base.x, s * p_base.x() + c * p_base.y() + base.y,
                         p_base.z());
    CHECK(moved.distance(p_base).distance == doctest::Approx(world.distance(p_world).distance).epsilon(tol));
  }
}
