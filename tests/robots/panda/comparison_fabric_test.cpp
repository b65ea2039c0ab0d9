// The comparison fabric (robots/panda comparison_fabric.hpp) against its own
// recorded outputs: the parts it is built from may be rewritten for speed, but
// only as exact transformations of the maths, so every recorded evaluation
// must come out the same to 1e-12 (relative to 1 + |value|) in double, from
// the fast path and from the general parts alike. The float build states how
// far single precision lies from the same record. And the fast path against
// the general parts on seeded random inputs, including the edges the record
// has none of (joints at rest, goals reached, limits reached, zero velocity,
// NaN): the same status always, the same results to 1e-12.
#include "loom/robots/panda/comparison_fabric.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <utility>

#include "comparison_fabric_reference.hpp"
#include "random_configs.hpp"

using namespace loom;
using namespace loom::panda;

namespace {
constexpr bool is_float = sizeof(Scalar) == sizeof(float);

ComparisonFabricInput input_of(const test::ComparisonReferenceRecord& r) {
  ComparisonFabricInput in;
  for (int j = 0; j < dof; ++j) in.q(j) = Scalar(r.q[j]), in.qd(j) = Scalar(r.qd[j]);
  for (int i = 0; i < 3; ++i) in.g0(i) = Scalar(r.g0[i]), in.g1(i) = Scalar(r.g1[i]);
  in.w0 = Scalar(r.w0);
  in.w1 = Scalar(r.w1);
  return in;
}

double scaled(double value, double reference) {
  return std::fabs(value - reference) / (1.0 + std::fabs(reference));
}

Status evaluate(const ComparisonFabricModel& model, ComparisonFabricData& data,
                const ComparisonFabricInput& in) {
  return evaluate_comparison_fabric(model, data, in);
}
Status evaluate(const ComparisonFabricModel& model, ComparisonFabricPartsData& data,
                const ComparisonFabricInput& in) {
  return evaluate_comparison_fabric_by_parts(model, data, in);
}
}  // namespace

TEST_CASE_TEMPLATE("the comparison fabric reproduces its recorded evaluations", Data, ComparisonFabricData,
                   ComparisonFabricPartsData) {
  const ComparisonFabricModel model{};
  static Data data;
  double worst_qdd = 0, worst_scalar = 0;
  for (const auto& r : test::comparison_reference) {
    REQUIRE(evaluate(model, data, input_of(r)) == Status::ok);
    for (int j = 0; j < dof; ++j)
      worst_qdd = std::fmax(worst_qdd, scaled(double(data.solve.qdd(j)), r.qdd[j]));
    const auto& s = data.solve;
    for (const auto& [value, reference] :
         {std::pair{s.alpha_ex0, r.alpha_ex0}, std::pair{s.alpha_ex_psi, r.alpha_ex_psi},
          std::pair{s.alpha_Le, r.alpha_Le}, std::pair{s.eta, r.eta}, std::pair{s.s_beta, r.s_beta},
          std::pair{s.beta_reg, r.beta_reg}})
      worst_scalar = std::fmax(worst_scalar, scaled(double(value), reference));
  }
  MESSAGE("worst scaled difference: qdd " << worst_qdd << ", root-solve scalars " << worst_scalar);
  // Double: exact transformations only. Float: single precision's distance from the double record.
  const double tolerance = is_float ? 2e-3 : 1e-12;
  CHECK(worst_qdd <= tolerance);
  CHECK(worst_scalar <= tolerance);
}

TEST_CASE_TEMPLATE(
    "the comparison fabric at rest with zero weights does not move, and refuses non-finite input", Data,
    ComparisonFabricData, ComparisonFabricPartsData) {
  const ComparisonFabricModel model{};
  static Data data;
  ComparisonFabricInput in = input_of(test::comparison_reference[0]);
  in.qd.setZero();
  in.w0 = in.w1 = Scalar(0);
  CHECK(is_usable(evaluate(model, data, in)));
  CHECK(data.solve.qdd.isZero(Scalar(0)));
  in.w0 = Scalar(1);  // attractor 0 on: the arm accelerates
  CHECK(is_usable(evaluate(model, data, in)));
  CHECK(data.solve.qdd.norm() > Scalar(0.1));
  in.g1(2) = std::numeric_limits<Scalar>::quiet_NaN();
  CHECK(evaluate(model, data, in) == Status::non_finite_input);
  CHECK(data.solve.qdd.isZero(Scalar(0)));
  in = input_of(test::comparison_reference[0]);
  in.qd(3) = std::numeric_limits<Scalar>::infinity();
  CHECK(evaluate(model, data, in) == Status::non_finite_input);
  CHECK(data.solve.qdd.isZero(Scalar(0)));
}

