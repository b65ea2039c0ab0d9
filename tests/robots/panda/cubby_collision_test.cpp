// The pruned collision layer of the cubby fabric (robots/panda/cubby_collision.hpp)
// against the plain one it replaces: every sphere against every wall in the
// robot's frame (CubbyScene::distance), its Jacobian from point_state, its
// barrier through accumulate(). Same nearest walls, same clearances, same
// root channels up to rounding.
#include "loom/robots/panda/cubby_collision.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <type_traits>

#include "loom/robots/panda/cubby_fabric.hpp"

using loom::Scalar;
using loom::Vec;
namespace panda = loom::panda;

namespace {
// Single precision: the barrier sums span many orders of magnitude (1 / y^8), and the two passes add
// them in different orders; measured 1.8e-4 of the largest entry.
constexpr double tolerance = sizeof(Scalar) == 8 ? 1e-12 : 1e-3;

Vec<7> random_vector(std::mt19937& rng, double half_width, bool in_limits) {
  Vec<7> v;
  for (int j = 0; j < 7; ++j) {
    const double lo = in_limits ? panda::PandaModel::q_min_rad[j] : -half_width;
    const double hi = in_limits ? panda::PandaModel::q_max_rad[j] : half_width;
    v(j) = Scalar(std::uniform_real_distribution<double>(lo, hi)(rng));
  }
  return v;
}

/// The collision layer without pruning: what add_collision_barriers must reproduce.
panda::CollisionReport plain_collision_pass(const panda::CubbyFabricModel& model,
                                            const panda::PandaKinematicsData<Scalar>& kin,
                                            loom::RootChannels<7>& channels) {
  const auto& p = model.params;
  const loom::CircleRepulsionTerm fitted{p.collision}, cover{p.cover_collision};
  panda::CollisionReport report;
  for (int k = 0; k < panda::collision_point_count; ++k) {
    loom::TaskState<3, 7> pt;
    panda::point_state(kin, model.collision_points[k], pt);
    const panda::BoxDistance d = model.scene.distance(pt.x);
    const Scalar clearance = d.distance - model.collision_radii[k];
    if (!model.collision_cover[k]) {
      report.min_fitted_clearance_m = std::min(report.min_fitted_clearance_m, clearance);
    } else if (clearance < report.min_cover_clearance_m) {
      report.min_cover_clearance_m = clearance;
      report.closest_cover = k;
    }
    loom::TaskState<1, 7> s;
    s.x(0) = std::max(clearance - p.collision_margin_m, p.collision_floor_m);
    s.J.noalias() = d.gradient.transpose() * pt.J;
    s.xd(0) = d.gradient.dot(pt.xd);
    s.Jdot_qd(0) = d.gradient.dot(pt.Jdot_qd);
    if (!loom::is_usable(loom::accumulate(channels, s, model.collision_cover[k] ? cover : fitted)))
      ++report.failures;
  }
  return report;
}

template <typename T>
  requires std::is_arithmetic_v<T>
double scaled(T a, T b) {
  return std::fabs(double(a) - double(b)) / (1.0 + std::fabs(double(b)));
}
template <typename A, typename B>
  requires(!std::is_arithmetic_v<A>)
double scaled(const A& a, const B& b) {
  return (a - b).cwiseAbs().maxCoeff() / (1.0 + b.cwiseAbs().maxCoeff());
}
}  // namespace

TEST_CASE(
    "the pruned collision pass gives the clearances and barrier channels of visiting every wall, within "
    "1e-12") {
  std::mt19937 rng(20261222);
  double worst = 0;
  int passes_with_barriers = 0;
  for (const Scalar yaw : {Scalar(0), Scalar(0.3), Scalar(-1.1)}) {
    const panda::CubbyFabricModel model =
        panda::make_cubby_fabric_model(panda::BasePose{Scalar(0.05), Scalar(-0.1), yaw});
    const auto& p = model.params;
    const loom::CircleRepulsionTerm fitted{p.collision}, cover{p.cover_collision};
    const auto every_barrier = [&](std::size_t k) { return model.collision_cover[k] ? &cover : &fitted; };
    panda::PandaKinematicsData<Scalar> kin;
    for (int n = 0; n < 300; ++n) {
      const Vec<7> q = random_vector(rng, 0, true), qd = random_vector(rng, 1.5, false);
      REQUIRE(panda::forward_kinematics(model.kinematics, kin, q, qd) == loom::Status::ok);
      loom::RootChannels<7> plain, pruned;
      plain.reset();
      pruned.reset();
      const panda::CollisionReport expected = plain_collision_pass(model, kin, plain);
      loom::RootChannelBatch<7> batch;
      batch.reset();
      const panda::CollisionReport got = panda::add_collision_barriers(
          kin, model.scene.wall_set(), model.collision_points, model.collision_radii, model.collision_cover,
          model.collision_clusters, every_barrier,
          panda::BarrierClamp{p.collision_margin_m, p.collision_floor_m}, batch);
      batch.add_to(pruned);
      CHECK(got.closest_cover == expected.closest_cover);
      CHECK(got.failures == expected.failures);
      CHECK(pruned.status == plain.status);
      worst = std::max({worst, scaled(got.min_cover_clearance_m, expected.min_cover_clearance_m),
                        scaled(got.min_fitted_clearance_m, expected.min_fitted_clearance_m),
                        scaled(pruned.energy.M, plain.energy.M), scaled(pruned.energy.f, plain.energy.f),
                        scaled(pruned.geometry.Mpi, plain.geometry.Mpi),
                        scaled(pruned.forcing.Mpi, plain.forcing.Mpi),
                        scaled(pruned.fabric_energy, plain.fabric_energy)});
      if (plain.energy.M.cwiseAbs().maxCoeff() > 0) ++passes_with_barriers;
    }
  }
  MESSAGE("worst scaled difference " << worst << ", " << passes_with_barriers
                                     << " of 900 passes with a barrier on");
  CHECK(worst <= tolerance);
  CHECK(passes_with_barriers >= 100);  // the comparison must exercise the barriers, not only clearances
}

