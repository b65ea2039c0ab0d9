#pragma once
// What every fabric term gives: a Finsler energy L_e with its energy tensor
// M_e = d2 L_e / dxd2 and curvature term f_e = d/dx(dL_e/dxd) xd - dL_e/dx in
// closed form (paper, section "Finsler energies"), and an acceleration policy
// pi (paper, section "Geometric fabrics": a term is the pair (L_e, pi)).
//
// A term type T provides
//   static constexpr int dim;                      task-space dimension
//   struct Params {...}; Params params;            immutable parameters
//   TermEval<dim> evaluate(x, xd) const;           everything below at once
//   Scalar energy(x, xd) const;                    L_e alone (for finite differences)
//   TermRole role() const;                         which channels it feeds
//   Scalar potential(x) const;                     forcing potential psi: -dpsi/dx = M pi_l
//   Scalar acceleration_potential(x) const;        psi_1: pi_l = -dpsi_1/dx
#include <cmath>

#include "loom/core/numeric.hpp"
#include "loom/core/scalar.hpp"
#include "loom/core/status.hpp"

namespace loom {

/// The paper's two forms of the same term (section "Planar Manipulator
/// Experiments", "Lagrangian v.s. Geometric"): the Lagrangian policy
/// pi_l = -dpsi_1/dx and its geometric version pi_g = |xd|^2 pi_l (HD2).
enum class PolicyForm { geometric, lagrangian };

/// Which channels of the backward pass a term feeds (paper, section
/// "Execution and algorithms"; see accumulate() in fabric.hpp):
///  - geometric:  energy (M, f) and geometry [M, pi_g];
///  - forcing:    energy (M, f) and forcing [M, pi_f]  (the task attractor);
///  - lagrangian: energy (M, f), geometry [M, -M^-1 f] (the Euler-Lagrange
///                motion of L_e itself) and forcing [M, pi_l], so that a fabric
///                of Lagrangian terms is the classical M qdd + f = -dpsi/dq;
///  - execution:  execution-energy channel (M, f) and its value L.
enum class TermRole { geometric, forcing, lagrangian, execution };

/// Everything a term gives at one task-space state (x, xd).
template <int N>
struct [[nodiscard]] TermEval {
  Scalar L = Scalar(0);             ///< Finsler energy L_e(x, xd)
  Mat<N, N> M = Mat<N, N>::Zero();  ///< energy tensor d2 L_e / dxd2
  Vec<N> f = Vec<N>::Zero();        ///< curvature term d/dx(dL_e/dxd) xd - dL_e/dx
  Vec<N> pi = Vec<N>::Zero();       ///< acceleration policy (geometric or Lagrangian form)
  /// The policy's contribution M pi to its channel. Equal to M * pi, except for
  /// a velocity-gated metric in Lagrangian form, where the force of the
  /// Lagrangian L = G(x, xd) xd^2 - psi(x) does not switch off with the metric
  /// (paper, appendix "Controlled Particle Experiments": "the mass ... vanishes,
  /// while components of its force remain").
  Vec<N> Mpi = Vec<N>::Zero();
  Status status = Status::ok;
};

/// Whether a term's metric is always a multiple of the identity, M = g I (so
/// that accumulate() can pull it back as g J'J, skipping the product with M).
/// A term says so with `static constexpr bool isotropic_metric = true;` beside
/// its equation; every 1-D term is. TermEval::M still holds the full g I.
template <typename Term>
inline constexpr bool has_isotropic_metric = Term::dim == 1 || requires { requires Term::isotropic_metric; };

/// The paper's velocity switch s(xd) = 1 if xd < 0, else 0 (circle repulsion
/// and limit avoidance metrics). It is discontinuous at xd = 0; terms that use
/// it define L_e piecewise, L_e = s(xd) * L_smooth, which is C1 across xd = 0
/// (L_smooth is quadratic in xd), and report M and f of the piece that contains
/// xd, with the "off" piece at xd = 0 exactly.
inline Scalar velocity_switch(Scalar xd) {
  return xd < Scalar(0) ? Scalar(1) : Scalar(0);
}

/// The 1-D barriers (joint limit, circle repulsion) share their domain and
/// their two policy forms; only the metric and the potential differ.
/// Domain: finite (x, xd) with x > 0 (on or past the limit / obstacle is
/// outside it). False, with e.status set, where the term gives nothing.
LOOM_INLINE bool barrier_in_domain(Scalar x, Scalar xd, TermEval<1>& e) {
  if (!std::isfinite(x) || !std::isfinite(xd)) {
    e.status = Status::non_finite_input;
    return false;
  }
  if (!(x > Scalar(0))) {
    e.status = Status::out_of_range;
    return false;
  }
  return true;
}

/// Whether a 1-D barrier's velocity gate is off in geometric form: then L, M,
/// f and M pi are exactly zero (the "off" piece of s(xd)), only pi = xd^2 pi_l
/// remains, and the term adds nothing but its zero energy (accumulate() needs
/// no Jacobian for it).
LOOM_INLINE bool barrier_gated_off(bool velocity_gated, PolicyForm form, Scalar xd) {
  return velocity_gated && form == PolicyForm::geometric && velocity_switch(xd) == Scalar(0);
}

/// Whether a 1-D barrier adds exactly nothing at (x, xd): a point of its domain
/// (finite, x > 0) where barrier_gated_off holds. Its evaluation then has L, M,
/// f and M pi zero and status ok, so accumulate() does not evaluate it
/// (the terms' adds_nothing()).
LOOM_INLINE bool barrier_adds_nothing(bool velocity_gated, PolicyForm form, Scalar x, Scalar xd) {
  return barrier_gated_off(velocity_gated, form, xd) && std::isfinite(x) && std::isfinite(xd) && x > Scalar(0);
}

/// The policy of a 1-D barrier with position-only metric `metric` (before the
/// velocity gate; e.M already holds the gated one) and Lagrangian policy pi_l:
/// geometric pi_g = xd^2 pi_l with Mpi = M pi_g, or Lagrangian pi_l whose
/// force metric * pi_l stays on when the gate switches the metric off (see
/// TermEval::Mpi). A non-finite result empties e with Status::non_finite_output.
LOOM_INLINE void finish_barrier(TermEval<1>& e, Scalar metric, Scalar xd, Scalar pi_l, PolicyForm form) {
  if (form == PolicyForm::geometric) {
    e.pi(0) = xd * xd * pi_l;
    e.Mpi(0) = e.M(0, 0) * e.pi(0);
  } else {
    e.pi(0) = pi_l;
    e.Mpi(0) = metric * pi_l;
  }
  if (!all_finite(e.M) || !all_finite(e.f) || !all_finite(e.Mpi)) {
    e = TermEval<1>{};
    e.status = Status::non_finite_output;
  }
}

}  // namespace loom
