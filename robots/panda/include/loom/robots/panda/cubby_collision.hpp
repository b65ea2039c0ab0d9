#pragma once
// Layer 3 of the cubby fabric (paper, "Behavioral Layers", Layer 3): collision
// spheres on the arm against the walls of a scene, each with a 1-D barrier on
// its clearance y = d(c) - r (d the signed distance of its centre c to the
// nearest wall, r its radius), core's CircleRepulsionTerm on y. Spheres
// without a barrier only report their clearance.
//
// Everything runs in the frame of the walls (WallSet, cubby_scene.hpp), where
// each wall is an axis-aligned box: the forward pass's frames, velocities and
// joint axes are turned into it once per cycle, and the scalars the barriers
// need (y, yd, the Jacobian row of y, its bias) are the same in every frame.
//
// The spheres of one frame of the arm form clusters (SphereClusters, built
// once): a centre C fixed in the frame, and for each sphere rho = |c - C|. A
// signed distance is 1-Lipschitz, so |d_w(c) - d_w(C)| <= rho for every wall
// w, and per cycle
//  - broad phase, once per cluster (find_wall_candidates): only the walls with
//    d_w(C) within 2 R of the nearest one (R the largest rho) can be nearest to
//    any of its spheres; a group of walls (a shelf) whose enclosing box is
//    already farther is skipped whole, its distance being a lower bound for
//    every wall inside;
//  - narrow phase, per sphere (nearest_wall): those candidates in the order of
//    d_w(C) until d_w(C) - rho exceeds the best distance found. The wall found
//    is the one with the smallest distance and, on a tie, the lowest index:
//    the wall a visit of every wall finds (CubbyScene::distance);
//  - barrier, per sphere: from y and yd = g . xd (g the unit gradient of the
//    distance), a velocity-gated geometric barrier moving away from its wall
//    (yd >= 0) adds exactly nothing and is not evaluated; any other is
//    evaluated first, and one that adds only its energy needs no Jacobian,
//    and none is formed. For one that is on, the 1x7 Jacobian row of y is read off the
//    joint axes as Pluecker lines (z_j, m_j = p_j x z_j):
//      J_j = g . (z_j x (c - p_j)) = z_j . (c x g) + g . m_j,
//    and its bias g . (Jdot qd)_c from the frame's velocity recursion (the
//    curvature of the distance itself ignored, as the paper does for the
//    cubby distance). The barriers are summed in a RootChannelBatch;
//  - a sphere without a barrier is skipped whole when its lower bound
//    d_min(C) - rho - r is already above the smallest clearance of its kind;
//  - memos (CollisionCache, kept in Data from cycle to cycle): a search
//    leaves the nearest walls it found at the sphere's centre a and a lower
//    bound b of every other wall there; at the next centre x every other wall
//    is at least b - |x - a| away (1-Lipschitz again), so while the
//    remembered wall is nearer than that, it is the nearest: one distance
//    instead of a broad and a narrow phase (and for a skipped sphere, its
//    bound minus |x - a|). The broad phase of a cluster runs only for a
//    sphere whose memo no longer proves its wall.
// Pruning compares with a margin of 1000 eps metres, far above the rounding of
// the distances, so it never drops the nearest wall or the smallest
// clearance: the results are those of visiting every wall for every sphere,
// up to rounding, and the same bit for bit with memos or without.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "loom/core/fabric.hpp"
#include "loom/core/numeric.hpp"
#include "loom/core/terms/circle_repulsion.hpp"
#include "loom/robots/panda/cubby_scene.hpp"
#include "loom/robots/panda/kinematics.hpp"

