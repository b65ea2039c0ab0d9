// Energization, forcing with damping and speed control
// (core/include/loom/core/speed_control.hpp, integrators.hpp): the sign of
// the energization coefficient, the zero-work form, conservation of L_e by an
// energized geometry, monotone decrease of H_e + psi with forcing and damping,
// convergence, determinism and the numerical guards.
#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "core_test_support.hpp"

using namespace loom;
using loom::test::S;

namespace {

test::PlanarChainMap<3> three_link() {
  test::PlanarChainMap<3> m;
  m.lengths = Vec<3>(S(1), S(0.8), S(0.5));
  return m;
}

/// A purely geometric fabric on the 3-link arm (no velocity switches, so the
/// flow is smooth and RK4 keeps its order): default configuration,
/// straight-line end-effector attractor, a circle obstacle and joint limits.
auto geometric_arm_fabric() {
  const auto chain = three_link();
  AttractorTerm<2> straight;
  straight.params.form = PolicyForm::geometric;
  CircleRepulsionTerm obstacle;
  obstacle.params.velocity_gated = false;
  JointLimitTerm limit;
  limit.params.velocity_gated = false;
  DefaultConfigTerm<3> dc;
  return make_fabric<3>(
      attach(OffsetMap<3>{Vec<3>(S(1.57), S(-1.57), S(-1.57))}, dc),
      attach(compose_maps(OffsetMap<2>{Vec<2>(S(-1), S(1.2))}, chain), straight),
      attach(compose_maps(CircleDistanceMap<2>{Vec<2>(S(0.3), S(2.6)), S(0.25)}, chain), obstacle),
      attach(CoordinateLimitMap<3>::lower(0, S(-3.3)), limit),
      attach(CoordinateLimitMap<3>::upper(0, S(3.3)), limit),
      attach(CoordinateLimitMap<3>::lower(1, S(-3.3)), limit),
      attach(CoordinateLimitMap<3>::upper(1, S(3.3)), limit),
      attach(CoordinateLimitMap<3>::lower(2, S(-3.3)), limit),
      attach(CoordinateLimitMap<3>::upper(2, S(3.3)), limit));
}

struct ParticleScene {
  Vec<2> target = Vec<2>(S(-3), S(0));
  Vec<2> obstacle_center = Vec<2>(S(0), S(0));
  S obstacle_radius = S(1);
};

/// The paper's particle fabric (appendix "Controlled Particle Experiments"
/// parameters): attractor as forcing term, circle repulsion (geometric or
/// Lagrangian, gated or not), execution energy L_ex = qd'qd / v_d.
auto particle_fabric(const ParticleScene& scene, PolicyForm form, bool gated, S v_d) {
  AttractorTerm<2> attractor;  // m_high = 2, m_low = 0.2, alpha_m = 0.75, k = 10, alpha_psi = 10
  attractor.params.as_forcing_term = form == PolicyForm::geometric;
  CircleRepulsionTerm repulsion;  // k_b = 20, alpha_b = 1
  repulsion.params.velocity_gated = gated;
  repulsion.params.form = form;
  return make_fabric<2>(attach(OffsetMap<2>{scene.target}, attractor),
                        attach(CircleDistanceMap<2>{scene.obstacle_center, scene.obstacle_radius}, repulsion),
                        attach(IdentityMap<2>{}, ExecutionEnergy<2>::for_desired_speed(v_d)));
}

/// H_e + psi for the particle fabric: L_e of the energy channel plus the
/// potentials of the terms that force (the attractor; in a Lagrangian fabric
/// the repulsion too).
template <typename Fabric>
S total_energy(const Fabric& fabric, typename Fabric::Data& data, const Vec<2>& q, const Vec<2>& qd) {
  CHECK(loom::is_usable(evaluate(fabric, data, q, qd)));
  const auto& attractor = std::get<0>(fabric.attachments).term;
  const auto& repulsion = std::get<1>(fabric.attachments).term;
  S H = data.channels.fabric_energy + attractor.potential(std::get<0>(data.states).x);
  if (repulsion.role() == TermRole::lagrangian) H += repulsion.potential(std::get<1>(data.states).x);
  return H;
}

}  // namespace

