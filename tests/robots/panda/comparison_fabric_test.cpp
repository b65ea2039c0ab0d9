// The comparison fabric (robots/panda comparison_fabric.hpp) against its own
// recorded outputs: the parts it is built from may be rewritten for speed, but
// only as exact transformations of the maths, so every recorded evaluation
// must come out the same to 1e-12 (relative to 1 + |value|) in double. The
// float build states how far single precision lies from the same record.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "comparison_fabric_reference.hpp"
#include "loom/robots/panda/comparison_fabric.hpp"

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
}  // namespace

TEST_CASE("the comparison fabric reproduces its recorded evaluations") {
  const ComparisonFabricModel model{};
  static ComparisonFabricData data;
  double worst_qdd = 0, worst_scalar = 0;
  for (const auto& r : test::comparison_reference) {
    REQUIRE(evaluate_comparison_fabric(model, data, input_of(r)) == Status::ok);
    for (int j = 0; j < dof; ++j) worst_qdd = std::fmax(worst_qdd, scaled(double(data.solve.qdd(j)), r.qdd[j]));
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

TEST_CASE("the comparison fabric at rest with zero weights does not move, and refuses non-finite input") {
  const ComparisonFabricModel model{};
  static ComparisonFabricData data;
  ComparisonFabricInput in = input_of(test::comparison_reference[0]);
  in.qd.setZero();
  in.w0 = in.w1 = Scalar(0);
  CHECK(is_usable(evaluate_comparison_fabric(model, data, in)));
  CHECK(data.solve.qdd.isZero(Scalar(0)));
  in.w0 = Scalar(1);  // attractor 0 on: the arm accelerates
  CHECK(is_usable(evaluate_comparison_fabric(model, data, in)));
  CHECK(data.solve.qdd.norm() > Scalar(0.1));
  in.g1(2) = std::numeric_limits<Scalar>::quiet_NaN();
  CHECK(evaluate_comparison_fabric(model, data, in) == Status::non_finite_input);
  CHECK(data.solve.qdd.isZero(Scalar(0)));
  in = input_of(test::comparison_reference[0]);
  in.qd(3) = std::numeric_limits<Scalar>::infinity();
  CHECK(evaluate_comparison_fabric(model, data, in) == Status::non_finite_input);
  CHECK(data.solve.qdd.isZero(Scalar(0)));
}