namespace loom::panda {

/// Distances this far apart (metres) may be equal up to rounding: pruning
/// only drops what is farther than the best by more than this.
inline constexpr Scalar collision_pruning_margin_m = Scalar(1000) * scalar_epsilon;

/// Spheres grouped by the frame that carries them, and within a frame split
/// into compact groups (Model data, built once by make_sphere_clusters).
template <std::size_t K>
struct SphereClusters {
  struct Cluster {
    Frame frame = Frame::link0;
    Vec<3> center_offset = Vec<3>::Zero();  ///< C in the frame's coordinates [m]
    Scalar radius = Scalar(0);              ///< R: the largest rho of its spheres [m]
    std::size_t first = 0, count = 0;       ///< its spheres: members[first .. first + count)
  };
  static constexpr std::size_t capacity = 4 * frame_count;
  std::array<Cluster, capacity> clusters{};
  std::size_t cluster_count = 0;
  std::array<std::size_t, K> members{};  ///< sphere indices, cluster by cluster
  std::array<Scalar, K> rho{};           ///< |offset - C| of members[i] [m]
};

/// The clusters: the spheres of each frame, halved along the longest side of
/// their offsets' bounding box until a cluster's radius is at most
/// `max_radius` (or it has one sphere, or there is no room for more clusters),
/// each centred on the middle of its bounding box. A smaller radius prunes
/// more walls per sphere, a cluster more costs a broad phase more.
template <std::size_t K>
SphereClusters<K> make_sphere_clusters(const std::array<PointOnFrame<Scalar>, K>& centers,
                                       Scalar max_radius = Scalar(0.09)) {
  using Clusters = SphereClusters<K>;
  Clusters out;
  // Frames from the hand down: the hand is what reaches into clutter, so its
  // clearance is usually the smallest, and found first it prunes the rest.
  std::size_t n = 0;
  for (int f = frame_count - 1; f >= 0; --f)
    for (std::size_t k = 0; k < K; ++k)
      if (frame_index(centers[k].frame) == f) out.members[n++] = k;
  // Work list of ranges of out.members; finished ones become clusters.
  auto bounds = [&](std::size_t first, std::size_t count, Vec<3>& lo, Vec<3>& hi) {
    lo = Vec<3>::Constant(Scalar(1e30));
    hi = Vec<3>::Constant(Scalar(-1e30));
    for (std::size_t i = first; i < first + count; ++i) {
      lo = lo.cwiseMin(centers[out.members[i]].offset_m);
      hi = hi.cwiseMax(centers[out.members[i]].offset_m);
    }
  };
  auto finish = [&](std::size_t first, std::size_t count) {
    Vec<3> lo, hi;
    bounds(first, count, lo, hi);
    auto& c = out.clusters[out.cluster_count++];
    c.frame = centers[out.members[first]].frame;
    c.center_offset = (lo + hi) / Scalar(2);
    c.first = first;
    c.count = count;
    c.radius = Scalar(0);
    for (std::size_t i = first; i < first + count; ++i) {
      out.rho[i] = (centers[out.members[i]].offset_m - c.center_offset).norm();
      c.radius = std::max(c.radius, out.rho[i]);
    }
  };
  // Split [first, first + count) (one frame) until its pieces are small enough.
  auto split = [&](auto& self, std::size_t first, std::size_t count, std::size_t room) -> void {
    Vec<3> lo, hi;
    bounds(first, count, lo, hi);
    const Scalar radius = ((hi - lo) / Scalar(2)).norm();  // bounds the radius about the box centre
    if (count == 1 || room < 2 || radius <= max_radius) {
      finish(first, count);
      return;
    }
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (hi(a) - lo(a) > hi(axis) - lo(axis)) axis = a;
    const Scalar middle = (lo(axis) + hi(axis)) / Scalar(2);
    // Stable partition: offsets below the middle first, index order kept within each half.
    std::array<std::size_t, K> low{}, high{};
    std::size_t nl = 0, nh = 0;
    for (std::size_t i = first; i < first + count; ++i)
      (centers[out.members[i]].offset_m(axis) < middle ? low[nl++] : high[nh++]) = out.members[i];
    for (std::size_t i = 0; i < nl; ++i) out.members[first + i] = low[i];
    for (std::size_t i = 0; i < nh; ++i) out.members[first + nl + i] = high[i];
    self(self, first, nl, room / 2);
    self(self, first + nl, nh, room - room / 2);
  };
  std::size_t first = 0;
  const std::size_t room_per_frame = Clusters::capacity / frame_count;
  while (first < n) {
    std::size_t count = 1;
    while (first + count < n &&
           centers[out.members[first + count]].frame == centers[out.members[first]].frame)
      ++count;
    split(split, first, count, room_per_frame);
    first += count;
  }
  return out;
}

/// The walls that can be nearest to some point within `radius` of a centre,
/// with their signed distances to that centre, nearest first (the broad phase).
struct WallCandidates {
  static constexpr std::size_t capacity = 64;
  std::uint16_t wall[capacity];  ///< the first `count` are set by find_wall_candidates
  Scalar distance[capacity];
  std::size_t count = 0;
  Scalar nearest = Scalar(1e30);  ///< the smallest signed distance of a wall to the centre [m]
  /// Every wall that is not a candidate is farther than nearest + reach from the centre [m].
  Scalar reach = Scalar(0);
};

namespace detail {
/// The signed distance from p to an aligned box (negative inside) in `d`,
/// unless p is outside it and at least `than` away (then false, and no square
/// root is taken; than <= 0 never prunes): detail::nearer_than for a box
/// without yaw.
inline bool aligned_nearer_than(const AlignedBox& box, const Vec<3>& p, Scalar than, Scalar& d) {
  // How far the point lies beyond each pair of faces (negative: between them).
  const Scalar ex = std::fabs(p.x() - box.center.x()) - box.half_extents.x();
  const Scalar ey = std::fabs(p.y() - box.center.y()) - box.half_extents.y();
  const Scalar ez = std::fabs(p.z() - box.center.z()) - box.half_extents.z();
  const Scalar ox = larger(ex, Scalar(0)), oy = larger(ey, Scalar(0)), oz = larger(ez, Scalar(0));
  const Scalar outside2 = ox * ox + oy * oy + oz * oz;
  if (outside2 > Scalar(0)) {
    if (than > Scalar(0) && outside2 >= than * than) return false;
    d = std::sqrt(outside2);
  } else {
    d = larger(ex, larger(ey, ez));  // inside: minus the depth below the nearest face
  }
  return true;
}

inline Scalar aligned_signed_distance(const AlignedBox& box, const Vec<3>& p) {
  Scalar d;
  aligned_nearer_than(box, p, Scalar(0), d);
  return d;
}
}  // namespace detail

/// Signed distance from p to an aligned box and its unit gradient, as
/// distance_to_box computes them (cubby_scene.hpp) for a box without yaw.
inline void aligned_box_distance(const AlignedBox& box, const Vec<3>& p, Scalar& distance, Vec<3>& gradient) {
  Vec<3> closest;
  detail::box_local_distance(p - box.center, box.half_extents, distance, gradient, closest);
}

/// Broad phase for the points within `radius` of `center` (see the header
/// comment; both in the walls' frame). `walls.count` must be at most
/// WallCandidates::capacity and `walls.group_count` at most 16.
inline void find_wall_candidates(const WallSet& walls, const Vec<3>& center, Scalar radius,
                                 WallCandidates& out) {
  out.count = 0;
  out.nearest = Scalar(1e30);
  const Scalar reach = Scalar(2) * radius + collision_pruning_margin_m;
  out.reach = reach;
  auto visit = [&](std::size_t first, std::size_t count) {
    for (std::size_t i = first; i < first + count; ++i) {
      const Scalar d = detail::aligned_signed_distance(walls.walls[i], center);
      out.nearest = smaller(out.nearest, d);
      if (d > out.nearest + reach) continue;
      out.wall[out.count] = static_cast<std::uint16_t>(i);
      out.distance[out.count++] = d;
    }
  };
  if (walls.group_count == 0) {
    visit(0, walls.count);
  } else {
    // Groups nearest first: one whose box is farther than nearest + reach holds no candidate.
    Scalar group_distance[16];
    std::uint8_t order[16];
    const std::size_t groups = walls.group_count < 16 ? walls.group_count : 16;
    for (std::size_t g = 0; g < groups; ++g) {
      const AlignedWallGroup& group = walls.groups[g];
      group_distance[g] =
          group.count > 1 ? detail::aligned_signed_distance(group.bounds, center) : Scalar(-1e30);
      std::size_t at = g;
      for (; at > 0 && group_distance[order[at - 1]] > group_distance[g]; --at) order[at] = order[at - 1];
      order[at] = static_cast<std::uint8_t>(g);
    }
    for (std::size_t n = 0; n < groups; ++n) {
      const AlignedWallGroup& group = walls.groups[order[n]];
      if (group_distance[order[n]] > out.nearest + reach) break;
      visit(group.first, group.count);
    }
  }
  // Keep those still within reach of the final nearest, nearest first.
  std::size_t kept = 0;
  for (std::size_t n = 0; n < out.count; ++n) {
    if (out.distance[n] > out.nearest + reach) continue;
    const std::uint16_t w = out.wall[n];
    const Scalar d = out.distance[n];
    std::size_t at = kept++;
    for (; at > 0 && out.distance[at - 1] > d; --at) {
      out.wall[at] = out.wall[at - 1];
      out.distance[at] = out.distance[at - 1];
    }
    out.wall[at] = w;
    out.distance[at] = d;
  }
  out.count = kept;
}

/// Narrow phase: the index of the wall nearest to x, a point within rho of
/// the candidates' centre (smallest signed distance, lowest index on a tie).
inline std::size_t nearest_wall(const WallSet& walls, const WallCandidates& candidates, const Vec<3>& x,
                                Scalar rho) {
  std::size_t best = candidates.wall[0];
  Scalar best_d = Scalar(1e30);
  for (std::size_t n = 0; n < candidates.count; ++n) {
    if (candidates.distance[n] - rho > best_d + collision_pruning_margin_m) break;
    const std::size_t w = candidates.wall[n];
    Scalar d;
    if (!detail::aligned_nearer_than(walls.walls[w], x, best_d + collision_pruning_margin_m, d)) continue;
    if (d < best_d || (d == best_d && w < best)) {
      best_d = d;
      best = w;
    }
  }
  return best;
}

/// What the last search for one sphere's nearest wall proved (kept in a
/// CollisionCache): at the point `anchor` (walls' frame) every wall is at
/// least `distance` away; the walls wall[0 .. count) are the nearest, wall[0]
/// at signed distance `distance`, and every other wall is at least `others`
/// away. Signed distances are 1-Lipschitz, so at a point x with
/// |x - anchor| = moved every wall is at least distance - moved away, every
/// other wall at least others - moved, and the nearest of wall[0 .. count)
/// is still the nearest wall while its distance at x is below that (by the
/// pruning margin). Walls that are about equally near (two plates of a shelf
/// near the edge where they meet) are remembered together, so that the memo
/// holds on both sides of their tie. A sphere that only reports its
/// clearance and was skipped keeps only the bound (count 0).
struct NearestWallMemo {
  static constexpr std::size_t capacity = 3;
  Vec<3> anchor = Vec<3>::Zero();  ///< [m]
  Scalar distance = Scalar(0);     ///< [m]
  Scalar others = Scalar(0);       ///< [m]
  std::uint16_t wall[capacity] = {};
  std::uint8_t count = 0;  ///< walls proved nearest (0: none)
  bool bounded = false;    ///< whether anchor and distance are set
};

/// Walls nearer than this to the nearest one at the anchor go into its memo
/// together [m]: each costs a distance per pass, and a wider memo holds longer.
inline constexpr Scalar memo_spread_m = Scalar(0.005);

/// The memos of a collision pass's K spheres (Data, kept from pass to pass),
/// valid for the walls whose WallSet::fingerprint they were made with (the
/// pass forgets them on other walls). They change how much a pass computes,
/// never what it returns: with any memos, or none, the same results bit for bit.
template <std::size_t K>
struct CollisionCache {
  std::uint64_t fingerprint = 0;  ///< of the walls the memos are for (0: none)
  std::array<NearestWallMemo, K> memo{};
};

/// Narrow phase with a memo: the nearest wall to x as nearest_wall finds it,
/// and in `memo` the walls within memo_spread_m of it (at most capacity) with a
/// lower bound of every other wall's distance at x: the next candidate's, or
/// that of the walls that are no candidates, nearest + reach - rho.
inline std::size_t nearest_wall_memo(const WallSet& walls, const WallCandidates& candidates, const Vec<3>& x,
                                     Scalar rho, NearestWallMemo& memo) {
  constexpr std::size_t top = NearestWallMemo::capacity;
  std::size_t wall[top];
  Scalar dist[top];
  std::size_t filled = 0;
  // Lower bound of every wall not in the top: the evicted ones, those not visited, and the non-candidates.
  Scalar beyond = candidates.nearest + candidates.reach - rho;
  for (std::size_t n = 0; n < candidates.count; ++n) {
    const Scalar lower = candidates.distance[n] - rho;
    // This one and the rest (nearest to the centre first) are beyond the spread: only their bound counts.
    if (filled > 0 && lower > dist[0] + memo_spread_m + collision_pruning_margin_m) {
      beyond = smaller(beyond, lower);
      break;
    }
    const std::size_t w = candidates.wall[n];
    const Scalar d = detail::aligned_signed_distance(walls.walls[w], x);
    std::size_t at = filled;
    if (filled == top) {
      if (!(d < dist[top - 1] || (d == dist[top - 1] && w < wall[top - 1]))) {
        beyond = smaller(beyond, d);
        continue;
      }
      beyond = smaller(beyond, dist[top - 1]);
      at = top - 1;
    } else {
      ++filled;
    }
    for (; at > 0 && (d < dist[at - 1] || (d == dist[at - 1] && w < wall[at - 1])); --at) {
      wall[at] = wall[at - 1];
      dist[at] = dist[at - 1];
    }
    wall[at] = w;
    dist[at] = d;
  }
  // The fewest walls whose next one is memo_spread_m farther than the nearest (or as many as fit).
  std::size_t count = 1;
  const auto next = [&](std::size_t c) { return c < filled ? smaller(dist[c], beyond) : beyond; };
  while (count < filled && next(count) - dist[0] < memo_spread_m) ++count;
  memo.anchor = x;
  memo.distance = dist[0];
  memo.others = next(count);
  for (std::size_t c = 0; c < count; ++c) memo.wall[c] = static_cast<std::uint16_t>(wall[c]);
  memo.count = static_cast<std::uint8_t>(count);
  memo.bounded = true;
  return wall[0];
}

/// The nearest wall to x by a memo: its index, or walls.count when the memo
/// does not prove it there (|x - anchor| = moved).
inline std::size_t remembered_nearest_wall(const WallSet& walls, const NearestWallMemo& memo, const Vec<3>& x,
                                           Scalar moved) {
  std::size_t best = memo.wall[0];
  Scalar best_d = detail::aligned_signed_distance(walls.walls[best], x);
  for (std::size_t c = 1; c < memo.count; ++c) {
    const std::size_t w = memo.wall[c];
    const Scalar d = detail::aligned_signed_distance(walls.walls[w], x);
    if (d < best_d || (d == best_d && w < best)) {
      best_d = d;
      best = w;
    }
  }
  return best_d < memo.others - moved - collision_pruning_margin_m ? best : walls.count;
}

namespace detail {
/// pull_back (fabric.hpp) of a 1-D barrier's evaluation `e` (not
/// adds_only_energy) with Jacobian row J and bias Jdot_qd, when only the
/// first `moving` entries of J can be nonzero: the same sums, without the
/// products with the zero entries.
inline void pull_back_row(RootChannelBatch<dof>& batch, const Scalar (&J)[dof], int moving, Scalar Jdot_qd,
                          TermRole role, const TermEval<1>& e) {
  const Scalar g = e.M(0, 0);
  const Scalar b = g * Jdot_qd;  // isotropic_metric_bias
  batch.fabric_energy += e.L;
#pragma GCC unroll 8
  for (int i = 0; i < moving; ++i) {
    const Scalar gJ = g * J[i];
#pragma GCC unroll 8
    for (int j = 0; j <= i; ++j) batch.energy.M(i, j) += gJ * J[j];
  }
  const Scalar f = e.f(0) + b;
  const Scalar geometry = role == TermRole::geometric ? Scalar(e.Mpi(0) - b) : Scalar(-f);
#pragma GCC unroll 8
  for (int j = 0; j < moving; ++j) {
    batch.energy.f(j) += J[j] * f;
    batch.geometry.Mpi(j) += J[j] * geometry;
  }
  if (role == TermRole::lagrangian) {
#pragma GCC unroll 8
    for (int j = 0; j < moving; ++j) batch.forcing.Mpi(j) += J[j] * e.Mpi(0);
  }
}
}  // namespace detail

/// The joint axes of a forward pass as Pluecker lines in the walls' frame:
/// direction z_j and moment m_j = p_j x z_j (joint j = 1..7 at index j - 1),
/// for Jacobian rows g' J_c = [z_j . (c x g) + g . m_j]_j of scalar functions
/// of a point c.
struct JointLines {
  std::array<Vec<3>, dof> direction{};
  std::array<Vec<3>, dof> moment{};
};

/// The frame's rotation about z into the walls' frame: v -> (cos v_x + sin v_y, -sin v_x + cos v_y, v_z).
struct YawRotation {
  Scalar c = 1, s = 0;
  Vec<3> operator()(const Vec<3>& v) const {
    return Vec<3>(c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z());
  }
  /// The inverse (walls' frame back to the robot's).
  Vec<3> back(const Vec<3>& v) const { return Vec<3>(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z()); }
};

/// What a collision pass found.
struct CollisionReport {
  Scalar min_cover_clearance_m = Scalar(1e30);   ///< smallest clearance of a covering sphere
  int closest_cover = -1;                        ///< its sphere index (lowest on a tie)
  Scalar min_fitted_clearance_m = Scalar(1e30);  ///< smallest clearance of a fitted sphere
  std::uint32_t failures = 0;                    ///< barriers that could not contribute
  std::uint32_t searches = 0;  ///< spheres whose nearest wall was searched (no memo proved it)
};

/// Barrier settings shared by every sphere: y = max(clearance - margin, floor).
struct BarrierClamp {
  Scalar margin_m = Scalar(0);
  Scalar floor_m = Scalar(0.002);
};

/// A frame of the forward pass turned into the walls' frame: rotation,
/// origin, its velocity and angular velocity, and their bias accelerations.
struct FrameMotion {
  int frame = -1;
  Mat3<Scalar> R = Mat3<Scalar>::Identity();
  Vec<3> p = Vec<3>::Zero(), v = Vec<3>::Zero(), w = Vec<3>::Zero(), a = Vec<3>::Zero(), al = Vec<3>::Zero();
  void set(const PandaKinematicsData<Scalar>& d, int f, const YawRotation& to_walls) {
    frame = f;
    for (int i = 0; i < 3; ++i) R.col(i) = to_walls(d.rotation[f].col(i));
    p = to_walls(d.position_m[f]);
    v = to_walls(d.linear_velocity_m_s[f]);
    w = to_walls(d.angular_velocity_rad_s[f]);
    a = to_walls(d.linear_bias_m_s2[f]);
    al = to_walls(d.angular_bias_rad_s2[f]);
  }
};

/// One collision pass (see the header comment). Sphere k is at centers[k]
/// with radius radii[k], a covering sphere when cover[k] (it reports to the
/// covering clearance, else to the fitted one), with the barrier
/// barrier_of(k) (a const CircleRepulsionTerm*, nullptr for none). The
/// barriers are summed into `batch`; `data` is a pass with velocities.
/// With a `cache`, a sphere whose memo still proves its nearest wall needs
/// no search, and each search leaves a memo for the next passes.
template <std::size_t K, typename BarrierOf>
CollisionReport add_collision_barriers(const PandaKinematicsData<Scalar>& data, const WallSet& walls,
                                       const std::array<PointOnFrame<Scalar>, K>& centers,
                                       const std::array<Scalar, K>& radii, const std::array<bool, K>& cover,
                                       const SphereClusters<K>& clusters, BarrierOf&& barrier_of,
                                       const BarrierClamp& clamp, RootChannelBatch<dof>& batch,
                                       CollisionCache<K>* cache = nullptr) {
  CollisionReport report;
  if (cache != nullptr && cache->fingerprint != walls.fingerprint) {
    cache->fingerprint = walls.fingerprint;
    for (NearestWallMemo& memo : cache->memo) memo = NearestWallMemo{};
  }
  const bool memos = cache != nullptr && walls.fingerprint != 0;
  const YawRotation to_walls{walls.cos_yaw, walls.sin_yaw};
  JointLines lines;
  for (int j = 1; j <= dof; ++j) {
    lines.direction[j - 1] = to_walls(data.rotation[j].col(2));
    lines.moment[j - 1] = to_walls(data.position_m[j]).cross(lines.direction[j - 1]);
  }
  WallCandidates candidates;
  FrameMotion m;  // the clusters of one frame are consecutive: turned once per frame
  for (std::size_t c = 0; c < clusters.cluster_count; ++c) {
    const auto& cluster = clusters.clusters[c];
    if (m.frame != frame_index(cluster.frame)) m.set(data, frame_index(cluster.frame), to_walls);
    const Mat3<Scalar>& R = m.R;
    const Vec<3>&p = m.p, &v = m.v, &w = m.w, &a = m.a, &al = m.al;
    bool have_candidates = false;  // the broad phase runs for the first sphere that needs it
    const auto need_candidates = [&] {
      if (!have_candidates)
        find_wall_candidates(walls, Vec<3>(p + R * cluster.center_offset), cluster.radius, candidates);
      have_candidates = true;
    };
    const int moving = moving_joint_count(cluster.frame);
    for (std::size_t i = cluster.first; i < cluster.first + cluster.count; ++i) {
      const std::size_t k = clusters.members[i];
      const CircleRepulsionTerm* term = barrier_of(k);
      Scalar& best = cover[k] ? report.min_cover_clearance_m : report.min_fitted_clearance_m;
      const Vec<3> s = R * centers[k].offset_m;  // centre relative to the frame origin
      const Vec<3> x = p + s;
      NearestWallMemo* memo = memos ? &cache->memo[k] : nullptr;
      const bool bounded = memo != nullptr && memo->bounded;
      const Scalar moved = bounded ? (x - memo->anchor).norm() : Scalar(0);
      // A sphere without a barrier that cannot reach the smallest clearance so far adds nothing.
      if (term == nullptr) {
        const Scalar reach = best + collision_pruning_margin_m + radii[k];
        if (bounded && memo->distance - moved > reach) continue;
        if (!bounded || memo->count == 0) {  // no memo to try: the bound of the cluster's candidates
          need_candidates();
          const Scalar lower = candidates.nearest - clusters.rho[i];
          if (lower > reach) {
            if (memo != nullptr) *memo = NearestWallMemo{x, lower, lower, {}, 0, true};
            continue;
          }
        }
      }
      const bool remembered = bounded && memo->count > 0;
      std::size_t nearest = remembered ? remembered_nearest_wall(walls, *memo, x, moved) : walls.count;
      if (nearest == walls.count) {
        need_candidates();
        ++report.searches;
        nearest = memo != nullptr ? nearest_wall_memo(walls, candidates, x, clusters.rho[i], *memo)
                                  : nearest_wall(walls, candidates, x, clusters.rho[i]);
      }
      Scalar distance;
      Vec<3> g;
      aligned_box_distance(walls.walls[nearest], x, distance, g);
      const Scalar clearance = distance - radii[k];
      if (!cover[k]) {
        best = smaller(best, clearance);
      } else if (clearance < best || (clearance == best && int(k) < report.closest_cover)) {
        best = clearance;
        report.closest_cover = int(k);
      }
      if (term == nullptr) continue;

      const Vec<3> w_x_s = w.cross(s);
      const Vec<1> y(larger(clearance - clamp.margin_m, clamp.floor_m));
      const Vec<1> yd(g.dot(v + w_x_s));
      if (term->adds_nothing(y, yd)) continue;  // moving away from its wall, the gate is off
      const TermEval<1> e = term->evaluate(y, yd);
      if (!is_usable(e.status)) {
        batch.status = worst(batch.status, e.status);
        ++report.failures;
        continue;
      }
      if (adds_only_energy<CircleRepulsionTerm>(e)) {
        batch.fabric_energy += e.L;
        continue;
      }
      const Scalar Jdot_qd = g.dot(a + al.cross(s) + w.cross(w_x_s));
      if (!std::isfinite(Jdot_qd)) {
        batch.status = worst(batch.status, Status::non_finite_input);
        ++report.failures;
        continue;
      }
      const Vec<3> x_cross_g = x.cross(g);
      Scalar J[dof];  // the joints after `moving` do not move it: J is 0 there, and not formed
      for (int j = 0; j < moving; ++j) J[j] = lines.direction[j].dot(x_cross_g) + g.dot(lines.moment[j]);
      detail::pull_back_row(batch, J, moving, Jdot_qd, term->role(), e);
    }
  }
  return report;
}

}  // namespace loom::panda
