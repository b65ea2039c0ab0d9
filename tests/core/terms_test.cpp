// Properties of every fabric term (core/include/loom/core/terms/): closed-form
// M_e and f_e against finite differences of L_e, policies against the
// gradients of their potentials, HD2 of the geometric forms, and the guards.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "core_test_support.hpp"

using namespace loom;
using loom::test::S;

namespace {

constexpr int kSamples = 200;

template <typename Term>
void check_spec_against_finite_differences(const Term& term, test::Random& rng, S x_lo, S x_hi, S v_lo,
                                           S v_hi, bool sign_matters) {
  constexpr int N = Term::dim;
  int checked = 0;
  for (int k = 0; k < kSamples; ++k) {
    const Vec<N> x = rng.template vec<N>(x_lo, x_hi);
    Vec<N> xd = rng.template vec<N>(v_lo, v_hi);
    if (sign_matters && k % 2 == 1) xd = -xd;  // both pieces of the velocity switch
    const TermEval<N> e = term.evaluate(x, xd);
    CHECK(e.status == Status::ok);
    // h_v small enough that xd +- 2 h_v stays in the same piece of s(xd).
    const S h_v = sign_matters ? S(0.1) * xd.cwiseAbs().minCoeff() : S(0.5);
    Mat<N, N> M_fd;
    Vec<N> f_fd;
    test::finite_difference_spec<N>([&](const Vec<N>& a, const Vec<N>& b) { return term.energy(a, b); }, x,
                                    xd, h_v, M_fd, f_fd);
    INFO("x = " << x.transpose() << ", xd = " << xd.transpose());
    CHECK(test::close(e.M, M_fd, test::fd_tolerance()));
    CHECK(test::close(e.f, f_fd, test::fd_tolerance()));
    CHECK(test::close(e.L, term.energy(x, xd), test::identity_tolerance()));
    ++checked;
  }
  CHECK(checked == kSamples);
}

template <typename Term>
void check_hd2(const Term& term, test::Random& rng, S x_lo, S x_hi) {
  constexpr int N = Term::dim;
  for (int k = 0; k < kSamples; ++k) {
    const Vec<N> x = rng.template vec<N>(x_lo, x_hi);
    const Vec<N> xd = rng.template vec<N>(S(-2), S(2));
    const S l = rng.uniform(S(0), S(3));
    const TermEval<N> a = term.evaluate(x, xd);
    const TermEval<N> b = term.evaluate(x, Vec<N>(l * xd));
    INFO("x = " << x.transpose() << ", xd = " << xd.transpose() << ", l = " << l);
    CHECK(test::close(b.pi, Vec<N>(l * l * a.pi), test::identity_tolerance()));
    CHECK(test::close(b.Mpi, Vec<N>(l * l * a.Mpi), test::identity_tolerance()));
    if (l > S(0)) {
      CHECK(test::close(b.M, a.M, test::identity_tolerance()));  // HD0 metric (sign of xd unchanged)
    }
    CHECK(test::close(b.f, Vec<N>(l * l * a.f), test::identity_tolerance()));
    CHECK(test::close(b.L, l * l * a.L, test::identity_tolerance()));
  }
}

/// pi_l = -d psi_1/dx and M_ungated pi_l = -d psi/dx (Lagrangian form).
template <typename Term>
void check_policy_is_potential_gradient(Term term, test::Random& rng, S x_lo, S x_hi) {
  constexpr int N = Term::dim;
  term.params.form = PolicyForm::lagrangian;
  for (int k = 0; k < kSamples / 4; ++k) {
    const Vec<N> x = rng.template vec<N>(x_lo, x_hi);
    const Vec<N> xd = -rng.template vec<N>(S(0.1), S(1));  // switch on
    const TermEval<N> e = term.evaluate(x, xd);
    const Vec<N> grad_psi1 = test::finite_difference_gradient<N>(
        [&](const Vec<N>& y) { return term.acceleration_potential(y); }, x);
    const Vec<N> grad_psi =
        test::finite_difference_gradient<N>([&](const Vec<N>& y) { return term.potential(y); }, x);
    INFO("x = " << x.transpose());
    CHECK(test::close(e.pi, Vec<N>(-grad_psi1), test::fd_tolerance()));
    CHECK(test::close(e.Mpi, Vec<N>(-grad_psi), S(10) * test::fd_tolerance()));
  }
}

}  // namespace

