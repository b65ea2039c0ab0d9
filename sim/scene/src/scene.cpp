#include "loom/sim/scene/scene.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

#include "loom/sim/scene/cubby_world.hpp"

namespace loom::sim::scene {

void add_cubbies(Scene& scene, const std::string& name, const dynamics::Vec3& origin, Scalar yaw, int cols, int rows,
                 Scalar cell, Scalar depth, Scalar wall) {
  const Scalar width = cols * cell + (cols + 1) * wall;
  const Scalar height = rows * cell + (rows + 1) * wall;
  const Scalar c = std::cos(yaw), s = std::sin(yaw);
  auto place = [&](const std::string& part, const dynamics::Vec3& local_centre, const dynamics::Vec3& half) {
    const dynamics::Vec3 world(origin.x() + c * local_centre.x() - s * local_centre.y(),
                     origin.y() + s * local_centre.x() + c * local_centre.y(), origin.z() + local_centre.z());
    scene.boxes.push_back(SceneBox{name + "/" + part, world, half, yaw});
  };
  // Back wall, then one horizontal plate per row boundary, one vertical wall per column boundary.
  place("back", dynamics::Vec3(depth + wall / 2, 0, height / 2), dynamics::Vec3(wall / 2, width / 2, height / 2));
  for (int r = 0; r <= rows; ++r) {
    const std::string part = r == 0 ? "bottom" : r == rows ? "top" : "shelf" + std::to_string(r);
    place(part, dynamics::Vec3(depth / 2, 0, r * (cell + wall) + wall / 2), dynamics::Vec3(depth / 2, width / 2, wall / 2));
  }
  for (int k = 0; k <= cols; ++k)
    place("wall" + std::to_string(k), dynamics::Vec3(depth / 2, -width / 2 + k * (cell + wall) + wall / 2, height / 2),
          dynamics::Vec3(depth / 2, wall / 2, height / 2));
}

Scene scene_from_cubbies(const loom::panda::CubbyScene& cubbies) {
  Scene s;
  int i = 0;
  for (const loom::panda::OrientedBox& w : cubbies.walls) {
    if (w.center.z() + w.half_extents.z() <= Scalar(1e-9)) continue;
    SceneBox b;
    b.name = "wall" + std::to_string(i++);
    b.centre = w.center;
    b.half_extents = w.half_extents;
    b.yaw = std::atan2(w.sin_yaw, w.cos_yaw);
    s.boxes.push_back(b);
  }
  return s;
}

SceneLoadResult parse_scene(const std::string& text, Scene& out) {
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string kind, name;
    if (!(words >> kind)) continue;
    if (kind == "box") {
      SceneBox b;
      if (!(words >> b.name >> b.centre.x() >> b.centre.y() >> b.centre.z() >> b.half_extents.x() >>
            b.half_extents.y() >> b.half_extents.z()))
        return {false, n, "box needs NAME cx cy cz hx hy hz [yaw]"};
      if (!(words >> b.yaw)) b.yaw = 0;
      if ((b.half_extents.array() <= 0).any()) return {false, n, "box half extents must be > 0"};
      out.boxes.push_back(b);
    } else if (kind == "cubbies") {
      dynamics::Vec3 o;
      Scalar yaw, cell, depth, wall;
      int cols, rows;
      if (!(words >> name >> o.x() >> o.y() >> o.z() >> yaw >> cols >> rows >> cell >> depth >> wall))
        return {false, n, "cubbies needs NAME x y z yaw cols rows cell depth wall"};
      if (cols < 1 || rows < 1 || cell <= 0 || depth <= 0 || wall <= 0)
        return {false, n, "cubbies: cols, rows >= 1 and cell, depth, wall > 0"};
      add_cubbies(out, name, o, yaw, cols, rows, cell, depth, wall);
    } else {
      return {false, n, "unknown directive '" + kind + "' (box, cubbies)"};
    }
  }
  return {true, 0, ""};
}

SceneLoadResult load_scene(const std::string& path, Scene& out) {
  std::ifstream f(path);
  if (!f) return {false, 0, "cannot open " + path};
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_scene(ss.str(), out);
}

namespace {
dynamics::Vec3 to_box_frame(const dynamics::Vec3& p, const SceneBox& box) {
  const Scalar c = std::cos(box.yaw), s = std::sin(box.yaw);
  const dynamics::Vec3 d = p - box.centre;
  return dynamics::Vec3(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
}
/// Signed distance from a point (box frame) to the box surface (negative inside).
Scalar box_signed_distance(const dynamics::Vec3& p, const dynamics::Vec3& half) {
  const dynamics::Vec3 q = p.cwiseAbs() - half;
  const Scalar outside = q.cwiseMax(Scalar(0)).norm();
  const Scalar inside = std::min(q.maxCoeff(), Scalar(0));
  return outside + inside;
}
}  // namespace

Scalar capsule_box_depth(const dynamics::Vec3& p, const dynamics::Vec3& q, Scalar r, const SceneBox& box) {
  const dynamics::Vec3 a = to_box_frame(p, box), b = to_box_frame(q, box);
  // The signed distance to a convex box is convex along a segment: golden-section search
  // finds its minimum (to 1e-9 of the segment length after 45 iterations).
  auto f = [&](Scalar t) { return box_signed_distance(a + t * (b - a), box.half_extents); };
  Scalar lo = 0, hi = 1;
  const Scalar g = Scalar(0.6180339887498949);
  Scalar x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  Scalar f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < 45; ++i) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
  }
  const Scalar d = std::min({f(0), f(1), f1, f2});
  return r - d;
}

