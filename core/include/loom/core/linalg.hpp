#pragma once
// Solving with a (root) metric: the one linear solve of a fabric evaluation.
#include <algorithm>
#include <cmath>

#include "loom/core/numeric.hpp"
#include "loom/core/scalar.hpp"
#include "loom/core/status.hpp"

namespace loom {

/// Relative pivot size below which a metric counts as singular or
/// ill-conditioned: an LDLT solve then loses about cond * eps of relative
/// accuracy, so we stop trusting it at cond = 1 / (1000 eps) (4.5e12 for
/// double, 8.4e3 for float).
inline constexpr Scalar metric_condition_tolerance = Scalar(1000) * scalar_epsilon;

/// M v for a square fixed-size M, as the sum of M's columns weighted by v,
/// written out so that it is unrolled, with the sums in registers, at every
/// optimisation level (Eigen runs a product of this size, 7 x 7, as a loop at -O2).
template <int N>
Vec<N> multiply(const Mat<N, N>& M, const Vec<N>& v) {
  Scalar out[N];
#pragma GCC unroll 8
  for (int i = 0; i < N; ++i) out[i] = M(i, 0) * v(0);
#pragma GCC unroll 8
  for (int j = 1; j < N; ++j)
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) out[i] += M(i, j) * v(j);
  return Eigen::Map<const Vec<N>>(out);
}

/// A factorised metric that can solve several right-hand sides (the root
/// solve needs M^-1 for the unforced and the forced geometry).
///
/// M = L diag(d) L' (L unit lower triangular), computed without pivoting: a
/// metric is symmetric positive semi-definite, for which the unpivoted LDL'
/// is backward stable, and N is fixed, so the loops are short and unrolled.
/// If a pivot d_j is not above metric_condition_tolerance times the largest
/// pivot (singular, ill-conditioned or indefinite M), M is replaced by the
/// documented regularisation
///   M + eps I,  eps = metric_condition_tolerance * max(max_i |M_ii|, 1)
/// (the floor 1 is one unit of metric, so that M = 0 still gives a finite,
/// bounded answer), pivots of M + eps I that are still below eps count as eps
/// (an indefinite M gives a finite answer too), and Status::singular_metric
/// is reported: results are usable but not exact. NaN/Inf in M:
/// Status::non_finite_input and every solve returns x = 0.
template <int N>
class MetricFactorization {
 public:
  Status compute(const Mat<N, N>& M) {
    if (!all_finite(M)) {
      status_ = Status::non_finite_input;
      return status_;
    }
    status_ = Status::ok;
    if (!factorize(M, Scalar(0))) {
      Scalar max_diagonal = Scalar(0);
      for (int i = 0; i < N; ++i) max_diagonal = std::fmax(max_diagonal, std::fabs(M(i, i)));
      const Scalar eps = metric_condition_tolerance * std::fmax(max_diagonal, Scalar(1));
      Mat<N, N> regularised = M;
      regularised.diagonal().array() += eps;
      factorize(regularised, eps);
      status_ = Status::singular_metric;
    }
    return status_;
  }

