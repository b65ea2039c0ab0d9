#pragma once
// The cubby-specific fabric terms of the paper's Franka experiment (section
// "Behavioral Layers", Layer 2, and "Objective and Damping"). All of them live
// in the 3-D end-effector position space and share one shape: an isotropic,
// position-dependent metric G(x) = g(x) I from the Riemannian energy
// L_e = 1/2 xd' G(x) xd, and a position-only acceleration pi_l(x) that is made
// HD2 (pi_g = |xd|^2 pi_l) for the geometric terms. For that energy
//   M_e = g(x) I,   f_e = (grad g . xd) xd - 1/2 |xd|^2 grad g,
// which is what core's AttractorTerm uses too; here g and pi_l come from the
// cubby geometry (the switches of eq. M_bw).
#include <cmath>

#include "loom/core/numeric.hpp"
#include "loom/core/terms/term.hpp"
#include "loom/robots/panda/cubby_scene.hpp"

namespace loom::panda {

/// Smooth switch 0.5 (tanh(a (y - r)) + 1) and its derivative (paper, eq. M_bw's s(y2)).
struct SmoothSwitch {
  Scalar value, derivative;
};
inline SmoothSwitch smooth_switch(Scalar y, Scalar rate, Scalar offset) {
  const Scalar t = std::tanh(rate * (y - offset));
  return {Scalar(0.5) * (t + Scalar(1)), Scalar(0.5) * rate * (Scalar(1) - t * t)};
}

/// Distance from x to the centre line of a cubby (the line through the centre
/// of its opening along its outward normal): y2 of the paper, with its gradient.
inline Scalar distance_to_column(const Cubby& c, const Vec<3>& x, Vec<3>* gradient) {
  const Vec<3> d = x - c.opening_center;
  const Vec<3> radial = d - d.dot(c.outward) * c.outward;
  const Scalar r = radial.norm();
  if (gradient) *gradient = r > Scalar(1e-9) ? Vec<3>(radial / r) : Vec<3>::Zero();
  return r;
}

/// Signed distance from x to the front plane of a cubby, positive outside: y1.
inline Scalar distance_to_front_plane(const Cubby& c, const Vec<3>& x) {
  return (x - c.opening_center).dot(c.outward);
}

/// g, grad g and pi_l at one point: what a shape gives IsotropicTerm.
struct IsotropicShape {
  Scalar g = 0;
  Vec<3> grad_g = Vec<3>::Zero();
  Vec<3> pi_l = Vec<3>::Zero();
};

/// A term in end-effector space built from a shape functor
/// `IsotropicShape Shape::operator()(const Vec<3>& x) const`.
template <typename Shape>
struct IsotropicTerm {
  static constexpr int dim = 3;
  static constexpr bool isotropic_metric = true;  ///< M = g I (see has_isotropic_metric)
  Shape shape{};
  TermRole role_ = TermRole::geometric;
  /// Added to |xd|^2 in a geometric term's HD2 factor: pi = (|xd|^2 + extra_speed2) pi_l. The
  /// caller sets it per evaluation from the root velocity (ell^2 |qd|^2 for the extraction,
  /// CubbyFabricParams::extraction_joint_length_m); being HD2 in qd, it keeps the root geometry
  /// HD2. Zero: the paper's |xd|^2 pi_l.
  Scalar extra_speed2 = 0;

  TermRole role() const { return role_; }

  Scalar energy(const Vec<3>& x, const Vec<3>& xd) const {
    return Scalar(0.5) * shape(x).g * xd.squaredNorm();
  }

