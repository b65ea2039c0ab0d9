#pragma once
// Collision spheres that cover Franka's own collision capsules, for the cubby
// fabric. The simulator judges contact with these capsules (sim/scene,
// panda_capsules(): franka_description's coarse collision model), while the
// cuRobo spheres of PandaModel are fitted to the meshes and lie partly inside
// them: the fabric could see 34 mm of clearance where a capsule touched a wall
// (the 1,000,000-cycle fault soak). Here every capsule (segment a-b, radius R)
// is covered by spheres of radius R + d centred on its segment, spaced at most
// 2 sqrt((R + d)^2 - R^2) apart and including both end points (one sphere at
// the middle when the segment is at most 2 d long). Then every point of the
// capsule lies in some sphere, and for any convex obstacle
//   capsule clearance - d <= min over its spheres (centre distance - (R + d)) <= capsule clearance:
// (right) the capsule point nearest the obstacle lies in a sphere, and a
// point's distance to a convex set is 1-Lipschitz; (left) every centre lies on
// the segment. So "sphere clearance > 0" implies "no capsule contact", and the
// spheres see at most d more than the capsules (tests/robots/panda, cubby_fabric_test.cpp).
//
// The capsules are copied from the same source as sim/scene (franka_description
// robots/common/franka_arm.xacro and end_effectors/common/franka_hand.xacro
// @b299b39d, tests/data/panda/panda_reference.md 5.3), in our frames
// (URDF link frames; link7's sub-frame rotated +pi/4 about z already applied;
// hand = flange rotated -pi/4). A test compares the two copies. link0 (fixed)
// and link1 are left out: link1's capsule lies on joint 1's axis, so no joint
// moves it relative to the scene, and no fabric term on it could act (it
// reaches below the table top, z = 0, where the robot is mounted).
#include <array>

#include "loom/robots/panda/kinematics.hpp"

namespace loom::panda {

/// A capsule of a collision model: segment a-b in `frame`, radius.
struct CollisionCapsule {
  Frame frame;
  std::array<double, 3> a_m, b_m;
  double radius_m;
};

inline constexpr int franka_capsule_count = 10;

/// Franka's collision capsules of the moving links from link2 on (see above).
inline constexpr std::array<CollisionCapsule, franka_capsule_count> franka_capsules{{
    {Frame::link2, {0, 0, -0.06}, {0, 0, 0.06}, 0.06},
    {Frame::link3, {0, 0, -0.22}, {0, 0, -0.07}, 0.06},
    {Frame::link4, {0, 0, -0.06}, {0, 0, 0.06}, 0.06},
    {Frame::link5, {0, 0, -0.31}, {0, 0, -0.21}, 0.06},
    {Frame::link5, {0, 0.08, -0.2}, {0, 0.08, -0.06}, 0.025},
    {Frame::link6, {0, 0, -0.07}, {0, 0, 0.01}, 0.05},
    {Frame::link7, {0, 0, -0.06}, {0, 0, 0.08}, 0.04},
    {Frame::link7, {0.0388909, 0.0388909, 0.082}, {0.0459619, 0.0459619, 0.082}, 0.03},
    {Frame::hand, {0, -0.05, 0.04}, {0, 0.05, 0.04}, 0.04},
    {Frame::hand, {0, -0.05, 0.1}, {0, 0.05, 0.1}, 0.02},
}};

/// How much larger than its capsule each covering sphere is, metres (ours:
/// 5 mm gives 39 spheres, fewer than the 59 cuRobo ones; 10 mm gives 32).
inline constexpr double capsule_cover_inflation_m = 0.005;

/// Spheres covering one capsule with inflation d (see the header comment).
constexpr int capsule_cover_sphere_count(const CollisionCapsule& c, double d) {
  double length2 = 0;
  for (int i = 0; i < 3; ++i) length2 += (c.b_m[i] - c.a_m[i]) * (c.b_m[i] - c.a_m[i]);
  if (length2 <= 4 * d * d) return 1;
  const double r = c.radius_m + d;
  const double max_spacing2 = 4 * (r * r - c.radius_m * c.radius_m);
  int k = 2;
  while (length2 > max_spacing2 * double(k - 1) * double(k - 1)) ++k;
  return k;
}

constexpr int capsule_cover_total(double d) {
  int n = 0;
  for (const CollisionCapsule& c : franka_capsules) n += capsule_cover_sphere_count(c, d);
  return n;
}

inline constexpr int capsule_cover_count = capsule_cover_total(capsule_cover_inflation_m);

/// One covering sphere: centre on a frame, radius, and the capsule it covers.
template <typename S>
struct CoverSphere {
  PointOnFrame<S> center{};
  S radius_m = S(0);
  int capsule = -1;
};

/// The covering spheres, capsule by capsule, equally spaced from a to b.
template <typename S>
std::array<CoverSphere<S>, capsule_cover_count> capsule_cover_spheres() {
  std::array<CoverSphere<S>, capsule_cover_count> out{};
  int n = 0;
  for (int c = 0; c < franka_capsule_count; ++c) {
    const CollisionCapsule& cap = franka_capsules[c];
    const int k = capsule_cover_sphere_count(cap, capsule_cover_inflation_m);
    for (int i = 0; i < k; ++i) {
      const double t = k == 1 ? 0.5 : double(i) / double(k - 1);
      CoverSphere<S>& s = out[n++];
      s.center.frame = cap.frame;
      s.center.offset_m = Vec3<S>(S(cap.a_m[0] + t * (cap.b_m[0] - cap.a_m[0])),
                                  S(cap.a_m[1] + t * (cap.b_m[1] - cap.a_m[1])),
                                  S(cap.a_m[2] + t * (cap.b_m[2] - cap.a_m[2])));
      s.radius_m = S(cap.radius_m + capsule_cover_inflation_m);
      s.capsule = c;
    }
  }
  return out;
}

}  // namespace loom::panda
