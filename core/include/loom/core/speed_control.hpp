#pragma once
// Energization and speed control at the root (paper, sections "Energization",
// "Exploiting geometries for speed regulation" and "Speed control"
// (subsec. damping_details); the blend alpha_ex^eta from Ratliff et al. 2020,
// "Optimization Fabrics").
//
// Sign of the energization coefficient. For qdd = pi + alpha qd the energy
// L_e changes as  d/dt L_e = qd'(M_e qdd + f_e)  (the Euler-Lagrange form of a
// Finsler energy, whose Hamiltonian equals L_e by HD2). Setting it to zero:
//   qd'M_e pi + alpha qd'M_e qd + qd'f_e = 0
//   =>  alpha = (qd'M_e qd)^-1 qd'(-M_e pi - f_e).
// This is the paper's zero-work form (eq. ZeroWorkEnergizationForm:
// M_e qdd + f_e + P_e[-M_e pi - f_e] = 0 expands to exactly this alpha). The
// paper's eq. EnergizationTransformAlpha carries an extra leading minus; we
// implement the sign derived above, and the test "energized geometry conserves
// its Finsler energy" decides between them.
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "loom/core/fabric.hpp"
#include "loom/core/linalg.hpp"
#include "loom/core/numeric.hpp"

namespace loom {

/// qd'M qd at or below this (relative to the metric's size) counts as zero
/// velocity: (eps |qd|)^2 territory, where the quotient is meaningless.
inline Scalar zero_velocity_threshold(Scalar metric_size) {
  return scalar_epsilon * scalar_epsilon * std::max(metric_size, Scalar(1));
}

/// The size of a metric for zero_velocity_threshold: its largest |M_ij|, which
/// for a positive semi-definite M is its largest diagonal entry
/// (|M_ij| <= sqrt(M_ii M_jj)), so only the diagonal is read.
template <int D>
Scalar metric_size(const Mat<D, D>& M) {
  return M.diagonal().cwiseAbs().maxCoeff();
}

/// An energy (M, f) seen at the root velocity qd: M qd, qd'M qd and qd'f,
/// computed once for the energization coefficients of any number of policies.
template <int D>
struct EnergyAtVelocity {
  Vec<D> Mqd = Vec<D>::Zero();
  Scalar qd_M_qd = Scalar(0);
  Scalar qd_f = Scalar(0);
  /// ok, or why alpha() is 0 for every policy: non_finite_input (M, f or qd
  /// not finite) or zero_velocity (qd'M qd at or below zero_velocity_threshold).
  Status status = Status::ok;

  EnergyAtVelocity(const Mat<D, D>& M, const std::type_identity_t<Vec<D>>& f,
                   const std::type_identity_t<Vec<D>>& qd) {
    if (!all_finite(qd) || !all_finite(f)) {
      status = Status::non_finite_input;
      return;
    }
    // With qd finite, M qd is finite exactly when M is (a NaN or Inf in M
    // reaches its row of M qd, also times a zero of qd), or else overflowed.
    Mqd = multiply(M, qd);
    if (!all_finite(Mqd)) {
      status = Status::non_finite_input;
      return;
    }
    qd_M_qd = qd.dot(Mqd);
    qd_f = qd.dot(f);
    if (!(qd_M_qd > zero_velocity_threshold(metric_size(M)))) status = Status::zero_velocity;
  }

  /// The same from M qd, qd'M qd and qd'f computed elsewhere (a metric of known
  /// structure), and the metric's size (metric_size): non_finite_input unless
  /// qd'M qd and qd'f are finite (a non-finite M qd makes qd'M qd so).
  EnergyAtVelocity(const std::type_identity_t<Vec<D>>& M_qd, Scalar qd_M_qd_value, Scalar qd_f_value,
                   Scalar size_of_metric)
      : Mqd(M_qd), qd_M_qd(qd_M_qd_value), qd_f(qd_f_value) {
    if (!std::isfinite(qd_M_qd) || !std::isfinite(qd_f)) {
      status = Status::non_finite_input;
      return;
    }
    if (!(qd_M_qd > zero_velocity_threshold(size_of_metric))) status = Status::zero_velocity;
  }