const std::array<ArmCapsule, 12>& panda_capsules() {
  // franka_description robots/common/franka_arm.xacro and end_effectors/common/franka_hand.xacro
  // @b299b39d (panda_reference.md 5.3): centre, axis, radius, length -> segment end points.
  // link7's capsules are in a sub-frame rotated +pi/4 about z; hand frame = flange rotated -pi/4.
  static const std::array<ArmCapsule, 12> capsules = {{
      {0, dynamics::Vec3(-0.09, 0, 0.06), dynamics::Vec3(-0.06, 0, 0.06), 0.06},
      {1, dynamics::Vec3(0, 0, -0.333), dynamics::Vec3(0, 0, -0.05), 0.06},
      {2, dynamics::Vec3(0, 0, -0.06), dynamics::Vec3(0, 0, 0.06), 0.06},
      {3, dynamics::Vec3(0, 0, -0.22), dynamics::Vec3(0, 0, -0.07), 0.06},
      {4, dynamics::Vec3(0, 0, -0.06), dynamics::Vec3(0, 0, 0.06), 0.06},
      {5, dynamics::Vec3(0, 0, -0.31), dynamics::Vec3(0, 0, -0.21), 0.06},
      {5, dynamics::Vec3(0, 0.08, -0.2), dynamics::Vec3(0, 0.08, -0.06), 0.025},
      {6, dynamics::Vec3(0, 0, -0.07), dynamics::Vec3(0, 0, 0.01), 0.05},
      {7, dynamics::Vec3(0, 0, -0.06), dynamics::Vec3(0, 0, 0.08), 0.04},
      {7, dynamics::Vec3(0.0388909, 0.0388909, 0.082), dynamics::Vec3(0.0459619, 0.0459619, 0.082), 0.03},
      {8, dynamics::Vec3(0, -0.05, 0.04), dynamics::Vec3(0, 0.05, 0.04), 0.04},
      {8, dynamics::Vec3(0, -0.05, 0.1), dynamics::Vec3(0, 0.05, 0.1), 0.02},
  }};
  return capsules;
}

const char* panda_link_name(int link) {
  static const char* names[] = {"link0", "link1", "link2", "link3", "link4",
                                "link5", "link6", "link7", "hand"};
  return link >= 0 && link <= 8 ? names[link] : "?";
}

int ContactMonitor::check(const dynamics::Model& model, const dynamics::JointVector& q, std::uint64_t time_ns) {
  update_kinematics(model, data_, q);
  const dynamics::RigidTransform hand_in_link7 = dynamics::link7_to_hand();
  const dynamics::RigidTransform& l7 = data_.link_pose[6];
  const dynamics::RigidTransform hand{l7.rotation * hand_in_link7.rotation,
                            l7.translation + l7.rotation * hand_in_link7.translation};
  const auto& caps = panda_capsules();
  touching_.resize(caps.size() * scene_.boxes.size(), false);
  int new_events = 0;
  for (std::size_t c = 0; c < caps.size(); ++c) {
    const ArmCapsule& cap = caps[c];
    dynamics::RigidTransform pose;
    if (cap.link >= 1 && cap.link <= 7) pose = data_.link_pose[cap.link - 1];
    if (cap.link == 8) pose = hand;
    const dynamics::Vec3 a = pose.translation + pose.rotation * cap.a, b = pose.translation + pose.rotation * cap.b;
    for (std::size_t k = 0; k < scene_.boxes.size(); ++k) {
      const Scalar depth = capsule_box_depth(a, b, cap.radius, scene_.boxes[k]);
      const std::size_t idx = c * scene_.boxes.size() + k;
      if (depth > 0) {
        max_depth_ = std::max(max_depth_, depth);
        if (!touching_[idx]) {
          events_.push_back(ContactEvent{time_ns, cap.link, static_cast<int>(k), depth});
          ++new_events;
        } else if (!events_.empty()) {
          for (auto it = events_.rbegin(); it != events_.rend(); ++it)
            if (it->link == cap.link && it->box == static_cast<int>(k)) {
              it->depth_m = std::max(it->depth_m, depth);  // deepest point of this contact
              break;
            }
        }
      }
      touching_[idx] = depth > 0;
    }
  }
  return new_events;
}

}  // namespace loom::sim::scene
