#pragma once
// Default configuration (paper, "Default Configuration"): task map
// x = q - q_0 (OffsetMap in maps.hpp), metric G_dc = lambda_dc I, and the
// attractor potential psi_1 of eq. attractor_potential:
//   pi_l = -d psi_1/dx = -k tanh(alpha_psi |x|) x/|x|,   pi_g = |xd|^2 pi_l.
// Optional path damping (ours, geometric form only): pi_g = |xd|^2 pi_l - b |xd| xd, still HD2.
// Alone, -b |xd| xd traces straight lines (it acts along xd); averaged with other terms by their
// metrics it turns the velocity away from the directions only this metric weighs, at the rate b
// per unit of path length (rad), whatever the speed. b = 0: the paper's term.
// Energy L_e = 1/2 lambda_dc |xd|^2: M_e = lambda_dc I, f_e = 0.
// Forcing potential: -dpsi/dx = lambda_dc pi_l, psi = lambda_dc (psi_1(x) - psi_1(0)).
// Guard: |x| = 0 handled by tanh_over_r as in AttractorTerm.
#include <cmath>

#include "loom/core/numeric.hpp"
#include "loom/core/terms/term.hpp"

namespace loom {

template <int N>
struct DefaultConfigTerm {
  static constexpr int dim = N;
  static constexpr bool isotropic_metric = true;  ///< M = g I (see has_isotropic_metric)
  struct Params {
    Scalar lambda_dc = Scalar(0.5);  ///< metric scale
    Scalar k = Scalar(1);            ///< gradient strength of psi_1 [rad/s^2]
    Scalar alpha_psi = Scalar(5);    ///< transition rate of d psi_1/dx [1/rad]
    PolicyForm form = PolicyForm::geometric;
    Scalar path_damping = Scalar(0);  ///< b of -b |xd| xd [1/rad], geometric form only
  };
  Params params{};

  TermRole role() const {
    return params.form == PolicyForm::geometric ? TermRole::geometric : TermRole::lagrangian;
  }

  Scalar energy(const Vec<N>&, const Vec<N>& xd) const {
    return Scalar(0.5) * params.lambda_dc * xd.squaredNorm();
  }
  Scalar acceleration_potential(const Vec<N>& x) const {
    const Scalar r = x.norm();
    return params.k * (r + softplus(Scalar(-2) * params.alpha_psi * r) / params.alpha_psi);
  }
  Scalar potential(const Vec<N>& x) const {
    const Scalar psi1_0 = params.k * std::log(Scalar(2)) / params.alpha_psi;
    return params.lambda_dc * (acceleration_potential(x) - psi1_0);
  }

  LOOM_INLINE TermEval<N> evaluate(const Vec<N>& x, const Vec<N>& xd) const {
    TermEval<N> e;
    if (!all_finite(x) || !all_finite(xd)) {
      e.status = Status::non_finite_input;
      return e;
    }
    const Scalar speed2 = xd.squaredNorm();
    e.L = Scalar(0.5) * params.lambda_dc * speed2;
    e.M = params.lambda_dc * Mat<N, N>::Identity();
    e.f.setZero();
    if (params.k == Scalar(0)) {  // no pull: a constant metric with pi = 0 (and M pi = 0)
      e.pi.setZero();
      e.Mpi.setZero();
      return e;
    }
    const Vec<N> pi_l = -params.k * tanh_over_r(params.alpha_psi, x.norm()) * x;
    e.pi = params.form == PolicyForm::geometric ? Vec<N>(speed2 * pi_l) : pi_l;
    if (params.form == PolicyForm::geometric && params.path_damping != Scalar(0))
      e.pi -= params.path_damping * std::sqrt(speed2) * xd;
    e.Mpi = params.lambda_dc * e.pi;
    if (!all_finite(e.Mpi)) {
      e = TermEval<N>{};
      e.status = Status::non_finite_output;
    }
    return e;
  }
};

}  // namespace loom