TEST_CASE("attractor metric and curvature term match finite differences of its energy") {
  test::Random rng(11);
  AttractorTerm<2> a2;
  check_spec_against_finite_differences(a2, rng, S(-2), S(2), S(-2), S(2), false);
  AttractorTerm<3> a3;
  a3.params.alpha_m = S(1.5);
  check_spec_against_finite_differences(a3, rng, S(-1), S(1), S(-2), S(2), false);
}

TEST_CASE("circle repulsion metric and curvature term match finite differences, both metrics, both pieces") {
  test::Random rng(12);
  CircleRepulsionTerm gated;
  check_spec_against_finite_differences(gated, rng, S(0.3), S(2), S(0.2), S(2), true);
  CircleRepulsionTerm position_only;
  position_only.params.velocity_gated = false;
  check_spec_against_finite_differences(position_only, rng, S(0.3), S(2), S(0.2), S(2), true);
}

TEST_CASE("joint limit metric and curvature term match finite differences, both pieces") {
  test::Random rng(13);
  JointLimitTerm gated;
  check_spec_against_finite_differences(gated, rng, S(0.2), S(2), S(0.2), S(2), true);
  JointLimitTerm ungated;
  ungated.params.velocity_gated = false;
  check_spec_against_finite_differences(ungated, rng, S(0.2), S(2), S(0.2), S(2), true);
}

TEST_CASE("default configuration and execution energy specs match finite differences") {
  test::Random rng(14);
  DefaultConfigTerm<3> dc;
  check_spec_against_finite_differences(dc, rng, S(-2), S(2), S(-2), S(2), false);
  ExecutionEnergy<3> ex = ExecutionEnergy<3>::for_desired_speed(S(2.5));
  ex.params.G = rng.spd<3>(S(0.5), S(2));
  check_spec_against_finite_differences(ex, rng, S(-2), S(2), S(-2), S(2), false);
}

TEST_CASE(
    "Lagrangian policies are the negative gradients of their acceleration potentials and forces of their "
    "potentials") {
  test::Random rng(15);
  check_policy_is_potential_gradient(AttractorTerm<2>{}, rng, S(-2), S(2));
  AttractorTerm<3> narrow;
  narrow.params.alpha_m = S(3);
  check_policy_is_potential_gradient(narrow, rng, S(-1), S(1));
  check_policy_is_potential_gradient(CircleRepulsionTerm{}, rng, S(0.5), S(2));
  check_policy_is_potential_gradient(JointLimitTerm{}, rng, S(0.2), S(1.5));
  JointLimitTerm logarithmic;  // the logarithmic barrier alone, and beside the paper's parts
  logarithmic.params.alpha_0 = S(0.1);
  check_policy_is_potential_gradient(logarithmic, rng, S(0.2), S(1.5));
  logarithmic.params.alpha_1 = S(0);
  logarithmic.params.alpha_2 = S(0);
  check_policy_is_potential_gradient(logarithmic, rng, S(0.2), S(1.5));
  check_policy_is_potential_gradient(DefaultConfigTerm<3>{}, rng, S(-2), S(2));
}

