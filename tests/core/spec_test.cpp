// Spec algebra (core/include/loom/core/spec.hpp, maps.hpp, fabric.hpp):
// pullback through a nonlinear map against finite-difference J and Jdot qd,
// composition of maps, the metric-weighted average of summed geometries, and
// HD2 of sums and pullbacks of geometric terms.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "core_test_support.hpp"

using namespace loom;
using loom::test::S;

namespace {

/// Tolerance of a comparison against second finite differences
/// (eps^(1/2) accuracy): 100 sqrt(eps) (1.5e-6 for double, 3.5e-2 for float).
S second_difference_tolerance() {
  return S(100) * std::sqrt(std::numeric_limits<S>::epsilon());
}

/// J and Jdot qd of x = phi(q) by finite differences of positions only.
template <int N, int D, typename Phi>
TaskState<N, D> finite_difference_state(Phi&& phi, const Vec<D>& q, const Vec<D>& qd) {
  TaskState<N, D> s;
  const S h = test::fd_step();
  for (int j = 0; j < D; ++j) {
    Vec<D> e = Vec<D>::Zero();
    e(j) = h;
    s.J.col(j) = (phi(Vec<D>(q + e)) - phi(Vec<D>(q - e))) / (S(2) * h);
  }
  const S h2 = std::sqrt(std::sqrt(std::numeric_limits<S>::epsilon()));
  s.x = phi(q);
  s.xd = s.J * qd;
  s.Jdot_qd = (phi(Vec<D>(q + h2 * qd)) - S(2) * s.x + phi(Vec<D>(q - h2 * qd))) / (h2 * h2);
  return s;
}

test::PlanarChainMap<3> three_link() {
  test::PlanarChainMap<3> m;
  m.lengths = Vec<3>(S(1), S(0.8), S(0.5));
  return m;
}

}  // namespace

TEST_CASE("planar chain test map: analytic J and Jdot qd match finite differences") {
  test::Random rng(21);
  const auto chain = three_link();
  for (int k = 0; k < 50; ++k) {
    const Vec<3> q = rng.vec<3>(S(-3), S(3)), qd = rng.vec<3>(S(-2), S(2));
    TaskState<2, 3> s;
    REQUIRE(chain.evaluate(q, qd, s) == loom::Status::ok);
    const auto fd = finite_difference_state<2, 3>([&](const Vec<3>& u) { return chain.position(u); }, q, qd);
    CHECK(test::close(s.J, fd.J, test::fd_tolerance()));
    CHECK(test::close(s.Jdot_qd, fd.Jdot_qd, second_difference_tolerance()));
  }
}

TEST_CASE("pullback of energy and policy specs equals the one from finite-difference J and Jdot qd") {
  test::Random rng(22);
  const auto chain = three_link();
  AttractorTerm<2> term;
  term.params.form = PolicyForm::geometric;
  for (int k = 0; k < 50; ++k) {
    const Vec<3> q = rng.vec<3>(S(-3), S(3)), qd = rng.vec<3>(S(-2), S(2));
    TaskState<2, 3> s;
    REQUIRE(chain.evaluate(q, qd, s) == loom::Status::ok);
    const auto fd = finite_difference_state<2, 3>([&](const Vec<3>& u) { return chain.position(u); }, q, qd);
    const TermEval<2> e = term.evaluate(s.x, s.xd);
    const NaturalSpec<2> natural{e.M, e.f};
    const PolicySpec<2> policy{e.M, e.Mpi};
    const NaturalSpec<3> a = pullback(natural, s), b = pullback(natural, fd);
    const PolicySpec<3> c = pullback(policy, s), d = pullback(policy, fd);
    CHECK(test::close(a.M, b.M, test::fd_tolerance()));
    CHECK(test::close(a.f, b.f, second_difference_tolerance()));
    CHECK(test::close(c.M, d.M, test::fd_tolerance()));
    CHECK(test::close(c.Mpi, d.Mpi, second_difference_tolerance()));
  }
}

