// The cubby fabric's collision spheres against the simulator's capsule check:
// "fabric clearance > 0" must imply "no simulator contact". The spheres
// (robots/panda capsule_cover.hpp) cover Franka's capsules with spheres d =
// capsule_cover_inflation_m larger, so per configuration
//   capsule clearance - d <= sphere clearance <= capsule clearance  while apart,
//   sphere clearance < 0                                             in contact,
// here checked with the simulator's own kinematics, capsule table and
// capsule-box distance (sim/scene, golden-section search to 1e-9 of a segment)
// against the fabric's kinematics and box distance, over seeded random
// configurations on two bases.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "loom/robots/panda/cubby_fabric.hpp"
#include "loom/sim/scene/scene.hpp"
#include "loom/test/effort.hpp"

using namespace loom;

namespace {

constexpr int table_wall = static_cast<int>(panda::cubby_wall_count) - 1;  // the last wall

/// The shelf walls as the simulator's scene (what loom-paper's sim plant checks; the
/// table is left out there because Franka's link0/link1 capsules reach below it).
sim::scene::Scene sim_walls(const panda::CubbyScene& scene) {
  sim::scene::Scene out;
  for (int i = 0; i < table_wall; ++i) {
    const panda::OrientedBox& w = scene.walls[i];
    out.boxes.push_back(sim::scene::SceneBox{"wall", w.center, w.half_extents, std::atan2(w.sin_yaw, w.cos_yaw)});
  }
  return out;
}

/// Smallest clearance of the simulator's capsules 2..11 (links 2..7 and the hand) to the walls,
/// computed the way sim::scene::ContactMonitor does (its kinematics, its capsule table).
double capsule_clearance(const sim::dynamics::Model& model, sim::dynamics::Data& data, const sim::scene::Scene& walls,
                         const Vec<7>& q) {
  sim::dynamics::JointVector qs;
  for (int j = 0; j < 7; ++j) qs(j) = q(j);
  sim::dynamics::update_kinematics(model, data, qs);
  const sim::dynamics::RigidTransform h = sim::dynamics::link7_to_hand();
  const sim::dynamics::RigidTransform& l7 = data.link_pose[6];
  const sim::dynamics::RigidTransform hand{l7.rotation * h.rotation, l7.translation + l7.rotation * h.translation};
  double best = 1e9;
  const auto& caps = sim::scene::panda_capsules();
  for (std::size_t c = 2; c < caps.size(); ++c) {
    const sim::dynamics::RigidTransform& pose = caps[c].link == 8 ? hand : data.link_pose[caps[c].link - 1];
    const sim::dynamics::Vec3 a = pose.translation + pose.rotation * caps[c].a;
    const sim::dynamics::Vec3 b = pose.translation + pose.rotation * caps[c].b;
    for (const sim::scene::SceneBox& box : walls.boxes)
      best = std::min(best, -double(sim::scene::capsule_box_depth(a, b, caps[c].radius, box)));
  }
  return best;
}

/// Smallest clearance of the fabric's collision spheres to the same walls (table excluded).
double sphere_clearance(const panda::CubbyFabricModel& m, panda::PandaKinematicsData<Scalar>& d,
                        const Vec<7>& q) {
  REQUIRE(panda::forward_kinematics(m.kinematics, d, q) == loom::Status::ok);
  double best = 1e9;
  for (int k = panda::fitted_point_count; k < panda::collision_point_count; ++k) {
    const Vec<3> p = panda::point_position(d, m.collision_points[k]);
    for (int i = 0; i < table_wall; ++i)
      best =
          std::min(best, double(panda::distance_to_box(m.scene.walls[i], p).distance - m.collision_radii[k]));
  }
  return best;
}

}  // namespace

TEST_CASE("robots/panda's copy of Franka's capsules equals the simulator's (links 2..7 and the hand)") {
  const auto& sim_caps = sim::scene::panda_capsules();
  REQUIRE(sim_caps.size() == std::size_t(panda::franka_capsule_count) + 2);  // + link0, link1
  for (int c = 0; c < panda::franka_capsule_count; ++c) {
    const sim::scene::ArmCapsule& s = sim_caps[std::size_t(c) + 2];
    const panda::CollisionCapsule& p = panda::franka_capsules[c];
    const panda::Frame expected = s.link == 8 ? panda::Frame::hand : static_cast<panda::Frame>(s.link);
    CHECK(p.frame == expected);
    for (int i = 0; i < 3; ++i) {
      CHECK(p.a_m[i] == double(s.a(i)));
      CHECK(p.b_m[i] == double(s.b(i)));
    }
    CHECK(p.radius_m == double(s.radius));
  }
}