TEST_CASE("every geometric term is HD2: pi(x, l xd) = l^2 pi(x, xd), with an HD0 metric") {
  test::Random rng(16);
  AttractorTerm<2> attractor;
  attractor.params.form = PolicyForm::geometric;
  check_hd2(attractor, rng, S(-2), S(2));
  CircleRepulsionTerm repulsion;
  check_hd2(repulsion, rng, S(0.3), S(2));
  repulsion.params.velocity_gated = false;
  check_hd2(repulsion, rng, S(0.3), S(2));
  JointLimitTerm limit;
  check_hd2(limit, rng, S(0.05), S(2));
  limit.params.velocity_gated = false;
  check_hd2(limit, rng, S(0.05), S(2));
  limit.params.alpha_0 = S(0.1);
  check_hd2(limit, rng, S(0.05), S(2));
  DefaultConfigTerm<3> dc;
  check_hd2(dc, rng, S(-2), S(2));
  dc.params.path_damping = S(4);  // -b |xd| xd is HD2 as well
  check_hd2(dc, rng, S(-2), S(2));
}

TEST_CASE(
    "the default configuration's path damping adds -b |xd| xd to the geometry and nothing to the energy") {
  test::Random rng(19);
  for (int k = 0; k < 50; ++k) {
    const Vec<3> x = rng.vec<3>(S(-2), S(2)), xd = rng.vec<3>(S(-2), S(2));
    DefaultConfigTerm<3> plain, damped;
    damped.params.path_damping = S(3);
    const TermEval<3> a = plain.evaluate(x, xd), b = damped.evaluate(x, xd);
    CHECK(test::close(b.pi, Vec<3>(a.pi - S(3) * xd.norm() * xd), test::identity_tolerance()));
    CHECK(test::close(b.Mpi, Vec<3>(plain.params.lambda_dc * b.pi), test::identity_tolerance()));
    CHECK(b.M == a.M);
    CHECK(b.f == a.f);
    CHECK(b.L == a.L);
    // Lagrangian form: no damping (the paper's pi_l is position-only).
    damped.params.form = plain.params.form = PolicyForm::lagrangian;
    CHECK(damped.evaluate(x, xd).pi == plain.evaluate(x, xd).pi);
  }
}

TEST_CASE("Lagrangian forms are not HD2 (the HD2 check can fail)") {
  test::Random rng(17);
  DefaultConfigTerm<2> dc;
  dc.params.form = PolicyForm::lagrangian;
  const Vec<2> x(S(0.7), S(-0.3)), xd(S(0.5), S(0.2));
  const TermEval<2> a = dc.evaluate(x, xd), b = dc.evaluate(x, Vec<2>(S(2) * xd));
  CHECK_FALSE(test::close(b.pi, Vec<2>(S(4) * a.pi), S(0.1)));
  CHECK(test::close(b.pi, a.pi, test::identity_tolerance()));
}

TEST_CASE("geometric form is |xd|^2 times the Lagrangian form for every term") {
  test::Random rng(18);
  for (int k = 0; k < 50; ++k) {
    const Vec<2> x = rng.vec<2>(S(-2), S(2)), xd = rng.vec<2>(S(-2), S(2));
    AttractorTerm<2> g, l;
    g.params.form = PolicyForm::geometric;
    CHECK(test::close(g.evaluate(x, xd).pi, Vec<2>(xd.squaredNorm() * l.evaluate(x, xd).pi),
                      test::identity_tolerance()));
    const Vec<1> d(rng.uniform(S(0.2), S(2))), dd(rng.uniform(S(-2), S(2)));
    JointLimitTerm jg, jl;
    jl.params.form = PolicyForm::lagrangian;
    CHECK(test::close(jg.evaluate(d, dd).pi, Vec<1>(dd(0) * dd(0) * jl.evaluate(d, dd).pi),
                      test::identity_tolerance()));
  }
}

