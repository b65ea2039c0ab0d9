// Properties of the Panda cubby fabric (robots/panda/cubby_fabric.hpp,
// cubby_terms.hpp): closed forms against finite differences, HD2 of the
// geometry, guards, determinism and no allocation.
#include "loom/robots/panda/cubby_fabric.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "loom/robots/panda/motion_generator.hpp"
#if LOOM_TEST_ALLOCATIONS
#include "loom/test/alloc_counter.hpp"
#endif

using loom::Scalar;
using loom::Status;
using loom::Vec;
namespace panda = loom::panda;

namespace {
constexpr bool is_double = sizeof(Scalar) == 8;

Vec<7> random_configuration(std::mt19937& rng) {
  Vec<7> q;
  for (int j = 0; j < 7; ++j) {
    const double lo = panda::PandaModel::q_min_rad[j] + 0.2, hi = panda::PandaModel::q_max_rad[j] - 0.2;
    q(j) = Scalar(std::uniform_real_distribution<double>(lo, hi)(rng));
  }
  return q;
}
Vec<7> random_velocity(std::mt19937& rng) {
  Vec<7> v;
  for (int j = 0; j < 7; ++j) v(j) = Scalar(std::uniform_real_distribution<double>(-1, 1)(rng));
  return v;
}

/// M = d2L/dxd2 and f = d/dx(dL/dxd) xd - dL/dx by central differences of L.
template <typename Term>
void check_energy_closed_forms(const Term& term, const Vec<3>& x, const Vec<3>& xd) {
  const auto e = term.evaluate(x, xd);
  const Scalar h = Scalar(1e-4);
  auto dL_dxd = [&](const Vec<3>& xx, const Vec<3>& vv) {
    Vec<3> g;
    for (int i = 0; i < 3; ++i) {
      Vec<3> d = Vec<3>::Zero();
      d(i) = h;
      g(i) = (term.energy(xx, vv + d) - term.energy(xx, vv - d)) / (2 * h);
    }
    return g;
  };
  Eigen::Matrix<Scalar, 3, 3> M_fd, dxd_dx;
  Vec<3> dL_dx;
  for (int i = 0; i < 3; ++i) {
    Vec<3> d = Vec<3>::Zero();
    d(i) = h;
    M_fd.col(i) = (dL_dxd(x, xd + d) - dL_dxd(x, xd - d)) / (2 * h);
    dxd_dx.col(i) = (dL_dxd(x + d, xd) - dL_dxd(x - d, xd)) / (2 * h);
    dL_dx(i) = (term.energy(x + d, xd) - term.energy(x - d, xd)) / (2 * h);
  }
  const Vec<3> f_fd = dxd_dx * xd - dL_dx;
  CHECK((e.M - M_fd).norm() <= Scalar(1e-5) * (Scalar(1) + e.M.norm()));
  CHECK((e.f - f_fd).norm() <= Scalar(1e-5) * (Scalar(1) + e.f.norm()));
}
}  // namespace

TEST_CASE("cubby terms' metrics and curvature terms match finite differences of their energies" *
          doctest::skip(!is_double)) {
  const panda::CubbyScene scene = panda::make_cubby_scene();
  const panda::Cubby& target = scene.cubbies[scene.find("front-mid-center")];
  const panda::Cubby& current = scene.cubbies[scene.find("front-low-left")];
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 100; ++i) {
    const Vec<3> x =
        target.opening_center + Vec<3>(Scalar(0.3 * u(rng)), Scalar(0.4 * u(rng)), Scalar(0.3 * u(rng)));
    const Vec<3> xd(Scalar(u(rng)), Scalar(u(rng)), Scalar(u(rng)));
    panda::IsotropicTerm<panda::ObjectiveShape> objective;
    objective.shape.target = target.target;
    check_energy_closed_forms(objective, x, xd);
    panda::IsotropicTerm<panda::ColumnGatedAttractorShape> tc;
    tc.shape.column = target;
    tc.shape.point = target.target;
    check_energy_closed_forms(tc, x, xd);
    panda::IsotropicTerm<panda::ColumnGatedAttractorShape> wp;
    wp.shape.column = target;
    wp.shape.point = target.waypoint;
    wp.shape.inside_column = false;
    check_energy_closed_forms(wp, x, xd);
    panda::IsotropicTerm<panda::ExtractionShape> ex;
    ex.shape.current = current;
    ex.shape.target = target;
    // s(y1) is a step: skip points within a finite-difference step of it.
    if (std::fabs(panda::distance_to_front_plane(current, x) - ex.shape.front_band) > Scalar(1e-3))
      check_energy_closed_forms(ex, x, xd);
  }
}