TEST_CASE(
    "memos of nearest walls change no result of the collision pass, bit for bit, and spare its searches") {
  std::mt19937 rng(20261223);
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  // The same robot before other shelves: its memos must not carry over.
  const panda::CubbyFabricModel moved_base =
      panda::make_cubby_fabric_model(panda::BasePose{Scalar(0.04), Scalar(0.03), Scalar(0.1)});
  const auto& p = model.params;
  const loom::CircleRepulsionTerm fitted{p.collision};
  // Fitted spheres with barriers, covering spheres reporting their clearance only (the defaults).
  const auto barrier_of = [&](std::size_t k) { return model.collision_cover[k] ? nullptr : &fitted; };
  const panda::BarrierClamp clamp{p.collision_margin_m, p.collision_floor_m};
  panda::CollisionCache<panda::collision_point_count> cache;
  panda::PandaKinematicsData<Scalar> kin;
  const auto pass = [&](const panda::CubbyFabricModel& m,
                        panda::CollisionCache<panda::collision_point_count>* c,
                        loom::RootChannels<7>& channels) {
    loom::RootChannelBatch<7> batch;
    batch.reset();
    channels.reset();
    const panda::CollisionReport r =
        panda::add_collision_barriers(kin, m.scene.wall_set(), m.collision_points, m.collision_radii,
                                      m.collision_cover, m.collision_clusters, barrier_of, clamp, batch, c);
    batch.add_to(channels);
    return r;
  };
  const auto same = [](const loom::RootChannels<7>& a, const loom::RootChannels<7>& b) {
    return a.energy.M == b.energy.M && a.energy.f == b.energy.f && a.geometry.Mpi == b.geometry.Mpi &&
           a.forcing.Mpi == b.forcing.Mpi && a.fabric_energy == b.fabric_energy && a.status == b.status;
  };
  long searches = 0, spheres = 0, differing = 0;
  Vec<7> q = random_vector(rng, 0, true);
  for (int n = 0; n < 2000; ++n) {
    // Smooth motion at up to 1.5 rad/s in 1 ms steps, a jump now and then, and a pass on other shelves.
    const Vec<7> qd = random_vector(rng, 1.5, false);
    q = n % 250 == 0 ? random_vector(rng, 0, true) : Vec<7>(q + Scalar(1e-3) * qd);
    const panda::CubbyFabricModel& m = n % 500 == 499 ? moved_base : model;
    REQUIRE(panda::forward_kinematics(m.kinematics, kin, q, qd) == loom::Status::ok);
    loom::RootChannels<7> plain, remembered;
    const panda::CollisionReport expected = pass(m, nullptr, plain);
    const panda::CollisionReport got = pass(m, &cache, remembered);
    const bool equal =
        same(remembered, plain) && got.min_cover_clearance_m == expected.min_cover_clearance_m &&
        got.closest_cover == expected.closest_cover &&
        got.min_fitted_clearance_m == expected.min_fitted_clearance_m && got.failures == expected.failures;
    if (!equal) ++differing;
    if (n % 250 != 0 && n % 500 != 499 && n % 500 != 0) {  // a pass after a smooth step on the same shelves
      searches += got.searches;
      spheres += panda::collision_point_count;
    }
  }
  MESSAGE(searches << " searches for " << spheres << " spheres after smooth steps");
  CHECK(differing == 0);
  CHECK(searches * 10 < spheres);  // the memos hold for most spheres from one step to the next
}