TEST_CASE("attractor gradient guard: at |x| = 0 the policy is exactly zero and near it -k alpha x") {
  AttractorTerm<2> a;
  const TermEval<2> at_min = a.evaluate(Vec<2>::Zero(), Vec<2>(S(1), S(0)));
  CHECK(at_min.status == Status::ok);
  CHECK(at_min.pi.isZero(0));
  CHECK(loom::all_finite(at_min.f));
  for (S r : {S(1e-30), S(1e-12), S(1e-6), S(1e-3)}) {
    const Vec<2> x(r, -r);
    const TermEval<2> e = a.evaluate(x, Vec<2>::Zero());
    CHECK(loom::all_finite(e.pi));
    const Vec<2> limit = -a.params.k * a.params.alpha_psi * x;
    CHECK(test::close(Vec<2>(e.pi / r), Vec<2>(limit / r), S(1e-4) + S(10) * test::identity_tolerance()));
  }
  // Continuity across the switch from the series to tanh(ar)/r.
  const S a_psi = a.params.alpha_psi;
  const S r_switch = std::sqrt(std::sqrt(std::numeric_limits<S>::epsilon())) / a_psi;
  const S below = tanh_over_r(a_psi, r_switch * (S(1) - S(1e-3)));
  const S above = tanh_over_r(a_psi, r_switch * (S(1) + S(1e-3)));
  CHECK(std::fabs(below - above) <= S(1e-4) * a_psi);
}

TEST_CASE("terms report non-finite input and return finite zeros") {
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  const TermEval<2> a = AttractorTerm<2>{}.evaluate(Vec<2>(nan, S(0)), Vec<2>::Zero());
  CHECK(a.status == Status::non_finite_input);
  CHECK(a.pi.isZero(0));
  CHECK(a.M.isZero(0));
  const TermEval<1> c = CircleRepulsionTerm{}.evaluate(Vec<1>(S(1)), Vec<1>(inf));
  CHECK(c.status == Status::non_finite_input);
  CHECK(c.f.isZero(0));
  CHECK(JointLimitTerm{}.evaluate(Vec<1>(nan), Vec<1>(S(1))).status == Status::non_finite_input);
  CHECK(DefaultConfigTerm<3>{}.evaluate(Vec<3>(S(0), inf, S(0)), Vec<3>::Zero()).status ==
        Status::non_finite_input);
  CHECK(ExecutionEnergy<2>{}.evaluate(Vec<2>::Zero(), Vec<2>(nan, nan)).status == Status::non_finite_input);
}

TEST_CASE("barrier terms reject positions on or beyond their boundary") {
  for (S x : {S(0), S(-0.1)}) {
    const TermEval<1> c = CircleRepulsionTerm{}.evaluate(Vec<1>(x), Vec<1>(S(-1)));
    CHECK(c.status == Status::out_of_range);
    CHECK(c.M.isZero(0));
    const TermEval<1> l = JointLimitTerm{}.evaluate(Vec<1>(x), Vec<1>(S(-1)));
    CHECK(l.status == Status::out_of_range);
    CHECK(l.Mpi.isZero(0));
  }
  // Close to the boundary the outputs are huge but finite, or flagged.
  const TermEval<1> near = CircleRepulsionTerm{}.evaluate(Vec<1>(S(1e-3)), Vec<1>(S(-1)));
  CHECK((near.status == Status::ok || near.status == Status::non_finite_output));
  CHECK(loom::all_finite(near.pi));
  CHECK(loom::all_finite(near.Mpi));
}

TEST_CASE("at zero velocity geometric policies vanish and gated metrics are off") {
  CircleRepulsionTerm rep;
  const TermEval<1> r = rep.evaluate(Vec<1>(S(0.5)), Vec<1>(S(0)));
  CHECK(r.status == Status::ok);
  CHECK(r.M(0, 0) == S(0));  // s(0) = 0: the "off" piece at xd = 0
  CHECK(r.pi(0) == S(0));
  JointLimitTerm lim;
  lim.params.velocity_gated = false;
  const TermEval<1> l = lim.evaluate(Vec<1>(S(0.5)), Vec<1>(S(0)));
  CHECK(l.M(0, 0) > S(0));
  CHECK(l.pi(0) == S(0));
  CHECK(l.f(0) == S(0));
  AttractorTerm<3> att;
  att.params.form = PolicyForm::geometric;
  const TermEval<3> a = att.evaluate(Vec<3>(S(1), S(2), S(3)), Vec<3>::Zero());
  CHECK(a.pi.isZero(0));
  CHECK(a.L == S(0));
}