TEST_CASE("energization coefficient gives the zero-work form: xd' f_f = 0 and M xdd + f + f_f = 0") {
  test::Random rng(31);
  for (int k = 0; k < 200; ++k) {
    const Mat<3, 3> M = rng.spd<3>(S(0.1), S(10));
    const Vec<3> f = rng.vec<3>(S(-5), S(5)), pi = rng.vec<3>(S(-5), S(5)), xd = rng.vec<3>(S(-2), S(2));
    Status s = Status::ok;
    const S alpha = energization_coefficient(M, f, pi, xd, s);
    CHECK(s == Status::ok);
    // f_f = P_e [-M pi - f], P_e = M R, R = M^-1 - xd xd' / (xd' M xd)  (eq. ZeroWorkEnergizationForm)
    const Mat<3, 3> R = M.inverse() - xd * xd.transpose() / xd.dot(M * xd);
    const Vec<3> f_f = M * R * (-M * pi - f);
    CHECK(std::fabs(xd.dot(f_f)) <= S(100) * test::identity_tolerance() * xd.norm() * (S(1) + f_f.norm()));
    const Vec<3> xdd = pi + alpha * xd;
    CHECK(test::close(Vec<3>(M * xdd + f + f_f), Vec<3>::Zero(),
                      S(100) * test::identity_tolerance() * (S(1) + f.norm())));
    // dL/dt = xd'(M xdd + f) = 0 for the energized acceleration.
    CHECK(std::fabs(xd.dot(M * xdd + f)) <=
          S(100) * test::identity_tolerance() * (S(1) + xd.norm() * f.norm() + xd.dot(M * xd) * pi.norm()));
  }
}

TEST_CASE("energized geometry conserves its Finsler energy: drift below 1e-6 over 2 s, RK4 at 1 ms") {
  const auto fabric = geometric_arm_fabric();
  decltype(fabric)::Data data;
  test::Random rng(32);
  // In float the bound is set by rounding, not by the integrator: 1e4 eps = 1.2e-3.
  const S tolerance = std::fmax(S(1e-6), S(1e4) * std::numeric_limits<S>::epsilon());
  for (int trial = 0; trial < 3; ++trial) {
    Vec<3> q = Vec<3>(S(1.57), S(-1.57), S(-1.57)) + rng.vec<3>(S(-0.5), S(0.5));
    Vec<3> qd = rng.vec<3>(S(-1), S(1));
    auto accel = [&](const Vec<3>& qq, const Vec<3>& vv) {
      // evaluate()'s status is data.channels.status, which the solve returns if it is not usable
      (void)evaluate(fabric, data, qq, vv);
      return solve_energized(data.channels, vv).qdd;
    };
    auto energy = [&](const Vec<3>& qq, const Vec<3>& vv) {
      // evaluate()'s status is data.channels.status, which the solve returns if it is not usable
      (void)evaluate(fabric, data, qq, vv);
      return data.channels.fabric_energy;
    };
    const S L0 = energy(q, qd);
    S worst_drift = S(0);
    for (int step = 0; step < 2000; ++step) {
      CHECK(rk4_step(q, qd, S(0.001), accel) == Status::ok);
      worst_drift = std::fmax(worst_drift, std::fabs(energy(q, qd) - L0) / L0);
    }
    INFO("trial " << trial << ": L0 = " << L0 << ", worst relative drift = " << worst_drift);
    CHECK(worst_drift < tolerance);
    CHECK(qd.norm() > S(0.01));  // it did move
  }
}

TEST_CASE("the paper's printed sign of alpha (extra leading minus) does not conserve the energy") {
  const auto fabric = geometric_arm_fabric();
  decltype(fabric)::Data data;
  Vec<3> q(S(1.3), S(-1.2), S(-1.9)), qd(S(0.6), S(-0.4), S(0.8));
  auto accel = [&](const Vec<3>& qq, const Vec<3>& vv) {
    // evaluate()'s status is data.channels.status, which the solve returns if it is not usable
    (void)evaluate(fabric, data, qq, vv);
    const RootSolveResult<3> r = solve_energized(data.channels, vv);
    return Vec<3>(r.qdd - S(2) * r.alpha_Le * vv);  // pi_0 - alpha qd
  };
  CHECK(loom::is_usable(evaluate(fabric, data, q, qd)));
  const S L0 = data.channels.fabric_energy;
  for (int step = 0; step < 2000; ++step) CHECK(loom::is_usable(rk4_step(q, qd, S(0.001), accel)));
  // The energy drifts away; it may carry the arm out of a joint limit's domain (out_of_range: that
  // barrier adds nothing), which no energy-conserving run does.
  const Status end = evaluate(fabric, data, q, qd);
  INFO("status at the end: " << to_string(end));
  CHECK((end == Status::out_of_range || is_usable(end)));
  CHECK(std::fabs(data.channels.fabric_energy - L0) / L0 > S(1e-3));
}

