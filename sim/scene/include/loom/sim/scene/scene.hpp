#pragma once
// Scenes for the simulator: boxes (and the paper's cubby shelves, expanded into
// boxes), loaded from a small text format, and a contact check between the
// arm's collision capsules and the boxes, reported as events (time, link, box,
// depth): an independent check that the controller never collides.
// Host-only: scenes are loaded once and may allocate.
//
// Scene file format (one directive per line, '#' starts a comment, lengths in m,
// angles in rad, all in the robot base frame):
//   box NAME cx cy cz hx hy hz [yaw]
//       a box with centre (cx, cy, cz), half extents (hx, hy, hz), rotated by yaw about z
//   cubbies NAME x y z yaw cols rows cell depth wall
//       a shelf of cols x rows open cubbies, each `cell` wide and high, `depth` deep,
//       walls `wall` thick. Shelf frame: origin at the bottom centre of the open front
//       face, +x into the shelf (away from the robot), +y along the columns, +z up;
//       placed at (x, y, z) and rotated by yaw about z. Expands into boxes named
//       NAME/back, NAME/bottom, NAME/shelf1.., NAME/top, NAME/wall0..
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "loom/sim/dynamics/panda_model.hpp"

namespace loom::sim::scene {

struct SceneBox {
  std::string name;
  dynamics::Vec3 centre = dynamics::Vec3::Zero();
  dynamics::Vec3 half_extents = dynamics::Vec3::Zero();
  Scalar yaw = 0;
};

struct Scene {
  std::vector<SceneBox> boxes;
};

struct SceneLoadResult {
  bool ok = false;
  int line = 0;         ///< line of the first error (1-based), 0 if ok / file error
  std::string message;  ///< what was wrong
};

SceneLoadResult load_scene(const std::string& path, Scene& out);
SceneLoadResult parse_scene(const std::string& text, Scene& out);
/// Append the boxes of a cubby shelf (see the `cubbies` directive).
void add_cubbies(Scene& scene, const std::string& name, const dynamics::Vec3& origin, Scalar yaw, int cols, int rows,
                 Scalar cell, Scalar depth, Scalar wall);

/// A capsule of the arm's collision model: segment a-b in a link frame, radius.
struct ArmCapsule {
  int link;  ///< 0 = link0 (base), 1..7 = link1..7, 8 = hand
  dynamics::Vec3 a, b;
  Scalar radius;
};
/// Franka's coarse collision capsules (franka_description franka_arm.xacro / franka_hand.xacro,
/// safety distance 0) -- the same set as sim/models/panda_gaz2019.xml.
const std::array<ArmCapsule, 12>& panda_capsules();
const char* panda_link_name(int link);

struct ContactEvent {
  std::uint64_t time_ns = 0;
  int link = 0;
  int box = 0;
  Scalar depth_m = 0;  ///< penetration depth (capsule radius - distance to the box)
};

/// Penetration of a capsule (segment p-q, radius r, base frame) into a box; <= 0 if apart.
Scalar capsule_box_depth(const dynamics::Vec3& p, const dynamics::Vec3& q, Scalar r, const SceneBox& box);

/// Tracks contacts between the arm and a scene: an event when a (link, box) pair starts touching,
/// the deepest penetration per contact in max_depth().
class ContactMonitor {
 public:
  explicit ContactMonitor(const Scene& scene) : scene_(scene) {}
  /// Check at joint configuration q; returns the number of new contact events.
  int check(const dynamics::Model& model, const dynamics::JointVector& q, std::uint64_t time_ns);
  const std::vector<ContactEvent>& events() const { return events_; }
  Scalar max_depth() const { return max_depth_; }

 private:
  const Scene& scene_;
  dynamics::Data data_;
  std::vector<ContactEvent> events_;
  std::vector<bool> touching_;
  Scalar max_depth_ = 0;
};

}  // namespace loom::sim::scene