TEST_CASE("the cubby fabric's geometry is HD2: scaling qd by l scales the geometry force by l^2") {
  // With the posture's path damping -b |qd| qd too (DefaultConfigTerm::Params::path_damping).
  for (const Scalar path_damping : {Scalar(0), Scalar(5)}) {
    panda::CubbyFabricParams params;
    params.default_config.path_damping = path_damping;
    const panda::CubbyFabricModel model = panda::make_cubby_fabric_model({}, params);
    panda::CubbyFabricData a, b;
    std::mt19937 rng(5);
    const panda::CubbyGoal goal{model.scene.cubbies[model.scene.find("left-high")].target,
                                model.scene.find("left-high")};
    for (int i = 0; i < 50; ++i) {
      const Vec<7> q = random_configuration(rng);
      Vec<7> qd = random_velocity(rng);
      const Scalar l = Scalar(2.5);
      CHECK(loom::is_usable(panda::evaluate_cubby_fabric(model, a, goal, q, qd)));
      CHECK(loom::is_usable(panda::evaluate_cubby_fabric(model, b, goal, q, Vec<7>(l * qd))));
      // The velocity gates (xd < 0) see the same sign under l > 0, so the geometry scales exactly.
      const Scalar scale = Scalar(1) + a.channels.geometry.Mpi.norm() * l * l;
      CHECK((b.channels.geometry.Mpi - l * l * a.channels.geometry.Mpi).norm() <=
            (is_double ? Scalar(1e-9) : Scalar(1e-3)) * scale);
      CHECK((b.channels.energy.M - a.channels.energy.M).norm() <=
            (is_double ? Scalar(1e-9) : Scalar(1e-3)) * (1 + a.channels.energy.M.norm()));
    }
  }
}

TEST_CASE(
    "with the gains stated for a reference speed, the fabric at c times that speed is the same fabric with "
    "time run c times faster: qdd(q, c qd) = c^2 qdd(q, qd)") {
  // CubbyFabricParams::gain_reference_speed_m_s: at v_d = c v_ref the forcing gain scales by c^2,
  // the damping and the boost by c (and c^2 through |yd| - v_d), the energy gate's rate by 1/c. The
  // geometry is HD2 and the execution energy's desired value v_d scales with |yd|^2 / v_d, so the
  // whole root acceleration is c^2 times the one at v_ref: each speed traces the same paths. The
  // gates' switches see the same values at both speeds, so the equality is exact up to rounding.
  panda::CubbyFabricParams reference;
  REQUIRE(reference.gain_reference_speed_m_s > Scalar(0));
  reference.desired_speed_m_s = reference.gain_reference_speed_m_s;
  std::mt19937 rng(11);
  for (const Scalar c : {Scalar(0.5), Scalar(2), Scalar(5.7)}) {
    panda::CubbyFabricParams faster = reference;
    faster.desired_speed_m_s = c * reference.gain_reference_speed_m_s;
    const panda::CubbyFabricModel model_ref = panda::make_cubby_fabric_model({}, reference);
    const panda::CubbyFabricModel model_c = panda::make_cubby_fabric_model({}, faster);
    panda::CubbyFabricData a, b;
    for (int i = 0; i < 50; ++i) {
      const int cubby = int(rng() % panda::cubby_count);
      const panda::CubbyGoal goal{model_ref.scene.cubbies[cubby].target, cubby};
      const Vec<7> q = random_configuration(rng);
      const Vec<7> qd = Scalar(0.5) * random_velocity(rng);
      REQUIRE(loom::is_usable(panda::evaluate_cubby_fabric(model_ref, a, goal, q, qd)));
      REQUIRE(loom::is_usable(panda::evaluate_cubby_fabric(model_c, b, goal, q, Vec<7>(c * qd))));
      INFO("c = " << c << ", sample " << i);
      CHECK((b.solve.qdd - c * c * a.solve.qdd).norm() <=
            (is_double ? Scalar(1e-8) : Scalar(1e-2)) * (Scalar(1) + c * c * a.solve.qdd.norm()));
    }
  }
  // Off (0): the paper's fixed gains, and the same qd scaling is no longer a time rescaling.
  panda::CubbyFabricParams fixed = reference;
  fixed.gain_reference_speed_m_s = 0;
  panda::CubbyFabricParams fixed_fast = fixed;
  fixed_fast.desired_speed_m_s = 4 * fixed.desired_speed_m_s;
  const panda::CubbyFabricModel m1 = panda::make_cubby_fabric_model({}, fixed);
  const panda::CubbyFabricModel m4 = panda::make_cubby_fabric_model({}, fixed_fast);
  panda::CubbyFabricData a, b;
  const int cubby = m1.scene.find("left-high");
  const panda::CubbyGoal goal{m1.scene.cubbies[cubby].target, cubby};
  const Vec<7> q = random_configuration(rng), qd = Scalar(0.5) * random_velocity(rng);
  REQUIRE(loom::is_usable(panda::evaluate_cubby_fabric(m1, a, goal, q, qd)));
  REQUIRE(loom::is_usable(panda::evaluate_cubby_fabric(m4, b, goal, q, Vec<7>(4 * qd))));
  CHECK((b.solve.qdd - 16 * a.solve.qdd).norm() > Scalar(1e-3) * (1 + 16 * a.solve.qdd.norm()));
}

