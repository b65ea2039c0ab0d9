#pragma once
// End-effector / point attraction (paper, "End-effector Attraction" and
// appendix "Point Attraction"):
//   metric      G_psi(x) = (m_high - m_low) exp(-(alpha_m |x|)^2) I + m_low I   (eq. potential_priority)
//   potential   psi_1(x) = k (|x| + log(1 + exp(-2 alpha_psi |x|)) / alpha_psi) (eq. attractor_potential)
//   policy      pi_l = -d psi_1/dx = -k tanh(alpha_psi |x|) x/|x|             (forcing term, default)
//               pi_g = |xd|^2 pi_l                      (geometric "straight line" attractor,
//                                                        paper "First Layer": xdd = -|xd|^2 dpsi_1/dx)
// Energy: L_e = 1/2 xd' G_psi(x) xd (a Riemannian energy, paper "Acceleration-based
// Potentials"), so M_e = G_psi(x) and, with G_psi = g(x) I,
//   f_e = (grad g . xd) xd - 1/2 |xd|^2 grad g.
// Task map: x = q - q_d (OffsetMap in maps.hpp).
// Guard: the gradient of |x| is 0/0 at the minimum x = 0; tanh(alpha |x|)/|x|
// is evaluated by its series there (tanh_over_r), so pi_l -> -k alpha_psi x.
#include <cmath>

#include "loom/core/numeric.hpp"
#include "loom/core/terms/term.hpp"

namespace loom {

template <int N>
struct AttractorTerm {
  static constexpr int dim = N;
  static constexpr bool isotropic_metric = true;  ///< M = g I (see has_isotropic_metric)
  struct Params {
    Scalar m_high = Scalar(2);      ///< upper isotropic mass m-bar (paper particle value)
    Scalar m_low = Scalar(0.2);     ///< lower isotropic mass m-underline
    Scalar alpha_m = Scalar(0.75);  ///< width of the metric's radial basis function [1/m]
    Scalar k = Scalar(10);          ///< gradient strength of psi_1 [m/s^2]
    Scalar alpha_psi = Scalar(10);  ///< transition rate of d psi_1/dx from k to 0 [1/m]
    PolicyForm form = PolicyForm::lagrangian;
    /// Only for form == lagrangian: true makes it the fabric's forcing term
    /// (energy + forcing channels); false makes it a Lagrangian term (also its
    /// own Euler-Lagrange motion in the geometry channel), as in a Lagrangian fabric.
    bool as_forcing_term = true;
  };
  Params params{};

  TermRole role() const {
    if (params.form == PolicyForm::geometric) return TermRole::geometric;
    return params.as_forcing_term ? TermRole::forcing : TermRole::lagrangian;
  }

  /// g(x): the isotropic metric scale, and its gradient.
  Scalar metric_scale(const Vec<N>& x, Vec<N>* gradient) const {
    const Scalar a2 = params.alpha_m * params.alpha_m;
    const Scalar bump = (params.m_high - params.m_low) * std::exp(-a2 * x.squaredNorm());
    if (gradient) *gradient = (Scalar(-2) * a2 * bump) * x;
    return bump + params.m_low;
  }

  Scalar energy(const Vec<N>& x, const Vec<N>& xd) const {
    return Scalar(0.5) * metric_scale(x, nullptr) * xd.squaredNorm();
  }

  /// psi_1 of eq. attractor_potential.
  Scalar acceleration_potential(const Vec<N>& x) const {
    const Scalar r = x.norm();
    return params.k * (r + softplus(Scalar(-2) * params.alpha_psi * r) / params.alpha_psi);
  }

  /// The forcing potential psi with -dpsi/dx = G_psi(x) pi_l (radial, so it
  /// exists): psi(r) = int_0^r g(s) k tanh(alpha_psi s) ds, zero at the
  /// minimum. The m_low part is m_low (psi_1(r) - psi_1(0)) in closed form; the
  /// Gaussian part has none and is integrated by fixed quadrature up to
  /// 6/alpha_m (beyond, exp(-36) is below rounding). For tests and analysis.
  Scalar potential(const Vec<N>& x) const {
    const Scalar r = x.norm();
    const Scalar psi1_0 = params.k * std::log(Scalar(2)) / params.alpha_psi;
    Scalar psi = params.m_low * (acceleration_potential(x) - psi1_0);
    const Scalar a2 = params.alpha_m * params.alpha_m;
    const Scalar upper = params.alpha_m > Scalar(0) ? std::fmin(r, Scalar(6) / params.alpha_m) : r;
    if (upper > Scalar(0)) {
      auto integrand = [&](Scalar s) { return std::exp(-a2 * s * s) * std::tanh(params.alpha_psi * s); };
      psi += (params.m_high - params.m_low) * params.k *
             integrate_gauss_legendre(integrand, Scalar(0), upper, 64);
    }
    return psi;
  }

  TermEval<N> evaluate(const Vec<N>& x, const Vec<N>& xd) const {
    TermEval<N> e;
    if (!all_finite(x) || !all_finite(xd)) {
      e.status = Status::non_finite_input;
      return e;
    }
    Vec<N> grad_g;
    const Scalar g = metric_scale(x, &grad_g);
    const Scalar speed2 = xd.squaredNorm();
    e.L = Scalar(0.5) * g * speed2;
    e.M = g * Mat<N, N>::Identity();
    e.f = grad_g.dot(xd) * xd - Scalar(0.5) * speed2 * grad_g;
    const Vec<N> pi_l = -params.k * tanh_over_r(params.alpha_psi, x.norm()) * x;
    e.pi = params.form == PolicyForm::geometric ? Vec<N>(speed2 * pi_l) : pi_l;
    e.Mpi = g * e.pi;
    if (!all_finite(e.M) || !all_finite(e.f) || !all_finite(e.Mpi)) {
      e = TermEval<N>{};
      e.status = Status::non_finite_output;
    }
    return e;
  }
};

}  // namespace loom