TEST_CASE("pulled-back energy spec is the Euler-Lagrange equation of the composed energy L(phi(q), J qd)") {
  test::Random rng(23);
  test::PlanarChainMap<2> chain;
  chain.lengths = Vec<2>(S(1), S(0.7));
  AttractorTerm<2> term;
  term.params.alpha_m = S(1.2);
  auto root_energy = [&](const Vec<2>& q, const Vec<2>& qd) {
    TaskState<2, 2> s;
    REQUIRE(chain.evaluate(q, qd, s) == loom::Status::ok);
    return term.energy(s.x, s.xd);
  };
  for (int k = 0; k < 50; ++k) {
    const Vec<2> q = rng.vec<2>(S(-3), S(3)), qd = rng.vec<2>(S(-2), S(2));
    TaskState<2, 2> s;
    REQUIRE(chain.evaluate(q, qd, s) == loom::Status::ok);
    const TermEval<2> e = term.evaluate(s.x, s.xd);
    const NaturalSpec<2> root = pullback(NaturalSpec<2>{e.M, e.f}, s);
    Mat<2, 2> M_fd;
    Vec<2> f_fd;
    test::finite_difference_spec<2>(root_energy, q, qd, S(0.5), M_fd, f_fd);
    INFO("q = " << q.transpose() << ", qd = " << qd.transpose());
    CHECK(test::close(root.M, M_fd, test::fd_tolerance()));
    CHECK(test::close(root.f, f_fd, S(10) * test::fd_tolerance()));
  }
}

TEST_CASE("pulled-back policy reproduces the task policy: xdd of q + t qd + t^2/2 pi_root equals pi") {
  test::Random rng(24);
  const auto chain = three_link();
  AttractorTerm<2> term;
  term.params.form = PolicyForm::geometric;
  for (int k = 0; k < 50; ++k) {
    const Vec<3> q = rng.vec<3>(S(-3), S(3)), qd = rng.vec<3>(S(-2), S(2));
    TaskState<2, 3> s;
    REQUIRE(chain.evaluate(q, qd, s) == loom::Status::ok);
    if (s.J.jacobiSvd().singularValues()(1) < S(0.2)) continue;  // near a singular arm pose
    const TermEval<2> e = term.evaluate(s.x, s.xd);
    PolicySpec<3> root = pullback(PolicySpec<2>{e.M, e.Mpi}, s);
    // The root metric J'MJ has rank 2 of 3: add a small joint-space metric so
    // the root policy is unique (the task part is unaffected in the limit).
    root.M += S(1e-9) * Mat<3, 3>::Identity();
    Vec<3> qdd;
    CHECK(is_usable(root.policy(qdd)));
    // Task acceleration J qdd + Jdot qd must equal pi where J has full row rank.
    const Vec<2> xdd = s.J * qdd + s.Jdot_qd;
    CHECK(test::close(xdd, e.pi, S(1e3) * test::identity_tolerance() + S(1e-6)));
    // ... and the same from positions only (second difference in time).
    const S h = std::sqrt(std::sqrt(std::numeric_limits<S>::epsilon()));
    auto path = [&](S t) { return chain.position(Vec<3>(q + t * qd + S(0.5) * t * t * qdd)); };
    const Vec<2> xdd_fd = (path(h) - S(2) * path(S(0)) + path(-h)) / (h * h);
    // (the path's fourth derivative is large near singular poses: 10x the tolerance)
    CHECK(test::close(xdd_fd, e.pi, S(10) * second_difference_tolerance()));
  }
}

TEST_CASE("composed map (circle distance after planar chain) matches finite differences") {
  test::Random rng(25);
  const CircleDistanceMap<2> circle{Vec<2>(S(1.2), S(0.4)), S(0.3)};
  const auto composed = compose_maps(circle, three_link());
  const auto chain = three_link();
  for (int k = 0; k < 50; ++k) {
    const Vec<3> q = rng.vec<3>(S(-3), S(3)), qd = rng.vec<3>(S(-2), S(2));
    TaskState<1, 3> s;
    if (composed.evaluate(q, qd, s) != Status::ok) continue;
    auto phi = [&](const Vec<3>& u) {
      return Vec<1>((chain.position(u) - circle.center).norm() / circle.radius - S(1));
    };
    const auto fd = finite_difference_state<1, 3>(phi, q, qd);
    CHECK(test::close(s.x, fd.x, test::identity_tolerance()));
    CHECK(test::close(s.J, fd.J, test::fd_tolerance()));
    CHECK(test::close(s.Jdot_qd, fd.Jdot_qd, second_difference_tolerance()));
    CHECK(test::close(s.xd, Vec<1>(s.J * qd), test::identity_tolerance()));
  }
}

