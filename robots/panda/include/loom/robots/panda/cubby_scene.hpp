#pragma once
// The paper's cubby scene (section "Franka Arm Experiments"): 0.3 m cubbies,
// a 3x3 shelf in front of the robot of which the lower six are reachable, and
// a shelf of two cubbies on each side -- ten target cubbies in all (90 ordered pairs).
//
// Geometry is a fixed set of walls (thin boxes that may be yawed about z), so
// the scene is freestanding and sized at compile time. The scene is written in
// the world frame and re-expressed in the robot's base frame once per base
// pose (make_cubby_scene), never per control cycle.
//
// The exact layout (opening planes, heights, wall thickness) is ours: the
// paper gives only the cubby size and counts. Chosen so that every target is
// inside the Panda's workspace with the hand pointing into the cubby.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "loom/core/numeric.hpp"
#include "loom/core/scalar.hpp"

namespace loom::panda {

/// A box rotated by `yaw` about the world z axis.
struct OrientedBox {
  Vec<3> center = Vec<3>::Zero();
  Vec<3> half_extents = Vec<3>::Zero();
  Scalar cos_yaw = 1, sin_yaw = 0;  ///< rotation about +z (stored, not recomputed per query)

  static OrientedBox make(const Vec<3>& center, const Vec<3>& half_extents, Scalar yaw) {
    return OrientedBox{center, half_extents, std::cos(yaw), std::sin(yaw)};
  }
};

/// Signed distance from a point to a box (negative inside), the outward unit
/// gradient of that distance, and the closest point on the box surface.
struct BoxDistance {
  Scalar distance = 0;
  Vec<3> gradient = Vec<3>::UnitX();
  Vec<3> closest = Vec<3>::Zero();
};

namespace detail {
/// Signed distance from p to the box |x_i| <= h_i (negative inside), its unit
/// gradient g and the closest point q on the box's surface, all in the box's
/// own coordinates. Inside, the nearest face decides.
inline void box_local_distance(const Vec<3>& p, const Vec<3>& h, Scalar& dist, Vec<3>& g, Vec<3>& q) {
  for (int i = 0; i < 3; ++i) q(i) = smaller(larger(p(i), -h(i)), h(i));  // clamped: closest point if outside
  const Vec<3> outside = p - q;
  const Scalar out_norm = outside.norm();
  if (out_norm > Scalar(0)) {
    dist = out_norm;
    g = outside / out_norm;
  } else {
    const Vec<3> depth = h - p.cwiseAbs();
    int axis = 0;
    if (depth.y() < depth(axis)) axis = 1;
    if (depth.z() < depth(axis)) axis = 2;
    dist = -depth(axis);
    g = Vec<3>::Zero();
    g(axis) = p(axis) >= Scalar(0) ? Scalar(1) : Scalar(-1);
    q(axis) = g(axis) * h(axis);
  }
}
}  // namespace detail

inline BoxDistance distance_to_box(const OrientedBox& box, const Vec<3>& p_world) {
  const Scalar c = box.cos_yaw, s = box.sin_yaw;
  // Point in the box frame.
  const Vec<3> d = p_world - box.center;
  const Vec<3> p(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  Vec<3> g_local, q;
  Scalar dist;
  detail::box_local_distance(p, box.half_extents, dist, g_local, q);
  BoxDistance r;
  r.distance = dist;
  r.gradient = Vec<3>(c * g_local.x() - s * g_local.y(), s * g_local.x() + c * g_local.y(), g_local.z());
  r.closest = box.center + Vec<3>(c * q.x() - s * q.y(), s * q.x() + c * q.y(), q.z());
  return r;
}

namespace detail {
/// The signed distance from p to `box` in `d`, unless the point is outside it
/// and at least `than` away (then false, and no square root is taken): the
/// distance per axis in the box frame, squared while outside.
inline bool nearer_than(const OrientedBox& box, const Vec<3>& p, Scalar than, Scalar& d) {
  const Scalar dx = p.x() - box.center.x(), dy = p.y() - box.center.y(), dz = p.z() - box.center.z();
  // How far the point lies beyond each pair of faces (negative: between them).
  const Scalar ex = std::fabs(box.cos_yaw * dx + box.sin_yaw * dy) - box.half_extents.x();
  const Scalar ey = std::fabs(-box.sin_yaw * dx + box.cos_yaw * dy) - box.half_extents.y();
  const Scalar ez = std::fabs(dz) - box.half_extents.z();
  // std::max, not std::fmax (a library call on x86-64): for a finite p these are finite.
  const Scalar ox = std::max(ex, Scalar(0)), oy = std::max(ey, Scalar(0)), oz = std::max(ez, Scalar(0));
  const Scalar outside2 = ox * ox + oy * oy + oz * oz;
  if (outside2 > Scalar(0)) {
    if (than > Scalar(0) && outside2 >= than * than) return false;
    d = std::sqrt(outside2);
  } else {
    d = std::max(ex, std::max(ey, ez));  // inside: minus the depth below the nearest face
  }
  return true;
}
}  // namespace detail

/// One cubby: where its opening is, which way is out, and the points the
/// fabric uses (target inside, way point 0.15 m in front of the opening).
struct Cubby {
  const char* name = "";
  Vec<3> opening_center = Vec<3>::Zero();  ///< centre of the front plane
  Vec<3> outward = Vec<3>::UnitX();        ///< unit normal of the front plane, pointing out of the cubby
  Vec<3> target = Vec<3>::Zero();          ///< end-effector target inside the cubby
  Vec<3> waypoint = Vec<3>::Zero();        ///< 0.15 m in front of the opening (paper, "Way-Point Attraction")
  bool reachable = true;                   ///< false for the top row of the front shelf
};

/// Layout constants, in metres, world frame (x forward from the robot, z up).
struct CubbyLayout {
  static constexpr Scalar cubby_size =
      Scalar(0.3);  ///< paper: "length, width and depth of each cubby are 0.3 m"
  static constexpr Scalar wall_thickness = Scalar(0.02);   ///< ours
  static constexpr Scalar front_opening_x = Scalar(0.55);  ///< front plane of the front shelf
  static constexpr Scalar side_opening_y = Scalar(0.55);   ///< front plane of the side shelves (|y|)
  static constexpr Scalar shelf_floor_z = Scalar(0.25);    ///< bottom of the lowest row
  static constexpr Scalar target_depth = Scalar(0.10);     ///< target this far inside the opening
  static constexpr Scalar waypoint_offset =
      Scalar(0.15);  ///< paper: way point 0.15 m ahead of the front plane
};

/// Robot base pose in the world (the paper's perturbations: dx, dy, dtheta).
struct BasePose {
  Scalar x = 0, y = 0, yaw = 0;
};

inline constexpr std::size_t cubby_wall_count = 9 + 6 + 6 + 1;  // front shelf, two side shelves, floor
inline constexpr std::size_t cubby_count = 13;                  // 9 front + 2 + 2 (10 reachable)
inline constexpr std::size_t reachable_cubby_count = 10;

inline constexpr std::size_t cubby_wall_group_count = 4;  // front shelf, left shelf, right shelf, table

/// Consecutive walls and a box that encloses them all (for skipping them at once).
struct WallGroup {
  OrientedBox bounds{};
  std::size_t first = 0, count = 0;
};

/// A box whose faces lie along the axes of the frame it is given in.
struct AlignedBox {
  Vec<3> center = Vec<3>::Zero();
  Vec<3> half_extents = Vec<3>::Zero();
};

/// Consecutive walls of a WallSet and an aligned box that encloses them all.
struct AlignedWallGroup {
  AlignedBox bounds{};
  std::size_t first = 0, count = 0;
};

/// Walls that share one frame, for many distance queries at once (the
/// collision layer, cubby_collision.hpp): the frame is yawed by (cos_yaw,
/// sin_yaw) against the robot's, a robot-frame point x is
/// (cos x + sin y, -sin x + cos y, z) in it, and there every wall is an
/// AlignedBox. Optional groups of consecutive walls with enclosing boxes.
struct WallSet {
  Scalar cos_yaw = 1, sin_yaw = 0;
  const AlignedBox* walls = nullptr;
  std::size_t count = 0;
  const AlignedWallGroup* groups = nullptr;
  std::size_t group_count = 0;
  /// wall_fingerprint(walls, count), or 0 when unknown: what the collision
  /// layer's memos of nearest walls are valid for (CollisionCache,
  /// cubby_collision.hpp); with 0 it keeps none.
  std::uint64_t fingerprint = 0;
};

/// A 64-bit FNV-1a hash of the walls' coordinates (their bit patterns) and
/// count, never 0: equal for equal walls, and for different ones with
/// probability 2^-64.
inline std::uint64_t wall_fingerprint(const AlignedBox* walls, std::size_t count) {
  using Bits = std::conditional_t<sizeof(Scalar) == 8, std::uint64_t, std::uint32_t>;
  std::uint64_t h = 14695981039346656037ull;
  const auto mix = [&h](std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      h ^= (v >> (8 * i)) & 0xffu;
      h *= 1099511628211ull;
    }
  };
  mix(count);
  for (std::size_t w = 0; w < count; ++w)
    for (int i = 0; i < 3; ++i) {
      mix(std::bit_cast<Bits>(walls[w].center(i)));
      mix(std::bit_cast<Bits>(walls[w].half_extents(i)));
    }
  return h == 0 ? 1 : h;
}

struct CubbyScene {
  std::array<OrientedBox, cubby_wall_count> walls{};
  std::array<Cubby, cubby_count> cubbies{};
  /// Walls grouped by shelf, in wall order (make_cubby_scene fills them; with
  /// none, distance() visits every wall).
  std::array<WallGroup, cubby_wall_group_count> wall_groups{};
  std::size_t wall_group_count = 0;
  /// Where the robot's base sits in the world: walls and cubbies above are in
  /// the robot's frame (make_cubby_scene moved them there); this turns a world
  /// point into it (to_robot_frame).
  BasePose base{};
  /// The walls and groups again, as aligned boxes in the shelves' frame (every
  /// wall has the same yaw, -base.yaw): what wall_set() hands the collision
  /// layer. make_cubby_scene derives them from walls and wall_groups, and
  /// their wall_fingerprint (whoever changes the aligned walls recomputes it).
  std::array<AlignedBox, cubby_wall_count> aligned_walls{};
  std::array<AlignedWallGroup, cubby_wall_group_count> aligned_groups{};
  std::uint64_t aligned_fingerprint = 0;

