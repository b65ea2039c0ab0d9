#pragma once
// Small numerical helpers shared by the fabric terms: finiteness checks,
// type-scaled tolerances and the numerically guarded scalar functions the
// paper's potentials need. <cmath> only (core is freestanding).
#include <cmath>
#include <limits>

#include "loom/core/scalar.hpp"

namespace loom {

/// Machine epsilon of loom::Scalar (2.2e-16 for double, 1.2e-7 for float).
inline constexpr Scalar scalar_epsilon = std::numeric_limits<Scalar>::epsilon();

/// True when every coefficient is finite (no NaN, no Inf). x * 0 is 0 for
/// every finite x and NaN for NaN and +-Inf, so the sum of the products is 0
/// exactly when every coefficient is finite: one multiply and one add per
/// coefficient, vectorised and unrolled by Eigen for fixed sizes, no branch
/// per coefficient (IEEE arithmetic; loom is never built with -ffast-math,
/// which would fold x * 0). Allocation-free for every fixed-size Eigen type.
template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  using S = typename Derived::Scalar;
  return (m.derived().array() * S(0)).sum() == S(0);
}

inline bool all_finite(Scalar s) {
  return std::isfinite(s);
}

// The larger / smaller of two numbers that are not NaN, in one instruction
// where the target has one: std::fmax / std::fmin become vmaxnm / vminnm on
// Arm's FPv5 (Cortex-M7) and fmaxnm / fminnm on aarch64, but are library calls
// on x86-64 and on the Cortex-M4F's FPv4, where std::max / std::min (a compare
// and a select) are the fast ones. Both give the same value for non-NaN input.
#if defined(__aarch64__) || \
    (defined(__ARM_ARCH_PROFILE) && __ARM_ARCH_PROFILE == 'M' && defined(__ARM_FP) && (__ARM_FP & 8))
inline Scalar larger(Scalar a, Scalar b) {
  return std::fmax(a, b);
}
inline Scalar smaller(Scalar a, Scalar b) {
  return std::fmin(a, b);
}
#else
inline Scalar larger(Scalar a, Scalar b) {
  return a < b ? b : a;
}
inline Scalar smaller(Scalar a, Scalar b) {
  return b < a ? b : a;
}
#endif

/// x^P for a small non-negative integer P by repeated multiplication (std::pow
/// with an int exponent promotes float to double).
template <int P>
constexpr Scalar int_power(Scalar x) {
  Scalar r = Scalar(1);
  for (int i = 0; i < P; ++i) r *= x;
  return r;
}

/// tanh(a r) / r for r >= 0 without the 0/0 at r = 0. Used for the gradient of
/// the attractor potential psi_1 (paper eq. attractor_potential): the gradient
/// of |x| is x/|x|, undefined at the minimum x = 0, but
/// d psi_1/dx = k tanh(alpha |x|) x/|x| has the limit k alpha x there.
/// Below a r = eps^(1/4) the Taylor series a (1 - (a r)^2/3) is exact to
/// rounding (the next term is 2 (a r)^4 / 15).
inline Scalar tanh_over_r(Scalar a, Scalar r) {
  const Scalar ar = a * r;
  const Scalar series_limit = std::sqrt(std::sqrt(scalar_epsilon));
  if (ar < series_limit) return a * (Scalar(1) - ar * ar / Scalar(3));
  return std::tanh(ar) / r;
}

/// log(1 + e^z) computed without overflow for large z and without loss of
/// precision for very negative z.
inline Scalar softplus(Scalar z) {
  if (z > Scalar(0)) return z + std::log1p(std::exp(-z));
  return std::log1p(std::exp(z));
}

/// The logistic function 1 / (1 + e^-z) = d softplus(z)/dz, without overflow.
inline Scalar logistic(Scalar z) {
  if (z >= Scalar(0)) return Scalar(1) / (Scalar(1) + std::exp(-z));
  const Scalar e = std::exp(z);
  return e / (Scalar(1) + e);
}

/// Integral of f over [a, b] by composite 8-point Gauss-Legendre quadrature on
/// `intervals` equal pieces. Fixed cost, no allocation. Used only for the
/// potentials that have no closed form (they are evaluated by tests and
/// analysis, never in the control path). Nodes/weights: Abramowitz & Stegun,
/// Table 25.4 (n = 8).
template <typename F>
Scalar integrate_gauss_legendre(F&& f, Scalar a, Scalar b, int intervals) {
  constexpr double nodes[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                               0.9602898564975363};
  constexpr double weights[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                 0.1012285362903763};
  const Scalar h = (b - a) / Scalar(intervals);
  Scalar sum = Scalar(0);
  for (int i = 0; i < intervals; ++i) {
    const Scalar mid = a + (Scalar(i) + Scalar(0.5)) * h;
    for (int k = 0; k < 4; ++k) {
      const Scalar dx = Scalar(0.5) * h * Scalar(nodes[k]);
      sum += Scalar(weights[k]) * (f(mid - dx) + f(mid + dx));
    }
  }
  return Scalar(0.5) * h * sum;
}

}  // namespace loom