TEST_CASE(
    "every capsule is covered: end points are centres, neighbours at most 2 sqrt((R+d)^2 - R^2) apart") {
  const auto spheres = panda::capsule_cover_spheres<double>();
  const double d = panda::capsule_cover_inflation_m;
  for (int c = 0; c < panda::franka_capsule_count; ++c) {
    const panda::CollisionCapsule& cap = panda::franka_capsules[c];
    const Eigen::Vector3d a(cap.a_m[0], cap.a_m[1], cap.a_m[2]), b(cap.b_m[0], cap.b_m[1], cap.b_m[2]);
    std::vector<Eigen::Vector3d> centres;
    for (const auto& s : spheres)
      if (s.capsule == c) {
        CHECK(s.center.frame == cap.frame);
        CHECK(s.radius_m == doctest::Approx(cap.radius_m + d).epsilon(1e-12));
        centres.push_back(s.center.offset_m);
      }
    REQUIRE(!centres.empty());
    if (centres.size() == 1) {
      // One sphere at the middle covers a segment of length <= 2 d.
      CHECK((a - b).norm() <= 2 * d + 1e-12);
      CHECK((centres[0] - (a + b) / 2).norm() < 1e-12);
      continue;
    }
    CHECK((centres.front() - a).norm() < 1e-12);
    CHECK((centres.back() - b).norm() < 1e-12);
    const double max_spacing =
        2 * std::sqrt((cap.radius_m + d) * (cap.radius_m + d) - cap.radius_m * cap.radius_m);
    for (std::size_t i = 1; i < centres.size(); ++i)
      CHECK((centres[i] - centres[i - 1]).norm() <= max_spacing + 1e-12);
  }
}

TEST_CASE(
    "fabric sphere clearance lower-bounds the simulator's capsule clearance, and is at most d below it "
    "(20,000 seeded configurations, two bases, tolerance 1e-6 m; a tenth under sanitizers and emulation)") {
  const sim::dynamics::Model model = sim::dynamics::make_model();
  sim::dynamics::Data data;
  panda::PandaKinematicsData<Scalar> kin;
  std::mt19937_64 rng(20261217);
  const double d = panda::capsule_cover_inflation_m, tol = 1e-6;
  const panda::BasePose bases[] = {{}, {Scalar(-0.1), Scalar(0.1), Scalar(0)}};
  for (const panda::BasePose& base : bases) {
    const panda::CubbyFabricModel m = panda::make_cubby_fabric_model(base);
    const sim::scene::Scene walls = sim_walls(m.scene);
    int near = 0, touching = 0;
    double worst_above = -1e9, worst_below = -1e9;
    const int samples = test::scaled_count(10000);
    for (int n = 0; n < samples; ++n) {
      Vec<7> q;
      // Half the samples near the default configurations (where the cubby runs are), half over the box.
      const bool local = n % 2 == 0;
      const Vec<7>& q0 = m.default_configurations[std::size_t(n / 2) % m.default_configurations.size()];
      for (int j = 0; j < 7; ++j) {
        const double lo = panda::PandaModel::q_min_rad[j], hi = panda::PandaModel::q_max_rad[j];
        const double x = local ? std::uniform_real_distribution<double>(-0.8, 0.8)(rng) + double(q0(j))
                               : std::uniform_real_distribution<double>(lo, hi)(rng);
        q(j) = Scalar(std::clamp(x, lo, hi));
      }
      const double cap = capsule_clearance(model, data, walls, q);
      const double sph = sphere_clearance(m, kin, q);
      if (std::fabs(cap) < 0.05) ++near;
      // Apart: the capsule point nearest a wall is at distance cap from it and inside a
      // sphere, so sph <= cap. In contact: a capsule point inside a wall lies in a sphere,
      // so sph < 0 (the amount is not comparable: the simulator's depth counts from the
      // segment, through a 2 cm wall). Always: the centres lie on the segments, sph >= cap - d.
      const bool ok = cap >= 0 ? sph <= cap + tol : sph < 0;
      if (cap >= 0) worst_above = std::max(worst_above, sph - cap);
      if (cap < 0) ++touching;
      worst_below = std::max(worst_below, cap - d - sph);
      if (!ok || sph < cap - d - tol) {
        CAPTURE(n);
        CAPTURE(cap);
        CAPTURE(sph);
        CHECK(ok);
        CHECK(sph >= cap - d - tol);
      }
    }
    MESSAGE("base (" << base.x << ", " << base.y << ", " << base.yaw << "): " << near
                     << " samples within 5 cm of a wall, " << touching
                     << " in contact; max(sphere - capsule) while apart = " << worst_above
                     << " m, max(capsule - d - sphere) = " << worst_below << " m");
    CHECK(near > samples / 20);  // the property is exercised near contact, not only far away
    CHECK(touching > samples / 100);
  }
}