TEST_CASE("the summed geometry is the metric-weighted average of its parts") {
  test::Random rng(26);
  for (int k = 0; k < 100; ++k) {
    PolicySpec<3> parts[3];
    Vec<3> pis[3];
    PolicySpec<3> sum;
    for (int i = 0; i < 3; ++i) {
      pis[i] = rng.vec<3>(S(-3), S(3));
      parts[i] = PolicySpec<3>::from_policy(rng.spd<3>(S(0.1), S(5)), pis[i]);
      sum += parts[i];
    }
    CHECK(test::close((parts[0] + parts[1] + parts[2]).Mpi, sum.Mpi, test::identity_tolerance()));
    Vec<3> avg;
    CHECK(sum.policy(avg) == Status::ok);
    // Stationarity: sum_i M_i (avg - pi_i) = 0 ...
    Vec<3> residual = Vec<3>::Zero();
    for (int i = 0; i < 3; ++i) residual += parts[i].M * (avg - pis[i]);
    CHECK(residual.norm() <= S(100) * test::identity_tolerance() * (S(1) + sum.Mpi.norm()));
    // ... and a minimum of sum_i |a - pi_i|^2_{M_i}.
    auto cost = [&](const Vec<3>& a) {
      S c = S(0);
      for (int i = 0; i < 3; ++i) c += (a - pis[i]).dot(parts[i].M * (a - pis[i]));
      return c;
    };
    const Vec<3> delta = rng.vec<3>(S(-0.1), S(0.1));
    CHECK(cost(avg) <= cost(Vec<3>(avg + delta)));
  }
}

TEST_CASE("root geometry of a fabric is the metric-weighted least-squares fit of the pulled-back policies") {
  test::Random rng(27);
  const auto chain = three_link();
  AttractorTerm<2> straight;
  straight.params.form = PolicyForm::geometric;
  DefaultConfigTerm<3> dc;
  const OffsetMap<3> dc_map{Vec<3>(S(1.57), S(-1.57), S(-1.57))};
  for (int k = 0; k < 50; ++k) {
    const Vec<3> q = rng.vec<3>(S(-3), S(3)), qd = rng.vec<3>(S(-2), S(2));
    TaskState<2, 3> s_ee;
    REQUIRE(chain.evaluate(q, qd, s_ee) == loom::Status::ok);
    TaskState<3, 3> s_dc;
    REQUIRE(dc_map.evaluate(q, qd, s_dc) == loom::Status::ok);
    RootChannels<3> ch;
    ch.reset();
    CHECK(loom::is_usable(accumulate(ch, s_ee, straight)));
    CHECK(loom::is_usable(accumulate(ch, s_dc, dc)));
    Vec<3> a;
    CHECK(is_usable(solve_metric(ch.energy.M, ch.geometry.Mpi, a)));  // geometric terms only: M = M_e
    const TermEval<2> e1 = straight.evaluate(s_ee.x, s_ee.xd);
    const TermEval<3> e2 = dc.evaluate(s_dc.x, s_dc.xd);
    const Vec<3> gradient = s_ee.J.transpose() * e1.M * (s_ee.J * a + s_ee.Jdot_qd - e1.pi) +
                            s_dc.J.transpose() * e2.M * (s_dc.J * a + s_dc.Jdot_qd - e2.pi);
    CHECK(gradient.norm() <= S(100) * test::identity_tolerance() * (S(1) + ch.geometry.Mpi.norm()));
  }
}

TEST_CASE("sums and pullbacks of geometric terms stay HD2 at the root") {
  test::Random rng(28);
  const auto chain = three_link();
  AttractorTerm<2> straight;
  straight.params.form = PolicyForm::geometric;
  CircleRepulsionTerm gated, position_only;
  position_only.params.velocity_gated = false;
  JointLimitTerm limit;
  limit.params.velocity_gated = false;
  const auto obstacle = compose_maps(CircleDistanceMap<2>{Vec<2>(S(0.2), S(2.4)), S(0.2)}, chain);
  const auto fabric = make_fabric<3>(
      attach(OffsetMap<3>{Vec<3>(S(1.57), S(-1.57), S(-1.57))}, DefaultConfigTerm<3>{}),
      attach(compose_maps(OffsetMap<2>{Vec<2>(S(-1), S(1))}, chain), straight), attach(obstacle, gated),
      attach(obstacle, position_only), attach(CoordinateLimitMap<3>::lower(1, S(-3.2)), limit),
      attach(CoordinateLimitMap<3>::upper(1, S(3.2)), limit));
  decltype(fabric)::Data data;
  int checked = 0;
  for (int k = 0; k < 100; ++k) {
    const Vec<3> q = rng.vec<3>(S(-3), S(3)), qd = rng.vec<3>(S(-2), S(2));
    const S l = rng.uniform(S(0.01), S(3));
    if (!is_usable(evaluate(fabric, data, q, qd))) continue;
    Vec<3> pi_a;
    const Mat<3, 3> M_a = data.channels.energy.M;
    CHECK(loom::is_usable(solve_metric(M_a, data.channels.geometry.Mpi, pi_a)));
    CHECK(is_usable(evaluate(fabric, data, q, Vec<3>(l * qd))));
    Vec<3> pi_b;
    CHECK(loom::is_usable(solve_metric(data.channels.energy.M, data.channels.geometry.Mpi, pi_b)));
    CHECK(test::close(data.channels.energy.M, M_a, test::identity_tolerance()));
    CHECK(test::close(pi_b, Vec<3>(l * l * pi_a), S(100) * test::identity_tolerance()));
    ++checked;
  }
  CHECK(checked > 80);
}