  TermEval<3> evaluate(const Vec<3>& x, const Vec<3>& xd) const {
    TermEval<3> e;
    if (!all_finite(x) || !all_finite(xd)) {
      e.status = Status::non_finite_input;
      return e;
    }
    const IsotropicShape s = shape(x);
    const Scalar speed2 = xd.squaredNorm();
    e.L = Scalar(0.5) * s.g * speed2;
    e.M = s.g * Mat<3, 3>::Identity();
    e.f = s.grad_g.dot(xd) * xd - Scalar(0.5) * speed2 * s.grad_g;
    e.pi = role_ == TermRole::geometric ? Vec<3>((speed2 + extra_speed2) * s.pi_l) : s.pi_l;
    e.Mpi = s.g * e.pi;
    if (!all_finite(e.M) || !all_finite(e.f) || !all_finite(e.Mpi)) {
      e = TermEval<3>{};
      e.status = Status::non_finite_output;
    }
    return e;
  }
};

/// -d psi_1/dx for the attractor potential psi_1 of eq. attractor_potential,
/// centred at `target`: -k tanh(alpha |x - t|) (x - t)/|x - t| (0/0-safe).
inline Vec<3> attractor_acceleration(const Vec<3>& x, const Vec<3>& target, Scalar k, Scalar alpha) {
  const Vec<3> d = x - target;
  return -k * tanh_over_r(alpha, d.norm()) * d;
}

/// Objective (paper, "Objective and Damping"): y = x - x_t with
/// G_psi(y) = ((m_high - m_low) s(|y|) + m_low) I. The paper writes
/// s(|y|) = 0.5 (tanh(alpha_m (|y| - r)) + 1) and says the priority grows as
/// the end effector gets close; that needs a falling switch, so we use
/// s(|y|) = 0.5 (tanh(-alpha_m (|y| - r)) + 1).
struct ObjectiveShape {
  Vec<3> target = Vec<3>::Zero();
  Scalar m_high = 10, m_low = Scalar(0.2), alpha_m = 30, radius = Scalar(0.05);  ///< metric [-, -, 1/m, m]
  Scalar k = 20, alpha_psi = 10;  ///< psi_1: gain [m/s^2], rate [1/m]
  IsotropicShape operator()(const Vec<3>& x) const {
    const Vec<3> d = x - target;
    const Scalar r = d.norm();
    const SmoothSwitch s = smooth_switch(r, -alpha_m, radius);
    IsotropicShape out;
    out.g = (m_high - m_low) * s.value + m_low;
    out.grad_g = r > Scalar(1e-9) ? Vec<3>((m_high - m_low) * s.derivative / r * d) : Vec<3>::Zero();
    out.pi_l = attractor_acceleration(x, target, k, alpha_psi);
    return out;
  }
};

/// Layer 1 straight-line attractor xdd = -|xd|^2 dpsi_1/dx with a constant metric.
struct StraightLineShape {
  Vec<3> target = Vec<3>::Zero();
  Scalar mass = 1, k = 10, alpha_psi = 10;
  IsotropicShape operator()(const Vec<3>& x) const {
    IsotropicShape out;
    out.g = mass;
    out.pi_l = attractor_acceleration(x, target, k, alpha_psi);
    return out;
  }
};

/// Layer 2 cubby extraction (eq. M_bw): G_w = s(y1)((m_high - m_low) s(y2) + m_low) I,
/// y1 the signed distance to the front plane of the cubby the end effector is
/// in, y2 the distance to the target cubby's column; the push is the
/// SmoothReLU part of eq. limit_potential on y1 (its 1/x^2 part would be
/// infinite on the plane itself), pi_l = -dpsi/dy1 * n.
struct ExtractionShape {
  Cubby current{};  ///< the cubby the end effector is in (nearest)
  Cubby target{};
  Scalar m_high = 2, m_low = 0, alpha_m = 20, column_radius = Scalar(0.15);
  Scalar front_band = Scalar(0.1);  ///< paper: s(y1) = 1 iff y1 < 0.1 m
  Scalar alpha_2 = 2, alpha_3 = 20, alpha_4 = Scalar(0.1);
  IsotropicShape operator()(const Vec<3>& x) const {
    IsotropicShape out;
    const Scalar y1 = distance_to_front_plane(current, x);
    if (!(y1 < front_band)) return out;
    Vec<3> grad_y2;
    const Scalar y2 = distance_to_column(target, x, &grad_y2);
    const SmoothSwitch s2 = smooth_switch(y2, alpha_m, column_radius);
    out.g = (m_high - m_low) * s2.value + m_low;
    out.grad_g = (m_high - m_low) * s2.derivative * grad_y2;
    // d/dy1 of alpha_2 log(exp(-alpha_3 (y1 - alpha_4)) + 1) = -alpha_2 alpha_3 sigmoid(-alpha_3 (y1 -
    // alpha_4))
    out.pi_l = (alpha_2 * alpha_3 * logistic(-alpha_3 * (y1 - alpha_4))) * current.outward;
    return out;
  }
};

/// Layer 2 attractors whose metric is switched by the target cubby's column:
///  - target-cubby attraction (`inside_column = true`): g = m (1 - s(y2)), zero
///    until the end effector enters the column, so it funnels motion into the
///    cubby (toward the goal point);
///  - way-point attraction (`inside_column = false`): g = m s(y2), toward the
///    point 0.15 m in front of the opening, off once inside the column.
struct ColumnGatedAttractorShape {
  Cubby column{};                 ///< the target cubby
  Vec<3> point = Vec<3>::Zero();  ///< what it attracts to (the goal, or the cubby's way point)
  bool inside_column = true;
  Scalar mass = 2, alpha_m = 20, column_radius = Scalar(0.15);
  Scalar k = 10, alpha_psi = 10;
  IsotropicShape operator()(const Vec<3>& x) const {
    Vec<3> grad_y2;
    const Scalar y2 = distance_to_column(column, x, &grad_y2);
    const SmoothSwitch s2 = smooth_switch(y2, alpha_m, column_radius);
    const Scalar sign = inside_column ? Scalar(-1) : Scalar(1);
    IsotropicShape out;
    out.g = mass * (inside_column ? Scalar(1) - s2.value : s2.value);
    out.grad_g = sign * mass * s2.derivative * grad_y2;
    out.pi_l = attractor_acceleration(x, point, k, alpha_psi);
    return out;
  }
};

}  // namespace loom::panda