TEST_CASE(
    "with damping and forcing H_e + psi never increases and the particle comes to rest at the minimum") {
  const ParticleScene scene;
  for (PolicyForm form : {PolicyForm::geometric, PolicyForm::lagrangian}) {
    const auto fabric = particle_fabric(scene, form, /*gated=*/false, S(2));
    decltype(fabric)::Data data;
    Vec<2> q(S(3), S(0.4)), qd = Vec<2>::Zero();
    auto accel = [&](const Vec<2>& qq, const Vec<2>& vv) {
      // evaluate()'s status is data.channels.status, which the solve returns if it is not usable
      (void)evaluate(fabric, data, qq, vv);
      return solve_with_damping(data.channels, vv, S(2)).qdd;
    };
    S H = total_energy(fabric, data, q, qd);
    const S H0 = H;
    // Integration tolerance per 1 ms RK4 step (rounding-limited in float).
    const S step_tolerance = std::fmax(S(1e-9), S(100) * std::numeric_limits<S>::epsilon()) * (S(1) + H0);
    S worst_increase = S(0);
    S closest_to_obstacle = S(1e9);
    for (int step = 0; step < 20000; ++step) {
      CHECK(rk4_step(q, qd, S(0.001), accel) == Status::ok);
      const S H_next = total_energy(fabric, data, q, qd);
      worst_increase = std::fmax(worst_increase, H_next - H);
      closest_to_obstacle = std::fmin(closest_to_obstacle, std::get<1>(data.states).x(0));
      H = H_next;
    }
    INFO("form " << (form == PolicyForm::geometric ? "geometric" : "lagrangian") << ": H0 = " << H0
                 << ", final H = " << H << ", worst step increase = " << worst_increase
                 << ", final q = " << q.transpose());
    CHECK(worst_increase <= step_tolerance);
    CHECK(H < S(0.01) * H0);
    CHECK(closest_to_obstacle > S(0));
    if (form == PolicyForm::geometric) {
      // A geometric fabric is unbiased: it rests at the potential's minimum.
      CHECK((q - scene.target).norm() < S(1e-3));
    }
    CHECK(qd.norm() < S(1e-3));
  }
}

TEST_CASE("speed control reaches the target without entering the obstacle and keeps positive damping") {
  const ParticleScene scene;
  const S v_d = S(2.5);
  const auto fabric = particle_fabric(scene, PolicyForm::geometric, /*gated=*/true, v_d);
  decltype(fabric)::Data data;
  SpeedControlParams p;
  p.desired_execution_energy = v_d;  // L_ex = |qd|^2 / v_d equals v_d at speed v_d
  Vec<2> q(S(3), S(0.4)), qd = Vec<2>::Zero();
  S closest = S(1e9), top_speed = S(0);
  int violations = 0;
  for (int step = 0; step < 15000; ++step) {
    auto accel = [&](const Vec<2>& qq, const Vec<2>& vv) {
      // evaluate()'s status is data.channels.status, which the solve returns if it is not usable
      (void)evaluate(fabric, data, qq, vv);
      const RootSolveResult<2> r =
          solve_with_speed_control(data.channels, vv, std::get<0>(data.states).x.norm(), p);
      // Theorem III.18 (Optimization Fabrics): relative to the energized system the
      // damping stays positive, alpha_reg <= alpha_Le - B_low, except for the boost.
      if (r.alpha_reg - r.alpha_boost >
          r.alpha_Le - p.damping_low +
              test::identity_tolerance() * (S(1) + std::fabs(r.alpha_Le) + std::fabs(r.alpha_ex_eta)))
        ++violations;
      return r.qdd;
    };
    CHECK(rk4_step(q, qd, S(0.001), accel) == Status::ok);
    closest = std::fmin(closest, std::get<1>(data.states).x(0));
    top_speed = std::fmax(top_speed, qd.norm());
  }
  INFO("final q = " << q.transpose() << ", top speed = " << top_speed << ", closest = " << closest);
  CHECK(violations == 0);
  CHECK((q - scene.target).norm() < S(0.01));
  CHECK(closest > S(0));
  CHECK(top_speed > S(0.9) * v_d);
  CHECK(top_speed < S(1.5) * v_d);
}