TEST_CASE("the extraction pushes with (|xd|^2 + extra_speed2) pi_l; its metric and curvature do not change") {
  const panda::CubbyScene scene = panda::make_cubby_scene();
  panda::IsotropicTerm<panda::ExtractionShape> paper_term;
  paper_term.shape.current = scene.cubbies[scene.find("front-mid-center")];
  paper_term.shape.target = scene.cubbies[scene.find("front-mid-right")];
  panda::IsotropicTerm<panda::ExtractionShape> ours = paper_term;
  ours.extra_speed2 = Scalar(0.09 * 1.5 * 1.5);  // ell = 0.3 m/rad, |qd| = 1.5 rad/s
  // The hand 5 cm inside the cubby, moving slowly sideways.
  const Vec<3> x = paper_term.shape.current.target + Scalar(0.1) * paper_term.shape.current.outward;
  const Vec<3> xd(0, Scalar(0.01), 0);
  const auto a = paper_term.evaluate(x, xd), b = ours.evaluate(x, xd);
  const panda::IsotropicShape shape = paper_term.shape(x);
  REQUIRE(shape.g > Scalar(0.5));  // far from the target's column: the extraction is on
  REQUIRE(shape.pi_l.norm() > Scalar(1));
  const Scalar tol = is_double ? Scalar(1e-12) : Scalar(1e-5);
  CHECK((a.pi - xd.squaredNorm() * shape.pi_l).norm() <= tol * shape.pi_l.norm());
  CHECK((b.pi - (xd.squaredNorm() + ours.extra_speed2) * shape.pi_l).norm() <= tol * b.pi.norm());
  CHECK(b.pi.dot(paper_term.shape.current.outward) >
        Scalar(100) * a.pi.dot(paper_term.shape.current.outward));
  CHECK(b.M == a.M);
  CHECK(b.f == a.f);
  CHECK(b.L == a.L);
}