  /// The energization coefficient alpha = (qd'M qd)^-1 qd'(-M pi - f) of the
  /// policy pi: qdd = pi + alpha qd keeps the energy with metric M and
  /// curvature f constant. Guards: a non-finite input -> 0 and
  /// Status::non_finite_input; zero velocity -> 0 and Status::zero_velocity
  /// (the energy is zero there and stays so to first order; any alpha is as
  /// good, 0 adds nothing); a non-finite alpha -> 0 and non_finite_output.
  /// `status` is only written on these events.
  Scalar alpha(const std::type_identity_t<Vec<D>>& pi, Status& out_status) const {
    if (status == Status::non_finite_input || !all_finite(pi)) {
      out_status = worst(out_status, Status::non_finite_input);
      return Scalar(0);
    }
    if (status == Status::zero_velocity) {
      out_status = worst(out_status, Status::zero_velocity);
      return Scalar(0);
    }
    // qd'(-M pi - f) = -(M qd)'pi - qd'f, M symmetric.
    const Scalar a = (-Mqd.dot(pi) - qd_f) / qd_M_qd;
    if (!std::isfinite(a)) {
      out_status = worst(out_status, Status::non_finite_output);
      return Scalar(0);
    }
    return a;
  }
};

/// The energization coefficient alpha = (qd'M qd)^-1 qd'(-M pi - f) of one
/// policy (EnergyAtVelocity::alpha, with its guards).
template <int D>
Scalar energization_coefficient(const Mat<D, D>& M, const std::type_identity_t<Vec<D>>& f,
                                const std::type_identity_t<Vec<D>>& pi,
                                const std::type_identity_t<Vec<D>>& qd, Status& status) {
  return EnergyAtVelocity<D>(M, f, qd).alpha(pi, status);
}

/// Parameters of the paper's speed control (subsec. damping_details).
struct SpeedControlParams {
  Scalar damping_low = Scalar(0.5);             ///< B-underline > 0: baseline damping [1/s]
  Scalar damping_high = Scalar(6);              ///< B > B-underline: damping near the target [1/s]
  Scalar alpha_beta = Scalar(10);               ///< switching rate of s_beta (eq. damping_gate) [1/m]
  Scalar radius_r = Scalar(0.25);               ///< |x| where s_beta = 1/2 [m]
  Scalar alpha_eta = Scalar(4);                 ///< rate of the energy gate eta (eq. energy_gate)
  Scalar alpha_shift = Scalar(0.5);             ///< offset of the energy gate
  Scalar boost_gain_k = Scalar(4);              ///< k of alpha_boost [m/s^2]
  Scalar epsilon = Scalar(1e-2);                ///< epsilon of alpha_boost's 1/(|qd| + epsilon) [m/s]
  Scalar desired_execution_energy = Scalar(1);  ///< L_ex,d
};

/// Everything the root solve computed, for logging and tests.
template <int D>
struct [[nodiscard]] RootSolveResult {
  Vec<D> qdd = Vec<D>::Zero();
  Scalar alpha_ex0 = Scalar(0);     ///< energizes pi_0 w.r.t. the execution energy
  Scalar alpha_ex_psi = Scalar(0);  ///< energizes pi_psi w.r.t. the execution energy
  Scalar alpha_ex_eta = Scalar(0);  ///< eta alpha_ex0 + (1 - eta) alpha_ex_psi
  Scalar alpha_Le = Scalar(0);      ///< energizes pi_0 w.r.t. the fabric energy L_e
  Scalar eta = Scalar(0);           ///< energy gate (eq. energy_gate)
  Scalar s_beta = Scalar(0);        ///< damping switch (eq. damping_gate)
  Scalar beta_reg = Scalar(0);
  Scalar alpha_boost = Scalar(0);
  Scalar alpha_reg = Scalar(0);
  Status status = Status::ok;
};

namespace detail {
/// pi_0 = M^-1 geometry.Mpi (unforced) and pi_psi = M^-1 (geometry.Mpi +
/// forcing.Mpi) (forced), with M = energy.M, from one factorisation.
template <int D>
Status root_policies(const RootChannels<D>& ch, Vec<D>& pi_0, Vec<D>& pi_psi) {
  MetricFactorization<D> metric;
  Status s = metric.compute(ch.energy.M);
  s = worst(s, metric.solve(ch.geometry.Mpi, pi_0));
  const Vec<D> forced = ch.geometry.Mpi + ch.forcing.Mpi;
  s = worst(s, metric.solve(forced, pi_psi));
  return s;
}

/// Common entry checks; false means "return result as is" (qdd = 0).
template <int D>
bool root_inputs_usable(const RootChannels<D>& ch, const Vec<D>& qd, RootSolveResult<D>& r) {
  if (!is_usable(ch.status)) {
    r.status = ch.status;
    return false;
  }
  if (!all_finite(qd)) {
    r.status = Status::non_finite_input;
    return false;
  }
  r.status = ch.status;
  return true;
}

/// Final guard: never hand out a non-finite acceleration.
template <int D>
void finish(RootSolveResult<D>& r) {
  if (!is_usable(r.status) || !all_finite(r.qdd)) {
    if (is_usable(r.status)) r.status = Status::non_finite_output;
    r.qdd.setZero();
  }
}
}  // namespace detail

/// Speed control exactly as the paper's subsec. damping_details:
///   qdd = pi_psi + alpha_reg qd,   alpha_reg = alpha_ex^eta - beta_reg + alpha_boost,
///   beta_reg = s_beta B + B_low + max(0, alpha_ex^eta - alpha_Le),
///   s_beta = (tanh(-alpha_beta (|x| - r)) + 1) / 2,   |x| = target_distance,
///   eta = (tanh(-alpha_eta (L_ex - L_ex,d) - alpha_shift) + 1) / 2,
///   alpha_boost = k eta (1 - s_beta) / (|qd| + epsilon),
///   alpha_ex^eta = eta alpha_ex0 + (1 - eta) alpha_ex_psi.
/// pi_psi - pi_0 = -M^-1 dpsi/dq, so this is eq. FundamentalsOfSpeedControl.
/// Errors (unusable channels, NaN) give qdd = 0 and the error status.
template <int D>
RootSolveResult<D> solve_with_speed_control(const RootChannels<D>& ch, const std::type_identity_t<Vec<D>>& qd,
                                            Scalar target_distance, const SpeedControlParams& p) {
  RootSolveResult<D> r;
  if (!detail::root_inputs_usable(ch, qd, r)) return r;
  if (!std::isfinite(target_distance)) {
    r.status = Status::non_finite_input;
    return r;
  }
  Vec<D> pi_0, pi_psi;
  r.status = worst(r.status, detail::root_policies(ch, pi_0, pi_psi));
  if (!is_usable(r.status)) {
    detail::finish(r);
    return r;
  }
  Status s = r.status;
  const EnergyAtVelocity<D> execution(ch.execution.M, ch.execution.f, qd);
  r.alpha_ex0 = execution.alpha(pi_0, s);
  r.alpha_ex_psi = execution.alpha(pi_psi, s);
  r.alpha_Le = EnergyAtVelocity<D>(ch.energy.M, ch.energy.f, qd).alpha(pi_0, s);
  r.s_beta = Scalar(0.5) * (std::tanh(-p.alpha_beta * (target_distance - p.radius_r)) + Scalar(1));
  r.eta = Scalar(0.5) *
          (std::tanh(-p.alpha_eta * (ch.execution_energy - p.desired_execution_energy) - p.alpha_shift) +
           Scalar(1));
  r.alpha_ex_eta = r.eta * r.alpha_ex0 + (Scalar(1) - r.eta) * r.alpha_ex_psi;
  r.beta_reg = r.s_beta * p.damping_high + p.damping_low + std::fmax(Scalar(0), r.alpha_ex_eta - r.alpha_Le);
  r.alpha_boost = p.boost_gain_k * r.eta * (Scalar(1) - r.s_beta) / (qd.norm() + p.epsilon);
  r.alpha_reg = r.alpha_ex_eta - r.beta_reg + r.alpha_boost;
  r.qdd = pi_psi + r.alpha_reg * qd;
  r.status = s;
  detail::finish(r);
  return r;
}

/// Energized, forced and damped: qdd = pi_psi + (alpha_Le - beta) qd, the
/// paper's eq. ForcedDampedSystem with B = beta M_e ("basic damping").
template <int D>
RootSolveResult<D> solve_with_damping(const RootChannels<D>& ch, const std::type_identity_t<Vec<D>>& qd,
                                      Scalar beta) {
  RootSolveResult<D> r;
  if (!detail::root_inputs_usable(ch, qd, r)) return r;
  if (!std::isfinite(beta)) {
    r.status = Status::non_finite_input;
    return r;
  }
  Vec<D> pi_0, pi_psi;
  r.status = worst(r.status, detail::root_policies(ch, pi_0, pi_psi));
  if (is_usable(r.status)) {
    Status s = r.status;
    r.alpha_Le = energization_coefficient(ch.energy.M, ch.energy.f, pi_0, qd, s);
    r.beta_reg = beta;
    r.alpha_reg = r.alpha_Le - beta;
    r.qdd = pi_psi + r.alpha_reg * qd;
    r.status = s;
  }
  detail::finish(r);
  return r;
}

/// Energized geometry alone: qdd = pi_0 + alpha_Le qd (no forcing, no
/// damping) conserves the fabric energy L_e.
template <int D>
RootSolveResult<D> solve_energized(const RootChannels<D>& ch, const std::type_identity_t<Vec<D>>& qd) {
  RootSolveResult<D> r;
  if (!detail::root_inputs_usable(ch, qd, r)) return r;
  Vec<D> pi_0, pi_psi;
  r.status = worst(r.status, detail::root_policies(ch, pi_0, pi_psi));
  if (is_usable(r.status)) {
    Status s = r.status;
    r.alpha_Le = energization_coefficient(ch.energy.M, ch.energy.f, pi_0, qd, s);
    r.alpha_reg = r.alpha_Le;
    r.qdd = pi_0 + r.alpha_Le * qd;
    r.status = s;
  }
  detail::finish(r);
  return r;
}

}  // namespace loom