TEST_CASE("two runs of the same experiment give bit-identical trajectories") {
  auto run = [](Vec<2>* trajectory, int steps) {
    const ParticleScene scene;
    const auto fabric = particle_fabric(scene, PolicyForm::geometric, true, S(2));
    decltype(fabric)::Data data;
    SpeedControlParams p;
    p.desired_execution_energy = S(2);
    Vec<2> q(S(3), S(0.2)), qd = Vec<2>::Zero();
    for (int i = 0; i < steps; ++i) {
      CHECK(loom::is_usable(rk4_step(q, qd, S(0.01), [&](const Vec<2>& qq, const Vec<2>& vv) {
        // evaluate()'s status is data.channels.status, which the solve returns if it is not usable
        (void)evaluate(fabric, data, qq, vv);
        return solve_with_speed_control(data.channels, vv, std::get<0>(data.states).x.norm(), p).qdd;
      })));
      trajectory[i] = q;
    }
  };
  static Vec<2> a[1500], b[1500];
  run(a, 1500);
  run(b, 1500);
  CHECK(std::memcmp(a, b, sizeof(a)) == 0);
  CHECK((a[1499] - Vec<2>(S(-3), S(0))).norm() < S(0.05));
}

TEST_CASE("zero velocity: the energization denominator is guarded and the solve stays finite") {
  Status s = Status::ok;
  const S alpha = energization_coefficient(Mat<2, 2>(Mat<2, 2>::Identity()), Vec<2>::Zero(),
                                           Vec<2>(S(1), S(2)), Vec<2>::Zero(), s);
  CHECK(alpha == S(0));
  CHECK(s == Status::zero_velocity);
  const ParticleScene scene;
  const auto fabric = particle_fabric(scene, PolicyForm::geometric, true, S(2));
  decltype(fabric)::Data data;
  CHECK(loom::is_usable(evaluate(fabric, data, Vec<2>(S(3), S(0.2)), Vec<2>::Zero())));
  const RootSolveResult<2> r =
      solve_with_speed_control(data.channels, Vec<2>::Zero(), S(6), SpeedControlParams{});
  CHECK(r.status == Status::zero_velocity);
  CHECK(loom::all_finite(r.qdd));
  CHECK(r.qdd.norm() > S(0));  // the forcing still starts the motion from rest
  CHECK(solve_energized(data.channels, Vec<2>::Zero()).qdd.isZero(0));
}

TEST_CASE("a singular root metric is regularised: status says so and qdd is finite") {
  // Only a gated repulsion moving away from the obstacle: M = 0 at the root.
  const auto fabric =
      make_fabric<2>(attach(CircleDistanceMap<2>{Vec<2>::Zero(), S(1)}, CircleRepulsionTerm{}));
  decltype(fabric)::Data data;
  const Vec<2> q(S(2), S(0)), qd(S(1), S(0));
  CHECK(evaluate(fabric, data, q, qd) == Status::ok);
  CHECK(data.channels.energy.M.isZero(0));
  const RootSolveResult<2> r = solve_with_damping(data.channels, qd, S(1));
  CHECK(r.status == Status::singular_metric);
  CHECK(loom::all_finite(r.qdd));
}