TEST_CASE(
    "with the hand in a cubby and the joints moving in its null space, the extraction pushes the hand out "
    "only with ell > 0, and the geometry stays HD2") {
  panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  REQUIRE(model.params.extraction_joint_length_m > 0);
  const int inside = model.scene.find("front-mid-center"), goal_cubby = model.scene.find("front-mid-right");
  // Bring the hand into front-mid-center (the ideal plant: the generator's own state).
  panda::CubbyMotionGenerator gen(model);
  gen.reset(model.default_configurations[2]);
  gen.set_goal({model.scene.cubbies[inside].target, inside});
  for (int t = 0; t < 6000; ++t) CHECK(loom::is_usable(gen.step(Scalar(1e-3))));
  REQUIRE(gen.goal_error() < Scalar(0.01));
  const Vec<7> q = gen.position();
  // A joint velocity the hand's position does not see: the null-space projection of a fixed vector.
  panda::CubbyFabricData d;
  const panda::CubbyGoal goal{model.scene.cubbies[goal_cubby].target, goal_cubby};
  CHECK(loom::is_usable(panda::evaluate_cubby_fabric(model, d, goal, q, Vec<7>::Zero())));
  REQUIRE(d.current_cubby == inside);
  const Eigen::Matrix<Scalar, 3, 7> J = d.end_effector.J;
  const Eigen::Matrix<Scalar, 7, 7> N =
      Eigen::Matrix<Scalar, 7, 7>::Identity() - J.transpose() * (J * J.transpose()).inverse() * J;
  const Vec<7> qd = N * (Vec<7>() << 1, -1, 1, -1, 1, -1, 1).finished();
  REQUIRE((J * qd).norm() < Scalar(1e-6) * qd.norm());
  REQUIRE(qd.norm() > Scalar(0.5));

  auto outward_push = [&](const panda::CubbyFabricModel& m, const Vec<7>& v, panda::CubbyFabricData& out) {
    CHECK(loom::is_usable(panda::evaluate_cubby_fabric(m, out, goal, q, v)));
    // The hand's acceleration from the geometry channel alone, along the cubby's outward normal.
    const Vec<7> qdd_geometry = out.channels.energy.M.ldlt().solve(out.channels.geometry.Mpi);
    return (J * qdd_geometry).dot(model.scene.cubbies[inside].outward);
  };
  panda::CubbyFabricData ours, scaled;
  const Scalar push = outward_push(model, qd, ours);
  panda::CubbyFabricModel paper_model = model;
  paper_model.params.extraction_joint_length_m = 0;
  panda::CubbyFabricData paper_data;
  const Scalar paper_push = outward_push(paper_model, qd, paper_data);
  // The rest of the geometry is the same in both (|xd| = 0: the paper's extraction is silent).
  CHECK(push - paper_push > Scalar(0.1));  // m/s^2, out of the cubby
  // HD2 at this state too: qd scaled by 2.5, the geometry force by 6.25.
  outward_push(model, Vec<7>(Scalar(2.5) * qd), scaled);
  CHECK((scaled.channels.geometry.Mpi - Scalar(6.25) * ours.channels.geometry.Mpi).norm() <=
        (is_double ? Scalar(1e-9) : Scalar(1e-3)) *
            (Scalar(1) + Scalar(6.25) * ours.channels.geometry.Mpi.norm()));
}

TEST_CASE("a non-finite configuration, velocity or target gives an error status and zero acceleration") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  panda::CubbyFabricData d;
  Vec<7> q = model.default_configurations[2], qd = Vec<7>::Zero();
  panda::CubbyGoal goal{model.scene.cubbies[0].target, 0};
  q(3) = std::numeric_limits<Scalar>::quiet_NaN();
  CHECK(panda::evaluate_cubby_fabric(model, d, goal, q, qd) == Status::non_finite_input);
  CHECK(d.solve.qdd.isZero());
  q = model.default_configurations[2];
  qd(0) = std::numeric_limits<Scalar>::infinity();
  CHECK(panda::evaluate_cubby_fabric(model, d, goal, q, qd) == Status::non_finite_input);
  qd.setZero();
  goal.target(1) = std::numeric_limits<Scalar>::quiet_NaN();
  CHECK(panda::evaluate_cubby_fabric(model, d, goal, q, qd) == Status::non_finite_input);
  CHECK(d.solve.qdd.isZero());
  goal = panda::CubbyGoal{model.scene.cubbies[0].target, 99};
  CHECK(panda::evaluate_cubby_fabric(model, d, goal, q, qd) == Status::out_of_range);
  // At rest at the default configuration: zero velocity is a usable state.
  goal.cubby = 0;
  CHECK(loom::is_usable(panda::evaluate_cubby_fabric(model, d, goal, q, qd)));
  CHECK(d.solve.qdd.allFinite());
}

