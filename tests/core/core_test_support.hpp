#pragma once
// Shared helpers of the core tests: seeded random states, type-scaled
// tolerances, finite-difference derivatives of a term's energy, and a small
// nonlinear task map (planar serial chain forward kinematics) written here so
// that pullbacks are tested through real curvature (Jdot qd != 0).
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "loom/core/core.hpp"

namespace loom::test {

using S = loom::Scalar;

/// eps^(1/3): the central-difference step that balances truncation and
/// rounding for first derivatives (6e-6 for double, 4.9e-3 for float).
inline S fd_step() {
  return std::cbrt(std::numeric_limits<S>::epsilon());
}

/// Relative tolerance for a central-difference comparison: 300 eps^(2/3)
/// (1.1e-8 for double, 7.3e-3 for float).
inline S fd_tolerance() {
  return S(300) * std::pow(std::numeric_limits<S>::epsilon(), S(2) / S(3));
}

/// Tolerance for closed-form identities evaluated in floating point:
/// 1000 eps (2.2e-13 for double, 1.2e-4 for float), relative.
inline S identity_tolerance() {
  return S(1000) * std::numeric_limits<S>::epsilon();
}

/// |a - b| <= tol * max(1, |a|, |b|) (elementwise maximum over the arrays).
template <typename A, typename B>
bool close(const A& a, const B& b, S tol) {
  const S diff = (a - b).cwiseAbs().maxCoeff();
  const S scale = std::fmax(S(1), std::fmax(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()));
  return diff <= tol * scale;
}
inline bool close(S a, S b, S tol) {
  return std::fabs(a - b) <= tol * std::fmax(S(1), std::fmax(std::fabs(a), std::fabs(b)));
}

/// A seeded source of random vectors (std::mt19937 is specified bit for bit,
/// and values are built from raw 32-bit draws so no distribution's
/// implementation-defined algorithm enters).
class Random {
 public:
  explicit Random(std::uint32_t seed) : engine_(seed) {}
  S uniform(S lo, S hi) {
    const double u = double(engine_()) / 4294967296.0;
    return S(double(lo) + (double(hi) - double(lo)) * u);
  }
  template <int N>
  Vec<N> vec(S lo, S hi) {
    Vec<N> v;
    for (int i = 0; i < N; ++i) v(i) = uniform(lo, hi);
    return v;
  }
  /// A random symmetric positive definite matrix with eigenvalues in [lo, hi].
  template <int N>
  Mat<N, N> spd(S lo, S hi) {
    Mat<N, N> A;
    for (int r = 0; r < N; ++r)
      for (int c = 0; c < N; ++c) A(r, c) = uniform(S(-1), S(1));
    Eigen::HouseholderQR<Mat<N, N>> qr(A);
    const Mat<N, N> Q = qr.householderQ();
    Vec<N> d;
    for (int i = 0; i < N; ++i) d(i) = uniform(lo, hi);
    return Q * d.asDiagonal() * Q.transpose();
  }

 private:
  std::mt19937 engine_;
};

/// Finite-difference reference for a Lagrangian L(x, xd) of the form used by
/// every fabric term (quadratic in xd on each piece of a velocity switch):
///   M_fd = d2 L/dxd2 by second differences in xd with step h_v (exact for a
///          quadratic up to rounding, so h_v may be large: stay inside one piece),
///   f_fd = d/dt[dL/dxd](x + t xd, xd) - dL/dx with central differences in x.
template <int N, typename Energy>
void finite_difference_spec(Energy&& L, const Vec<N>& x, const Vec<N>& xd, S h_v, Mat<N, N>& M_fd,
                            Vec<N>& f_fd) {
  auto dL_dxd = [&](const Vec<N>& xx) {
    Vec<N> p;
    for (int i = 0; i < N; ++i) {
      Vec<N> e = Vec<N>::Zero();
      e(i) = h_v;
      p(i) = (L(xx, Vec<N>(xd + e)) - L(xx, Vec<N>(xd - e))) / (S(2) * h_v);
    }
    return p;
  };
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      Vec<N> ei = Vec<N>::Zero(), ej = Vec<N>::Zero();
      ei(i) = h_v;
      ej(j) = h_v;
      M_fd(i, j) = (L(x, Vec<N>(xd + ei + ej)) - L(x, Vec<N>(xd + ei - ej)) - L(x, Vec<N>(xd - ei + ej)) +
                    L(x, Vec<N>(xd - ei - ej))) /
                   (S(4) * h_v * h_v);
    }
  const S h = fd_step();
  const Vec<N> mixed = (dL_dxd(Vec<N>(x + h * xd)) - dL_dxd(Vec<N>(x - h * xd))) / (S(2) * h);
  Vec<N> dL_dx;
  for (int i = 0; i < N; ++i) {
    Vec<N> e = Vec<N>::Zero();
    e(i) = h;
    dL_dx(i) = (L(Vec<N>(x + e), xd) - L(Vec<N>(x - e), xd)) / (S(2) * h);
  }
  f_fd = mixed - dL_dx;
}

/// Central-difference gradient of a scalar function of position.
template <int N, typename F>
Vec<N> finite_difference_gradient(F&& fn, const Vec<N>& x) {
  const S h = fd_step();
  Vec<N> g;
  for (int i = 0; i < N; ++i) {
    Vec<N> e = Vec<N>::Zero();
    e(i) = h * std::fmax(S(1), std::fabs(x(i)));
    g(i) = (fn(Vec<N>(x + e)) - fn(Vec<N>(x - e))) / (S(2) * e(i));
  }
  return g;
}

/// Tip of a planar serial chain of D revolute joints with link lengths
/// `lengths`, theta_i = q_1 + ... + q_i:
///   x = sum_i l_i (cos theta_i, sin theta_i),
///   J_k = sum_{i>=k} l_i (-sin theta_i, cos theta_i),
///   Jdot qd = -sum_i l_i thetadot_i^2 (cos theta_i, sin theta_i).
template <int D>
struct PlanarChainMap {
  static constexpr int input_dim = D;
  static constexpr int output_dim = 2;
  Vec<D> lengths = Vec<D>::Ones();
  Status evaluate(const Vec<D>& q, const Vec<D>& qd, TaskState<2, D>& out) const {
    out.x.setZero();
    out.J.setZero();
    out.Jdot_qd.setZero();
    S theta = S(0), theta_dot = S(0);
    for (int i = 0; i < D; ++i) {
      theta += q(i);
      theta_dot += qd(i);
      const Vec<2> radial(std::cos(theta), std::sin(theta));
      const Vec<2> tangent(-radial(1), radial(0));
      out.x += lengths(i) * radial;
      for (int k = 0; k <= i; ++k) out.J.col(k) += lengths(i) * tangent;
      out.Jdot_qd -= lengths(i) * theta_dot * theta_dot * radial;
    }
    out.xd = out.J * qd;
    return Status::ok;
  }
  Vec<2> position(const Vec<D>& q) const {
    TaskState<2, D> s;
    (void)evaluate(q, Vec<D>::Zero(), s);  // always ok (above)
    return s.x;
  }
};

}  // namespace loom::test