TEST_CASE("the fast comparison fabric equals its assembly from the general parts on random inputs") {
  const ComparisonFabricModel model{};
  static ComparisonFabricData fast;
  static ComparisonFabricPartsData parts;
  test::PandaConfigSampler rng(7);  // not the record's seed
  constexpr int count = 1500;
  int ok = 0, zero_velocity = 0, out_of_range = 0, non_finite = 0, limits_on = 0, goals_reached = 0;
  double worst_qdd = 0, worst_scalar = 0;
  for (int k = 0; k < count; ++k) {
    ComparisonFabricInput in;
    const double edge = rng.unit();
    for (int j = 0; j < dof; ++j) {
      const double lo = PandaModel::q_min_rad[j], hi = PandaModel::q_max_rad[j];
      // Mostly inside; some joints close to a limit (strong barrier terms), a few past one.
      const double u = rng.unit();
      const double near = 1e-6 + 1e-4 * rng.unit();  // 6e-6 to 6e-4 rad from the limit
      const double t = u < 0.1 ? near : u < 0.2 ? 1 - near : rng.unit();
      in.q(j) = Scalar(edge < 0.03 && j == 3 ? hi + 0.01 : lo + (hi - lo) * t);
      const double speed = PandaModel::qd_max_rad_s[j] * (2 * rng.unit() - 1);
      in.qd(j) = Scalar(rng.unit() < 0.15 || (edge > 0.03 && edge < 0.06) ? 0.0 : speed);  // joints at rest
    }
    in.g0 = Vec<3>(Scalar(0.2 + 0.5 * rng.unit()), Scalar(-0.5 + rng.unit()), Scalar(0.1 + 0.7 * rng.unit()));
    const Vec<3> dir(Scalar(2 * rng.unit() - 1), Scalar(2 * rng.unit() - 1), Scalar(2 * rng.unit() - 1));
    in.g1 = Scalar(0.2 * rng.unit()) * dir;
    in.w0 = Scalar(rng.unit() < 0.1 ? 0.0 : 3 * rng.unit());
    in.w1 = Scalar(rng.unit() < 0.1 ? 0.0 : 3 * rng.unit());
    if (edge > 0.06 && edge < 0.12) {  // goals reached, or nearly (the attractors' series branch)
      (void)evaluate_comparison_fabric_by_parts(model, parts, in);
      const auto& kin = parts.kinematics;
      const Vec<3> flange = kin.position_m[frame_index(Frame::flange)];
      const Vec<3> offset = flange - kin.position_m[frame_index(Frame::link7)];
      const Scalar nudge = edge < 0.09 ? Scalar(0) : Scalar(1e-9);
      in.g0 = flange + Vec<3>::Constant(nudge);
      in.g1 = offset - Vec<3>::Constant(nudge);
      ++goals_reached;
    }
    if (edge > 0.12 && edge < 0.14) in.g1(1) = std::numeric_limits<Scalar>::quiet_NaN();
    if (edge > 0.14 && edge < 0.16) in.qd(5) = std::numeric_limits<Scalar>::infinity();
    const Status s_fast = evaluate_comparison_fabric(model, fast, in);
    const Status s_parts = evaluate_comparison_fabric_by_parts(model, parts, in);
    REQUIRE(s_fast == s_parts);
    ok += s_fast == Status::ok;
    zero_velocity += s_fast == Status::zero_velocity;
    out_of_range += s_fast == Status::out_of_range;
    non_finite += s_fast == Status::non_finite_input;
    for (int j = 0; j < dof; ++j) limits_on += fast.metric(j, j) > Scalar(10);
    // qdd against the size of the whole vector: rounding in the solve is relative to it, and a joint
    // at rest with no pull (the flange on joint 7's axis) has qdd_j = 0 up to that rounding.
    const double size = 1 + double(parts.solve.qdd.cwiseAbs().maxCoeff());
    for (int j = 0; j < dof; ++j)
      worst_qdd = std::fmax(worst_qdd, std::fabs(double(fast.solve.qdd(j) - parts.solve.qdd(j))) / size);
    const auto& a = fast.solve;
    const auto& b = parts.solve;
    for (const auto& [value, reference] :
         {std::pair{a.alpha_ex0, b.alpha_ex0}, std::pair{a.alpha_ex_psi, b.alpha_ex_psi},
          std::pair{a.alpha_ex_eta, b.alpha_ex_eta}, std::pair{a.alpha_Le, b.alpha_Le},
          std::pair{a.eta, b.eta}, std::pair{a.s_beta, b.s_beta}, std::pair{a.beta_reg, b.beta_reg},
          std::pair{a.alpha_boost, b.alpha_boost}, std::pair{a.alpha_reg, b.alpha_reg}})
      worst_scalar = std::fmax(worst_scalar, scaled(double(value), double(reference)));
  }
  MESSAGE("statuses: " << ok << " ok, " << zero_velocity << " zero velocity, " << out_of_range
                       << " out of range, " << non_finite << " non-finite; " << goals_reached
                       << " with goals reached; worst scaled difference: qdd " << worst_qdd
                       << " (of 1 + max |qdd_j|)"
                       << ", root-solve scalars " << worst_scalar);
  // Every kind of input occurs, so the comparison covers it.
  CHECK(ok > count / 2);
  CHECK(zero_velocity > 0);
  CHECK(out_of_range > 0);
  CHECK(non_finite > 0);
  CHECK(limits_on > 100);
  // The same maths in another order of rounding: double within 1e-12, float within 1e-4 (4.6e-6 measured).
  const double tolerance = is_float ? 1e-4 : 1e-12;
  CHECK(worst_qdd <= tolerance);
  CHECK(worst_scalar <= tolerance);
}