TEST_CASE("the default configurations are inside the joint limits and clear of the cubbies") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  panda::CubbyFabricData d;
  for (const Vec<7>& q : model.default_configurations) {
    for (int j = 0; j < 7; ++j) {
      CHECK(q(j) > Scalar(panda::PandaModel::q_min_rad[j]) + Scalar(0.1));
      CHECK(q(j) < Scalar(panda::PandaModel::q_max_rad[j]) - Scalar(0.1));
    }
    CHECK(loom::is_usable(panda::evaluate_cubby_fabric(model, d, panda::CubbyGoal{model.scene.cubbies[0].target, 0}, q,
                                 Vec<7>::Zero())));
    CHECK(d.min_clearance_m > Scalar(0.02));
  }
}

TEST_CASE("a default configuration the scene does not leave free is never selected") {
  // The paper's bases (loom-paper's paper_bases). Shifted 0.1 m toward a side shelf without
  // rotation, the candidate pointing at that shelf puts the hand into the shelf's side wall
  // (covering spheres -46 mm); on the four (-0.1,+-0.1,+-pi/6) bases one candidate each is 7-15 mm
  // in; nominal and rotated, every candidate is free (>= 39 mm).
  const Scalar pi6 = Scalar(std::acos(-1.0) / 6);
  const panda::BasePose bases[] = {{0, 0, 0},
                                   {0, 0, pi6},
                                   {Scalar(-0.1), Scalar(0.1), pi6},
                                   {Scalar(-0.1), Scalar(0.1), -pi6},
                                   {Scalar(-0.1), Scalar(-0.1), pi6},
                                   {Scalar(-0.1), Scalar(-0.1), -pi6},
                                   {Scalar(-0.1), Scalar(0.1), 0},
                                   {Scalar(-0.1), Scalar(-0.1), 0}};
  for (std::size_t b = 0; b < std::size(bases); ++b) {
    CAPTURE(b);
    const panda::CubbyFabricModel model = panda::make_cubby_fabric_model(bases[b]);
    int free = 0;
    for (int c = 0; c < panda::default_configuration_count; ++c) {
      CHECK(panda::default_selectable(model, c) == (model.default_clearance_m[c] >= Scalar(0)));
      free += panda::default_selectable(model, c) ? 1 : 0;
    }
    CHECK(free == (b < 2 ? 5 : 4));
    if (b == 6) CHECK_FALSE(panda::default_selectable(model, 0));  // hand to the left, into the left shelf
    if (b == 7) CHECK_FALSE(panda::default_selectable(model, 4));  // hand to the right
    // The clearance is the covering spheres' at rest in the candidate.
    panda::CubbyFabricData d;
    for (int c = 0; c < panda::default_configuration_count; ++c) {
      CHECK(loom::is_usable(panda::evaluate_cubby_fabric(model, d, {model.scene.cubbies[0].target, 0},
                                   model.default_configurations[c], Vec<7>::Zero())));
      CHECK(std::fabs(d.min_clearance_m - model.default_clearance_m[c]) < Scalar(1e-5));
    }
    for (std::size_t i = 0; i < panda::reachable_cubby_count; ++i) {
      const Vec<3>& target = model.scene.cubbies[model.scene.reachable(i)].target;
      const int chosen = panda::select_default_configuration(model, target);
      CHECK(panda::default_selectable(model, chosen));
      // The nearest of the free candidates.
      for (int c = 0; c < panda::default_configuration_count; ++c)
        if (panda::default_selectable(model, c))
          CHECK((model.default_end_effector[chosen] - target).squaredNorm() <=
                (model.default_end_effector[c] - target).squaredNorm());
    }
  }
  // With none free, the nearest of all.
  panda::CubbyFabricParams strict{};
  strict.default_config_min_clearance_m = Scalar(1);
  const panda::CubbyFabricModel none = panda::make_cubby_fabric_model({}, strict);
  for (int c = 0; c < panda::default_configuration_count; ++c)
    CHECK_FALSE(panda::default_selectable(none, c));
  CHECK(panda::select_default_configuration(none, none.default_end_effector[3]) == 3);
  // The threshold is read when selecting: the same model with it changed after the build
  // (as loom-paper's --set does) selects by the new value.
  panda::CubbyFabricModel relaxed = none;
  relaxed.params.default_config_min_clearance_m = Scalar(0);
  for (int c = 0; c < panda::default_configuration_count; ++c) CHECK(panda::default_selectable(relaxed, c));
}