TEST_CASE("term roles follow the policy form") {
  AttractorTerm<2> a;
  CHECK(a.role() == TermRole::forcing);
  a.params.as_forcing_term = false;
  CHECK(a.role() == TermRole::lagrangian);
  a.params.form = PolicyForm::geometric;
  CHECK(a.role() == TermRole::geometric);
  CircleRepulsionTerm c;
  CHECK(c.role() == TermRole::geometric);
  c.params.form = PolicyForm::lagrangian;
  CHECK(c.role() == TermRole::lagrangian);
  CHECK(ExecutionEnergy<2>{}.role() == TermRole::execution);
}

namespace {
/// adds_nothing(x, xd) holds exactly where evaluate() gives L, M, f and M pi zero with status ok
/// (a velocity-gated geometric barrier moving away), and accumulate() then leaves the channels as
/// they were; it never holds for a barrier that contributes.
template <typename Term>
void check_adds_nothing(Term term, test::Random& rng) {
  int nothing = 0, something = 0;
  for (const bool gated : {true, false}) {
    for (const PolicyForm form : {PolicyForm::geometric, PolicyForm::lagrangian}) {
      term.params.velocity_gated = gated;
      term.params.form = form;
      for (int k = 0; k < kSamples; ++k) {
        const Vec<1> x(rng.uniform(S(0.01), S(2)));
        const Vec<1> xd(k % 5 == 0 ? S(0) : rng.uniform(S(-3), S(3)));
        const TermEval<1> e = term.evaluate(x, xd);
        const bool zero =
            e.status == Status::ok && e.L == S(0) && e.M(0, 0) == S(0) && e.f(0) == S(0) && e.Mpi(0) == S(0);
        const bool skipped = term.adds_nothing(x, xd);
        CHECK(skipped == (gated && form == PolicyForm::geometric && xd(0) >= S(0)));
        if (skipped) CHECK(zero);
        (skipped ? nothing : something)++;
        RootChannels<3> ch;
        ch.reset();
        CoordinateTaskState<3> s;
        s.x = x;
        s.xd = xd;
        s.index = 1;
        CHECK(accumulate(ch, s, term) == Status::ok);
        const bool untouched = ch.energy.M.isZero(S(0)) && ch.energy.f.isZero(S(0)) &&
                               ch.geometry.Mpi.isZero(S(0)) && ch.forcing.Mpi.isZero(S(0)) &&
                               ch.fabric_energy == S(0);
        if (skipped) CHECK(untouched);
      }
    }
  }
  CHECK(nothing > 0);
  CHECK(something > 0);
  // Outside the domain (on the boundary, non-finite) it never holds: evaluate() reports those.
  const S nan = std::numeric_limits<S>::quiet_NaN();
  term.params.velocity_gated = true;
  term.params.form = PolicyForm::geometric;
  CHECK_FALSE(term.adds_nothing(Vec<1>(S(0)), Vec<1>(S(1))));
  CHECK_FALSE(term.adds_nothing(Vec<1>(nan), Vec<1>(S(1))));
  CHECK_FALSE(term.adds_nothing(Vec<1>(S(0.5)), Vec<1>(nan)));
}
}  // namespace

TEST_CASE("a barrier adds nothing exactly where it says so, and accumulate() then leaves the channels") {
  test::Random rng(21);
  check_adds_nothing(CircleRepulsionTerm{}, rng);
  check_adds_nothing(JointLimitTerm{}, rng);
}