TEST_CASE("NaN or Inf anywhere gives an error status and qdd = 0, never NaN") {
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  const ParticleScene scene;
  const auto fabric = particle_fabric(scene, PolicyForm::geometric, true, S(2));
  decltype(fabric)::Data data;
  const Vec<2> q(S(3), S(0.2)), qd(S(-1), S(0.1));
  CHECK(evaluate(fabric, data, q, qd) == Status::ok);
  SpeedControlParams p;
  const RootSolveResult<2> a = solve_with_speed_control(data.channels, Vec<2>(nan, S(0)), S(1), p);
  CHECK(a.status == Status::non_finite_input);
  CHECK(a.qdd.isZero(0));
  const RootSolveResult<2> b = solve_with_speed_control(data.channels, qd, nan, p);
  CHECK(b.status == Status::non_finite_input);
  CHECK(b.qdd.isZero(0));
  RootChannels<2> broken = data.channels;
  broken.energy.M(0, 1) = inf;
  const RootSolveResult<2> c = solve_with_speed_control(broken, qd, S(1), p);
  CHECK_FALSE(is_usable(c.status));
  CHECK(c.qdd.isZero(0));
  broken = data.channels;
  broken.forcing.Mpi(1) = nan;
  CHECK(solve_with_damping(broken, qd, S(1)).qdd.isZero(0));
  CHECK_FALSE(is_usable(solve_with_damping(broken, qd, S(1)).status));
  CHECK(evaluate(fabric, data, Vec<2>(inf, S(0)), qd) == Status::non_finite_input);
  const RootSolveResult<2> d = solve_energized(data.channels, qd);
  CHECK(d.status == Status::non_finite_input);
  CHECK(d.qdd.isZero(0));
  // Metric solve guards.
  Vec<2> x;
  CHECK(solve_metric(Mat<2, 2>(Mat<2, 2>::Identity()), Vec<2>(nan, S(1)), x) == Status::non_finite_input);
  CHECK(x.isZero(0));
  // Integrators leave the state alone on a non-finite acceleration.
  Vec<2> qq = q, vv = qd;
  CHECK(euler_step(qq, vv, S(0.001), [&](const Vec<2>&, const Vec<2>&) { return Vec<2>(nan, S(0)); }) ==
        Status::non_finite_output);
  CHECK(rk4_step(qq, vv, S(0.01), [&](const Vec<2>&, const Vec<2>&) { return Vec<2>(S(0), inf); }) ==
        Status::non_finite_output);
  CHECK(qq == q);
  CHECK(vv == qd);
}

TEST_CASE("metric solve: exact when well conditioned, regularised when singular or ill-conditioned") {
  Vec<2> x;
  const Mat<2, 2> good = (Mat<2, 2>() << S(2), S(0.5), S(0.5), S(1e-3) + S(0.125)).finished();
  CHECK(solve_metric(good, Vec<2>(S(1), S(2)), x) == Status::ok);
  CHECK(test::close(Vec<2>(good * x), Vec<2>(S(1), S(2)), S(100) * test::identity_tolerance()));
  const Mat<2, 2> singular = (Mat<2, 2>() << S(1), S(1), S(1), S(1)).finished();
  CHECK(solve_metric(singular, Vec<2>(S(1), S(1)), x) == Status::singular_metric);
  CHECK(loom::all_finite(x));
  // Regularised solution of a consistent singular system still nearly solves it.
  CHECK(test::close(Vec<2>(singular * x), Vec<2>(S(1), S(1)), S(1e-3)));
  const S tiny = std::numeric_limits<S>::epsilon() * std::numeric_limits<S>::epsilon();
  const Mat<2, 2> ill = (Mat<2, 2>() << S(1), S(0), S(0), tiny).finished();
  CHECK(solve_metric(ill, Vec<2>(S(1), S(1)), x) == Status::singular_metric);
  CHECK(loom::all_finite(x));
  CHECK(solve_metric(Mat<2, 2>(Mat<2, 2>::Zero()), Vec<2>(S(1), S(1)), x) == Status::singular_metric);
  CHECK(loom::all_finite(x));
  const Mat<2, 2> indefinite = (Mat<2, 2>() << S(1), S(0), S(0), S(-1)).finished();
  CHECK(solve_metric(indefinite, Vec<2>(S(1), S(1)), x) == Status::singular_metric);
}

TEST_CASE("explicit Euler and RK4 integrate a harmonic oscillator to their orders") {
  auto spring = [](const Vec<1>& q, const Vec<1>&) { return Vec<1>(-q); };
  for (bool use_rk4 : {false, true}) {
    S errors[2];
    for (int level = 0; level < 2; ++level) {
      const S dt = level == 0 ? S(0.02) : S(0.01);
      Vec<1> q(S(1)), qd(S(0));
      const int steps = int(std::lround(S(1) / dt));
      for (int i = 0; i < steps; ++i)
        use_rk4 ? (void)rk4_step(q, qd, dt, spring) : (void)euler_step(q, qd, dt, spring);
      errors[level] = std::fabs(q(0) - std::cos(S(1)));
    }
    const S order = std::log2(errors[0] / errors[1]);
    INFO((use_rk4 ? "RK4" : "Euler") << " observed order " << order);
    if (use_rk4 && std::numeric_limits<S>::digits < 30) continue;  // float rounding hides the O(dt^4) error
    CHECK(order == doctest::Approx(use_rk4 ? 4.0 : 1.0).epsilon(0.1));
  }
}