TEST_CASE(
    "the motion generator reaches a cubby target without contact, inside the velocity, acceleration and jerk "
    "limits, bit-identically twice") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  // Side to side: the longest move of the tour, where the governor must act.
  const int from = model.scene.find("left-high"), to = model.scene.find("front-low-right");
  auto run = [&](Vec<7>& q_end, Scalar& min_clearance) {
    panda::CubbyMotionGenerator gen(model);
    gen.reset(model.default_configurations[0]);
    gen.set_goal({model.scene.cubbies[from].target, from});
    min_clearance = Scalar(1);
    const panda::MotionLimits limits = panda::MotionLimits::panda(Scalar(0.9));
    Vec<7> qd_prev = gen.velocity(), qdd_prev = gen.acceleration();
    int hard = 0;
    for (int t = 0; t < 16000; ++t) {
      if (t == 6000) gen.set_goal({model.scene.cubbies[to].target, to});
      CHECK(loom::is_usable(gen.step(Scalar(1e-3))));
      if (t >= 6000) min_clearance = std::fmin(min_clearance, gen.fabric().min_clearance_m);
      if (gen.limited() & panda::limited_velocity_hard) ++hard;
      for (int j = 0; j < 7; ++j) {
        CHECK(std::fabs(gen.velocity()(j)) <= limits.velocity(j) * Scalar(1.0001));
        CHECK(std::fabs(gen.velocity()(j) - qd_prev(j)) <=
              limits.acceleration(j) * Scalar(1e-3) * Scalar(1.0001));
        CHECK(std::fabs(gen.acceleration()(j) - qdd_prev(j)) <=
              limits.jerk(j) * Scalar(1e-3) * Scalar(1.001));
      }
      qd_prev = gen.velocity();
      qdd_prev = gen.acceleration();
    }
    CHECK(hard == 0);
    q_end = gen.position();
    return gen.goal_error();
  };
  Vec<7> q1, q2;
  Scalar c1, c2;
  const Scalar e1 = run(q1, c1), e2 = run(q2, c2);
  CHECK(e1 < Scalar(0.01));
  CHECK(c1 > Scalar(0));
  CHECK(std::memcmp(q1.data(), q2.data(), sizeof(Scalar) * 7) == 0);
  CHECK(e1 == e2);
}