  WallSet wall_set() const {
    return {walls[0].cos_yaw,      walls[0].sin_yaw, aligned_walls.data(), aligned_walls.size(),
            aligned_groups.data(), wall_group_count, aligned_fingerprint};
  }

  /// Index of the cubby called `name`, or -1.
  int find(const char* name) const {
    for (std::size_t i = 0; i < cubbies.size(); ++i) {
      const char* a = cubbies[i].name;
      const char* b = name;
      while (*a != '\0' && *a == *b) {
        ++a;
        ++b;
      }
      if (*a == '\0' && *b == '\0') return static_cast<int>(i);
    }
    return -1;
  }
  /// Index of the i-th reachable cubby (i < reachable_cubby_count), or -1.
  int reachable(std::size_t i) const {
    for (std::size_t k = 0; k < cubbies.size(); ++k)
      if (cubbies[k].reachable && i-- == 0) return static_cast<int>(k);
    return -1;
  }
  /// Signed distance from a point to the nearest wall, with its gradient.
  /// The nearest wall is found on distances alone (per axis in the box frame,
  /// squared while outside, so that a wall that cannot be nearer costs no
  /// square root), and a group of walls whose enclosing box is already
  /// farther than the best wall so far is skipped whole (every wall in it is
  /// at least that far); distance, gradient and closest point are then those
  /// of distance_to_box for that wall. The same wall as taking the smallest
  /// distance_to_box of every wall, in wall order, up to ties within rounding.
  BoxDistance distance(const Vec<3>& p) const {
    std::size_t best = 0;
    Scalar best_d = Scalar(1e30);
    auto visit = [&](std::size_t first, std::size_t count) {
      for (std::size_t i = first; i < first + count; ++i) {
        Scalar d;
        if (!detail::nearer_than(walls[i], p, best_d, d)) continue;
        if (d < best_d) {
          best_d = d;
          best = i;
        }
      }
    };
    if (wall_group_count == 0) {
      visit(0, walls.size());
    } else {
      for (std::size_t g = 0; g < wall_group_count; ++g) {
        const WallGroup& group = wall_groups[g];
        Scalar d_bounds;
        if (group.count > 1 && !detail::nearer_than(group.bounds, p, best_d, d_bounds)) continue;
        visit(group.first, group.count);
      }
    }
    return distance_to_box(walls[best], p);
  }
};

namespace detail {
inline Vec<3> to_base(const BasePose& b, const Vec<3>& p) {
  const Scalar c = std::cos(b.yaw), s = std::sin(b.yaw);
  const Scalar dx = p.x() - b.x, dy = p.y() - b.y;
  return Vec<3>(c * dx + s * dy, -s * dx + c * dy, p.z());
}
inline Vec<3> dir_to_base(const BasePose& b, const Vec<3>& v) {
  const Scalar c = std::cos(b.yaw), s = std::sin(b.yaw);
  return Vec<3>(c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z());
}
}  // namespace detail

/// A world point in the frame of the robot of `scene` (the frame the fabric,
/// its targets and the scene's walls are in).
inline Vec<3> to_robot_frame(const CubbyScene& scene, const Vec<3>& world) {
  return detail::to_base(scene.base, world);
}

/// The cubby scene expressed in the frame of a robot whose base sits at
/// `base` in the world.
inline CubbyScene make_cubby_scene(const BasePose& base = {}) {
  using L = CubbyLayout;
  constexpr Scalar s = L::cubby_size, t = L::wall_thickness, h = t / 2;
  CubbyScene scene;
  std::size_t w = 0;
  auto wall = [&](Vec<3> center, Vec<3> half) {
    scene.walls[w++] = OrientedBox::make(detail::to_base(base, center), half, -base.yaw);
  };
  const Scalar z0 = L::shelf_floor_z;
  // Front shelf: 3 columns (y in [-0.45, 0.45]) x 3 rows, depth along +x.
  const Scalar fx0 = L::front_opening_x, fx1 = fx0 + s;
  const Scalar fxc = (fx0 + fx1) / 2;
  const Scalar fz1 = z0 + 3 * s;
  wall(Vec<3>(fx1 + h, 0, (z0 + fz1) / 2),
       Vec<3>(h, Scalar(1.5) * s + t, Scalar(1.5) * s + t));  // back panel
  for (int i = 0; i < 4; ++i)  // vertical dividers at y = -0.45, -0.15, 0.15, 0.45
    wall(Vec<3>(fxc, -Scalar(1.5) * s + Scalar(i) * s, (z0 + fz1) / 2),
         Vec<3>(s / 2, h, Scalar(1.5) * s + h));
  for (int i = 0; i < 4; ++i)  // shelves every 0.3 m from the floor
    wall(Vec<3>(fxc, 0, z0 + Scalar(i) * s), Vec<3>(s / 2, Scalar(1.5) * s + h, h));
  // Side shelves: one column x in [-0.15, 0.15], two rows, depth along +-y.
  for (int side = 0; side < 2; ++side) {
    const Scalar sign = side == 0 ? Scalar(1) : Scalar(-1);  // left (+y) then right (-y)
    const Scalar y0 = sign * L::side_opening_y, y1 = sign * (L::side_opening_y + s);
    const Scalar yc = (y0 + y1) / 2;
    const Scalar sz1 = z0 + 2 * s;
    wall(Vec<3>(0, y1 + sign * h, (z0 + sz1) / 2), Vec<3>(s / 2 + t, h, s + t));  // back panel
    for (int i = 0; i < 2; ++i)  // side walls at x = -0.15, 0.15
      wall(Vec<3>(-s / 2 + Scalar(i) * s, yc, (z0 + sz1) / 2), Vec<3>(h, s / 2, s + h));
    for (int i = 0; i < 3; ++i)  // shelves every 0.3 m from the floor
      wall(Vec<3>(0, yc, z0 + Scalar(i) * s), Vec<3>(s / 2 + h, s / 2, h));
  }
  // The table the robot stands on: its top is z = 0 (ours).
  wall(Vec<3>(0, 0, -Scalar(0.05)), Vec<3>(2, 2, Scalar(0.05)));
  // Groups for CubbyScene::distance: front shelf (9 walls), left and right
  // shelves (6 each), table (1). Every wall has the same yaw (-base.yaw), so
  // each group's bounds are the box around its walls in that rotated frame.
  constexpr std::size_t group_sizes[cubby_wall_group_count] = {9, 6, 6, 1};
  static_assert(9 + 6 + 6 + 1 == cubby_wall_count, "wall groups must cover the walls in order");
  std::size_t first = 0;
  for (std::size_t g = 0; g < cubby_wall_group_count; ++g) {
    const OrientedBox& w0 = scene.walls[first];
    const Scalar c = w0.cos_yaw, sn = w0.sin_yaw;
    Vec<3> lo = Vec<3>::Constant(Scalar(1e30)), hi = Vec<3>::Constant(Scalar(-1e30));
    for (std::size_t i = first; i < first + group_sizes[g]; ++i) {
      const OrientedBox& b = scene.walls[i];
      const Vec<3> local(c * b.center.x() + sn * b.center.y(), -sn * b.center.x() + c * b.center.y(),
                         b.center.z());
      lo = lo.cwiseMin(local - b.half_extents);
      hi = hi.cwiseMax(local + b.half_extents);
    }
    const Vec<3> mid = (lo + hi) / 2;
    WallGroup& group = scene.wall_groups[g];
    group.bounds.center = Vec<3>(c * mid.x() - sn * mid.y(), sn * mid.x() + c * mid.y(), mid.z());
    // Slightly larger than the walls (1 um), so rounding never puts a wall outside it.
    group.bounds.half_extents = (hi - lo) / 2 + Vec<3>::Constant(Scalar(1e-6));
    group.bounds.cos_yaw = c;
    group.bounds.sin_yaw = sn;
    group.first = first;
    group.count = group_sizes[g];
    AlignedWallGroup& aligned = scene.aligned_groups[g];
    aligned.bounds = AlignedBox{mid, group.bounds.half_extents};
    aligned.first = first;
    aligned.count = group_sizes[g];
    for (std::size_t i = first; i < first + group_sizes[g]; ++i) {
      const OrientedBox& b = scene.walls[i];
      scene.aligned_walls[i] = AlignedBox{
          Vec<3>(c * b.center.x() + sn * b.center.y(), -sn * b.center.x() + c * b.center.y(), b.center.z()),
          b.half_extents};
    }
    first += group_sizes[g];
  }
  scene.wall_group_count = cubby_wall_group_count;
  scene.aligned_fingerprint = wall_fingerprint(scene.aligned_walls.data(), scene.aligned_walls.size());
  scene.base = base;

  // Cubbies. Front shelf columns named from the robot's view (left = +y).
  static constexpr const char* front_names[9] = {"front-low-left", "front-low-center", "front-low-right",
                                                 "front-mid-left", "front-mid-center", "front-mid-right",
                                                 "front-top-left", "front-top-center", "front-top-right"};
  std::size_t c = 0;
  auto cubby = [&](const char* name, Vec<3> opening, Vec<3> outward, bool reachable) {
    Cubby& k = scene.cubbies[c++];
    k.name = name;
    k.opening_center = detail::to_base(base, opening);
    k.outward = detail::dir_to_base(base, outward);
    k.target = detail::to_base(base, opening - outward * L::target_depth);
    k.waypoint = detail::to_base(base, opening + outward * L::waypoint_offset);
    k.reachable = reachable;
  };
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col)
      cubby(front_names[row * 3 + col], Vec<3>(fx0, s - Scalar(col) * s, z0 + s / 2 + Scalar(row) * s),
            Vec<3>(-1, 0, 0), row < 2);
  cubby("left-low", Vec<3>(0, L::side_opening_y, z0 + s / 2), Vec<3>(0, -1, 0), true);
  cubby("left-high", Vec<3>(0, L::side_opening_y, z0 + Scalar(1.5) * s), Vec<3>(0, -1, 0), true);
  cubby("right-low", Vec<3>(0, -L::side_opening_y, z0 + s / 2), Vec<3>(0, 1, 0), true);
  cubby("right-high", Vec<3>(0, -L::side_opening_y, z0 + Scalar(1.5) * s), Vec<3>(0, 1, 0), true);
  return scene;
}

}  // namespace loom::panda