  /// x = M^-1 b. Returns the factorisation's status, or non_finite_input for
  /// a non-finite b, or non_finite_output for a non-finite result; in both
  /// error cases x = 0. Never returns a non-finite x.
  Status solve(const Vec<N>& b, Vec<N>& x) const {
    if (status_ == Status::non_finite_input || !all_finite(b)) {
      x.setZero();
      return Status::non_finite_input;
    }
    // L y = b, then diag(d) z = y, then L' x = z.
    x = b;
#pragma GCC unroll 8
    for (int i = 1; i < N; ++i) {
      Scalar sum = x(i);
#pragma GCC unroll 8
      for (int k = 0; k < i; ++k) sum -= ld_(i, k) * x(k);
      x(i) = sum;
    }
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) x(i) *= inverse_pivot_(i);
#pragma GCC unroll 8
    for (int i = N - 2; i >= 0; --i) {
      Scalar sum = x(i);
#pragma GCC unroll 8
      for (int k = i + 1; k < N; ++k) sum -= ld_(k, i) * x(k);
      x(i) = sum;
    }
    if (!all_finite(x)) {
      x.setZero();
      return Status::non_finite_output;
    }
    return status_;
  }

  Status status() const { return status_; }

 private:
  /// L and d of A into ld_ (L below the diagonal, d on it). False when a
  /// pivot is not above metric_condition_tolerance times the largest one; with
  /// floor > 0, pivots below floor count as floor instead and it never fails.
  bool factorize(const Mat<N, N>& A, Scalar floor) {
    Scalar max_pivot = Scalar(0);
    bool conditioned = true;
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j) {
      // w_k = L_jk d_k; d_j = A_jj - sum_k L_jk w_k; L_ij = (A_ij - sum_k L_ik w_k) / d_j.
      Scalar w[N > 1 ? N - 1 : 1];
      Scalar d = A(j, j);
#pragma GCC unroll 8
      for (int k = 0; k < j; ++k) {
        w[k] = ld_(j, k) * ld_(k, k);
        d -= ld_(j, k) * w[k];
      }
      // M is finite: d is NaN only after an overflow, and then fails the test below.
      if (floor > Scalar(0)) {
        d = larger(d, floor);
      } else if (!(d > metric_condition_tolerance * larger(max_pivot, d))) {
        conditioned = false;
        break;
      }
      max_pivot = larger(max_pivot, d);
      ld_(j, j) = d;
      inverse_pivot_(j) = Scalar(1) / d;
#pragma GCC unroll 8
      for (int i = j + 1; i < N; ++i) {
        Scalar sum = A(i, j);
#pragma GCC unroll 8
        for (int k = 0; k < j; ++k) sum -= ld_(i, k) * w[k];
        ld_(i, j) = sum * inverse_pivot_(j);
      }
    }
    if (!conditioned) return false;
    // Every pivot above the tolerance relative to the largest of all of them.
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j)
      if (floor == Scalar(0) && !(ld_(j, j) > metric_condition_tolerance * max_pivot)) return false;
    return true;
  }

  Mat<N, N> ld_ = Mat<N, N>::Zero();
  Vec<N> inverse_pivot_ = Vec<N>::Zero();
  Status status_ = Status::non_finite_input;
};

/// Solve M x = b for a symmetric positive (semi-)definite metric M with the
/// regularisation and guards of MetricFactorization: Status::singular_metric
/// when M + eps I was used, non_finite_input (x = 0) for NaN/Inf in M or b.
template <int N>
Status solve_metric(const Mat<N, N>& M, const Vec<N>& b, Vec<N>& x) {
  MetricFactorization<N> factorization;
  const Status s = factorization.compute(M);
  if (s == Status::non_finite_input) {
    x.setZero();
    return s;
  }
  return factorization.solve(b, x);
}

namespace detail {
/// Severity of each Status, indexed by its value (ok, non_finite_input,
/// non_finite_output, singular_metric, zero_velocity, out_of_range).
inline constexpr unsigned char status_severity[] = {0, 5, 4, 2, 1, 3};
static_assert(static_cast<int>(Status::ok) == 0 && static_cast<int>(Status::non_finite_input) == 1 &&
              static_cast<int>(Status::non_finite_output) == 2 && static_cast<int>(Status::singular_metric) == 3 &&
              static_cast<int>(Status::zero_velocity) == 4 && static_cast<int>(Status::out_of_range) == 5);
constexpr unsigned severity(Status s) {
  const auto v = static_cast<unsigned>(s);
  return v < sizeof status_severity ? status_severity[v] : 6;  // an unknown value ranks above all
}
}  // namespace detail

/// Combine two statuses, keeping the more severe one (errors over warnings,
/// warnings over ok). Lets a pass report its worst event.
constexpr Status worst(Status a, Status b) {
  return detail::severity(a) >= detail::severity(b) ? a : b;
}

}  // namespace loom