TEST_CASE(
    "the motion generator stops a joint running at its limit's speed before its position limit minus the "
    "margin, with every step inside the acceleration and jerk limits") {
  // Joint 6 starts 0.29 rad below its upper limit (0.28 rad inside the margin), already at
  // 2.35 rad/s toward it (0.9 of 2.61): braking with all of 0.9 * 12.5 rad/s^2 takes 0.25 rad,
  // the hard bound's curve (80 % of it) wants 0.31 rad, so it engages at once and must stop
  // the joint in time. Before it, the uniform scaling could let a joint run into the limit
  // clamp (a velocity step the supervisor stops on). A posture pull beyond the limit keeps the
  // fabric from braking the joint by itself (its joint-limit barrier did, with the lighter
  // collision metric), so that the generator's bound must.
  panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  for (Vec<7>& posture : model.default_configurations)
    posture(5) = Scalar(panda::PandaModel::q_max_rad[5] + 0.3);
  model.params.default_config.lambda_dc = Scalar(10);
  model.params.default_config.k = Scalar(100);
  panda::CubbyMotionGenerator gen(model);
  const panda::MotionLimits limits = panda::MotionLimits::panda(Scalar(0.9));
  Vec<7> q = model.default_configurations[2], qd = Vec<7>::Zero();
  q(5) = Scalar(panda::PandaModel::q_max_rad[5]) - Scalar(0.29);
  qd(5) = limits.velocity(5);
  gen.reset(q, qd);
  const int goal = model.scene.find("front-mid-center");
  gen.set_goal({model.scene.cubbies[goal].target, goal});
  Vec<7> qd_prev = gen.velocity(), qdd_prev = gen.acceleration();
  Scalar highest = q(5);
  int hard = 0;
  for (int t = 0; t < 2000; ++t) {
    CHECK(loom::is_usable(gen.step(Scalar(1e-3))));
    highest = std::fmax(highest, gen.position()(5));
    if (gen.limited() & panda::limited_velocity_hard) ++hard;
    CHECK((gen.limited() & panda::limited_position) == 0);
    for (int j = 0; j < 7; ++j) {
      CHECK(std::fabs(gen.velocity()(j)) <= limits.velocity(j) * Scalar(1.0001));
      CHECK(std::fabs(gen.velocity()(j) - qd_prev(j)) <=
            limits.acceleration(j) * Scalar(1e-3) * Scalar(1.0001));
      CHECK(std::fabs(gen.acceleration()(j) - qdd_prev(j)) <= limits.jerk(j) * Scalar(1e-3) * Scalar(1.001));
    }
    qd_prev = gen.velocity();
    qdd_prev = gen.acceleration();
  }
  MESSAGE("joint 6 came within " << Scalar(panda::PandaModel::q_max_rad[5]) - highest
                                 << " rad of its limit; hard-bound steps: " << hard);
  CHECK(highest <= Scalar(panda::PandaModel::q_max_rad[5]) - gen.position_margin_rad);
  CHECK(hard > 0);  // the case needs the hard bound (else it proves nothing)
}

TEST_CASE("stopping_distance bounds a jerk-limited braking simulated at 10 us (within 0.1 mm or 1 %)") {
  // Joint 6's generator limits: 0.9 of 20 rad/s^2 and 10,000 rad/s^3, braking at 80 % of that.
  const double J = 9000, b = 0.8 * 18;
  const double cases[][2] = {{0.005, 8.95}, {0.5, 18},  {2.35, 0},  {1.0, -10},
                             {0.0, 5},      {-0.2, 18}, {0.01, -18}};
  for (const auto& c : cases) {
    double v = c[0], a = c[1], x = 0, x_max = 0;
    const double h = 1e-5;
    // Ramp the acceleration down at J to -b, hold it until the velocity is zero.
    for (int i = 0; i < 10'000'000 && (v > 0 || a > 0); ++i) {
      a = std::fmax(a - J * h, -b);
      v += a * h;
      x += v * h;
      x_max = std::fmax(x_max, x);
    }
    const double bound = double(
        panda::CubbyMotionGenerator::stopping_distance(Scalar(c[0]), Scalar(c[1]), Scalar(J), Scalar(b)));
    CAPTURE(c[0]);
    CAPTURE(c[1]);
    CHECK(bound >= x_max - 1e-6);
    CHECK(bound <= x_max * 1.01 + 1e-4);
  }
}

