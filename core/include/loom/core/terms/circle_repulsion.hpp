#pragma once
// Circular / spherical obstacle repulsion (paper, "Circular Object Repulsion"
// and appendix of the same name), in the 1-D task space
//   x = |q - q_o| / r - 1            (CircleDistanceMap in maps.hpp)
// with either metric
//   G_b(x)       = k_b / x^2                   (position only)
//   G_b(x, xd)   = s(xd) k_b / x^2             (velocity gated, s = 1 iff xd < 0)
// and the acceleration potential psi_1b(x) = alpha_b / (2 x^8), so
//   pi_l = -d psi_1b/dx = 4 alpha_b / x^9,    pi_g = xd^2 pi_l.
// Energy L_e = 1/2 G_b xd^2: M_e = G_b, f_e = 1/2 dG_b/dx xd^2 = -k_b xd^2 / x^3
// (times s(xd) when gated; the piecewise definition is in term.hpp).
// The forcing potential (position-only metric): -dpsi_b/dx = (k_b/x^2) pi_l
// gives psi_b = 0.4 k_b alpha_b / x^10. In Lagrangian form with the gated
// metric the force stays on when the metric switches off (TermEval::Mpi), as
// the paper's Lagrangian L = G_b(x, xd) xd^2 - psi_b(x) has it.
// Guard: x <= 0 (on or inside the obstacle) is outside the term's domain:
// Status::out_of_range and no contribution.
#include <cmath>

#include "loom/core/numeric.hpp"
#include "loom/core/terms/term.hpp"

namespace loom {

struct CircleRepulsionTerm {
  static constexpr int dim = 1;
  struct Params {
    Scalar k_b = Scalar(20);     ///< barrier gain of the metric (paper particle value)
    Scalar alpha_b = Scalar(1);  ///< barrier gain of the potential
    bool velocity_gated = true;  ///< G_b(x, xd) = s(xd) k_b/x^2 instead of k_b/x^2
    PolicyForm form = PolicyForm::geometric;
  };
  Params params{};

  TermRole role() const {
    return params.form == PolicyForm::geometric ? TermRole::geometric : TermRole::lagrangian;
  }

  Scalar gate(Scalar xd) const { return params.velocity_gated ? velocity_switch(xd) : Scalar(1); }

  Scalar energy(const Vec<1>& x, const Vec<1>& xd) const {
    return Scalar(0.5) * gate(xd(0)) * params.k_b / (x(0) * x(0)) * xd(0) * xd(0);
  }
  Scalar acceleration_potential(const Vec<1>& x) const {
    return params.alpha_b / (Scalar(2) * int_power<8>(x(0)));
  }
  Scalar potential(const Vec<1>& x) const {
    return Scalar(0.4) * params.k_b * params.alpha_b / int_power<10>(x(0));
  }

  /// evaluate(x, xd) would add exactly nothing (barrier_adds_nothing): accumulate() skips it.
  bool adds_nothing(const Vec<1>& x, const Vec<1>& xd) const {
    return barrier_adds_nothing(params.velocity_gated, params.form, x(0), xd(0));
  }

  LOOM_INLINE TermEval<1> evaluate(const Vec<1>& x_in, const Vec<1>& xd_in) const {
    TermEval<1> e;
    const Scalar x = x_in(0), xd = xd_in(0);
    if (!barrier_in_domain(x, xd, e)) return e;
    const Scalar inv_x = Scalar(1) / x;
    const Scalar xd2 = xd * xd;
    const Scalar pi_l = Scalar(4) * params.alpha_b * int_power<9>(inv_x);
    if (barrier_gated_off(params.velocity_gated, params.form, xd)) {
      e.pi(0) = xd2 * pi_l;
      return e;
    }
    const Scalar s = gate(xd);
    const Scalar metric = params.k_b * (inv_x * inv_x);
    e.L = Scalar(0.5) * s * metric * xd2;
    e.M(0, 0) = s * metric;
    e.f(0) = -s * metric * inv_x * xd2;  // -s k_b xd^2 / x^3
    finish_barrier(e, metric, xd, pi_l, params.form);
    return e;
  }
};

}  // namespace loom
