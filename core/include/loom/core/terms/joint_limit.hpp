#pragma once
// Joint (coordinate) limit avoidance (paper, "Limit Avoidance"), in the 1-D
// task space x = distance to one limit, q_max - q_j or q_j - q_min
// (CoordinateLimitMap in maps.hpp):
//   metric      G_l(x, xd) = s(xd) lambda / x     (s = 1 iff xd < 0; or lambda/x ungated)
//   potential   psi_1l(x) = alpha_1 / x^2 + alpha_2 log(exp(-alpha_3 (x - alpha_4)) + 1)
//                                                                      (eq. limit_potential)
//                           - alpha_0 log x
//   policy      pi_l = -d psi_1l/dx = alpha_0/x + 2 alpha_1/x^3 + alpha_2 alpha_3 sigma(-alpha_3 (x - alpha_4))
//               pi_g = xd^2 pi_l
// (sigma the logistic function). The logarithmic part (alpha_0, zero by
// default) is not the paper's: its geometry xdd = alpha_0 xd^2 / x is the limit
// geometry of tud-amr/fabrics, for side-by-side comparisons (robots/panda
// comparison_fabric.hpp). Energy L_e = 1/2 G_l xd^2: M_e = G_l,
// f_e = 1/2 dG_l/dx xd^2 = -lambda xd^2 / (2 x^2) (times s(xd) when gated; the
// piecewise definition is in term.hpp).
// Forcing potential (ungated metric): -dpsi_l/dx = (lambda/x) pi_l, so
//   psi_l(x) = lambda alpha_0 / x + 2 lambda alpha_1 / (3 x^3)
//              + lambda alpha_2 alpha_3 int_x^inf sigma(-alpha_3 (s - alpha_4))/s ds
// (the integral by quadrature in log s; alpha_3 > 0 required).
// Guard: x <= 0 (at or beyond the limit) is outside the domain: Status::out_of_range.
#include <cmath>

#include "loom/core/numeric.hpp"
#include "loom/core/terms/term.hpp"

namespace loom {

struct JointLimitTerm {
  static constexpr int dim = 1;
  struct Params {
    Scalar lambda = Scalar(0.25);  ///< metric gain [1/rad]
    Scalar alpha_1 = Scalar(0.4);  ///< barrier gain of the 1/x^2 part
    Scalar alpha_2 = Scalar(0.2);  ///< gain of the SmoothReLU part
    Scalar alpha_3 = Scalar(20);   ///< sharpness of the SmoothReLU [1/rad], > 0
    Scalar alpha_4 = Scalar(0);    ///< offset of the SmoothReLU [rad]
    bool velocity_gated = true;
    PolicyForm form = PolicyForm::geometric;
    Scalar alpha_0 = Scalar(0);  ///< gain of the logarithmic part -alpha_0 log x
  };
  Params params{};

  TermRole role() const {
    return params.form == PolicyForm::geometric ? TermRole::geometric : TermRole::lagrangian;
  }

  Scalar gate(Scalar xd) const { return params.velocity_gated ? velocity_switch(xd) : Scalar(1); }

  Scalar energy(const Vec<1>& x, const Vec<1>& xd) const {
    return Scalar(0.5) * gate(xd(0)) * params.lambda / x(0) * xd(0) * xd(0);
  }
  Scalar acceleration_potential(const Vec<1>& x) const {
    return params.alpha_1 / (x(0) * x(0)) + params.alpha_2 * softplus(-params.alpha_3 * (x(0) - params.alpha_4)) -
           params.alpha_0 * std::log(x(0));
  }
  Scalar potential(const Vec<1>& x) const {
    const Scalar x0 = x(0);
    const Scalar barrier = Scalar(2) * params.lambda * params.alpha_1 / (Scalar(3) * x0 * x0 * x0);
    // int_x^inf sigma(-a3 (s - a4)) / s ds with s = e^u; the logistic tail is
    // below exp(-40) past max(x, a4) + 40/a3.
    const Scalar upper = std::fmax(x0, params.alpha_4) + Scalar(40) / params.alpha_3;
    auto integrand = [&](Scalar u) { return logistic(-params.alpha_3 * (std::exp(u) - params.alpha_4)); };
    const Scalar tail = integrate_gauss_legendre(integrand, std::log(x0), std::log(upper), 64);
    return params.lambda * params.alpha_0 / x0 + barrier + params.lambda * params.alpha_2 * params.alpha_3 * tail;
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
    // The logistic and logarithmic parts are exactly zero when their gain is: skipped then.
    Scalar pi_l = Scalar(2) * params.alpha_1 * (inv_x * inv_x * inv_x);
    if (params.alpha_2 != Scalar(0))
      pi_l += params.alpha_2 * params.alpha_3 * logistic(-params.alpha_3 * (x - params.alpha_4));
    if (params.alpha_0 != Scalar(0)) pi_l += params.alpha_0 * inv_x;
    if (barrier_gated_off(params.velocity_gated, params.form, xd)) {
      e.pi(0) = xd2 * pi_l;
      return e;
    }
    const Scalar s = gate(xd);
    const Scalar metric = params.lambda * inv_x;
    e.L = Scalar(0.5) * s * metric * xd2;
    e.M(0, 0) = s * metric;
    e.f(0) = Scalar(-0.5) * s * metric * inv_x * xd2;  // -s lambda xd^2 / (2 x^2)
    finish_barrier(e, metric, xd, pi_l, params.form);
    return e;
  }
};

}  // namespace loom