TEST_CASE(
    "the motion generator never reaches its position clamp when the fabric presses joint 6 against its "
    "limit") {
  // In the cubby sweeps (sim plant, base (-0.1, +0.1, 0), default configurations with joint 6
  // at 3.5 rad) the fabric drove joint 6 into its upper limit while accelerating toward it, and
  // the clamp's velocity step was a commanded acceleration the supervisor stopped on. Here a
  // posture pull to 0.3 rad beyond the limit does the same pressing, for 6 s.
  panda::CubbyFabricModel model = panda::make_cubby_fabric_model({Scalar(-0.1), Scalar(0.1), Scalar(0)});
  const int goal = model.scene.find("left-low");
  const Vec<7> start = model.default_configurations[panda::select_default_configuration(
      model, model.scene.cubbies[goal].target)];
  for (Vec<7>& q : model.default_configurations) q(5) = Scalar(panda::PandaModel::q_max_rad[5] + 0.3);
  model.params.default_config.lambda_dc = Scalar(10);
  model.params.default_config.k = Scalar(100);
  panda::CubbyMotionGenerator gen(model);
  const panda::MotionLimits limits = panda::MotionLimits::panda(Scalar(0.9));
  gen.reset(start);
  gen.set_goal({model.scene.cubbies[goal].target, goal});
  Vec<7> qd_prev = gen.velocity(), qdd_prev = gen.acceleration();
  Scalar highest = gen.position()(5);
  int clamped = 0, hard = 0;
  for (int t = 0; t < 6000; ++t) {
    CHECK(loom::is_usable(gen.step(Scalar(1e-3))));
    highest = std::fmax(highest, gen.position()(5));
    if (gen.limited() & panda::limited_position) ++clamped;
    if (gen.limited() & panda::limited_velocity_hard) ++hard;
    for (int j = 0; j < 7; ++j) {
      CHECK(std::fabs(gen.velocity()(j) - qd_prev(j)) <=
            limits.acceleration(j) * Scalar(1e-3) * Scalar(1.0001));
      CHECK(std::fabs(gen.acceleration()(j) - qdd_prev(j)) <= limits.jerk(j) * Scalar(1e-3) * Scalar(1.001));
    }
    qd_prev = gen.velocity();
    qdd_prev = gen.acceleration();
  }
  MESSAGE("joint 6 came within " << Scalar(panda::PandaModel::q_max_rad[5]) - highest
                                 << " rad of its limit; hard-bound steps: " << hard);
  CHECK(clamped == 0);
  CHECK(hard > 0);  // the case needs the hard bound near the limit (else it proves nothing)
  CHECK(highest <= Scalar(panda::PandaModel::q_max_rad[5]) - gen.position_margin_rad);
}

#if LOOM_TEST_ALLOCATIONS
TEST_CASE("10,000 cubby fabric evaluations allocate nothing") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  panda::CubbyFabricData d;
  std::mt19937 rng(1);
  const Vec<7> q = random_configuration(rng), qd = random_velocity(rng);
  const panda::CubbyGoal goal{model.scene.cubbies[3].target, 3};
  loom::test::AllocationWindow window;
  // what this counts is allocations; the evaluation's status is checked by the tests above
  for (int i = 0; i < 10000; ++i) (void)panda::evaluate_cubby_fabric(model, d, goal, q, qd);
  CHECK(window.allocations() == 0);
}
#endif

TEST_CASE("the generator's margin covers the catch-up after missing set-points: 4 periods at 1 kHz, 1 at 100 Hz") {
  // A drive bridging n missing set-points at its last velocity, then reaching the next one in one
  // period: simulated on a joint accelerating at the generator's limit, the catch-up velocity is
  // v + a T n (n + 1) / 2 (exact for a constant acceleration), the bound the margin is built on.
  for (const double T : {1e-3, 1e-2}) {
    for (int n = 1; n <= 5; ++n) {
      const double a = 0.9 * panda::PandaModel::qdd_max_rad_s2[5];
      auto p = [&](int k) { return 0.5 * a * (k * T) * (k * T); };  // targets, one per period
      const int k = 100;                                              // the last set-point received
      const double v_last = (p(k) - p(k - 1)) / T;
      const double extrapolated = p(k) + n * v_last * T;
      const double catch_up = (p(k + n + 1) - extrapolated) / T;
      const double v_next = (p(k + n + 1) - p(k + n)) / T;
      CHECK(catch_up == doctest::Approx(v_next + a * T * n * (n + 1) / 2).epsilon(1e-9));
    }
  }
  CHECK(panda::bridged_periods_within_limits(panda::default_motion_limit_fraction, 1e-3) == 4);
  CHECK(panda::bridged_periods_within_limits(panda::default_motion_limit_fraction, 1e-2) == 1);
  CHECK(panda::bridged_periods_within_limits(1.0, 1e-3) == 0);  // no margin, no gap covered
  // Joints 6 and 7 bind (20 rad/s^2 at 2.61 rad/s): at n = 4, 2.349 + 0.18 <= 2.61; at n = 5, 2.619.
  CHECK(0.9 * 2.61 + 0.9 * 20 * 1e-3 * 15 > 2.61);
}