TEST_CASE("Fabric::evaluate equals accumulate() called by hand, bit for bit") {
  test::Random rng(29);
  const auto chain = three_link();
  const OffsetMap<2> target_offset{Vec<2>(S(-1), S(1))};
  const auto target = compose_maps(target_offset, chain);
  const AttractorTerm<2> attractor;
  const DefaultConfigTerm<3> dc;
  const OffsetMap<3> dc_map{Vec<3>(S(1.57), S(-1.57), S(-1.57))};
  const auto fabric = make_fabric<3>(attach(target, attractor), attach(dc_map, dc),
                                     attach(IdentityMap<3>{}, ExecutionEnergy<3>{}));
  decltype(fabric)::Data data;
  for (int k = 0; k < 20; ++k) {
    const Vec<3> q = rng.vec<3>(S(-3), S(3)), qd = rng.vec<3>(S(-2), S(2));
    CHECK(evaluate(fabric, data, q, qd) == Status::ok);
    RootChannels<3> ch;
    ch.reset();
    TaskState<2, 3> s1;
    REQUIRE(target.evaluate(q, qd, s1) == loom::Status::ok);
    CHECK(loom::is_usable(accumulate(ch, s1, attractor)));
    TaskState<3, 3> s2;
    REQUIRE(dc_map.evaluate(q, qd, s2) == loom::Status::ok);
    CHECK(loom::is_usable(accumulate(ch, s2, dc)));
    TaskState<3, 3> s3;
    REQUIRE(IdentityMap<3>{}.evaluate(q, qd, s3) == loom::Status::ok);
    CHECK(loom::is_usable(accumulate(ch, s3, ExecutionEnergy<3>{})));
    CHECK(ch.energy.M == data.channels.energy.M);
    CHECK(ch.energy.f == data.channels.energy.f);
    CHECK(ch.geometry.Mpi == data.channels.geometry.Mpi);
    CHECK(ch.forcing.Mpi == data.channels.forcing.Mpi);
    CHECK(ch.execution.M == data.channels.execution.M);
    CHECK(ch.execution_energy == data.channels.execution_energy);
    CHECK(std::fabs(ch.execution_energy - S(0.5) * qd.squaredNorm()) <=
          test::identity_tolerance() * (S(1) + qd.squaredNorm()));
  }
}

TEST_CASE("a non-finite or failing map is reported and contributes nothing") {
  const auto chain = three_link();
  const auto fabric = make_fabric<3>(
      attach(compose_maps(CircleDistanceMap<2>{Vec<2>(S(2.3), S(0)), S(0.2)}, chain), CircleRepulsionTerm{}),
      attach(OffsetMap<3>{}, DefaultConfigTerm<3>{}));
  decltype(fabric)::Data data;
  // The chain tip is exactly at the circle centre for q = 0: map out of range.
  CHECK(evaluate(fabric, data, Vec<3>::Zero(), Vec<3>(S(0.1), S(0), S(0))) == Status::out_of_range);
  CHECK(data.channels.energy.M.isApprox(S(0.5) * Mat<3, 3>::Identity()));
  const S nan = std::numeric_limits<S>::quiet_NaN();
  CHECK(evaluate(fabric, data, Vec<3>(nan, S(0), S(0)), Vec<3>::Zero()) == Status::non_finite_input);
  CHECK(data.channels.energy.M.isZero(0));
}
