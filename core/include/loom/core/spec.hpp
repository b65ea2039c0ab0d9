#pragma once
// Specs: the two constituent forms of a fabric term (paper, section "Geometric
// fabrics"): the natural energy spec (M_e, f_e) meaning M_e xdd + f_e = 0, and
// the policy spec [M_e, pi] meaning "accelerate with pi, prioritised by M_e".
// Summation and pullback through a task map x = phi(q), xd = J qd,
// xdd = J qdd + Jdot qd, follow the RMP algebra (Ratliff et al. 2018).
#include "loom/core/linalg.hpp"
#include "loom/core/numeric.hpp"
#include "loom/core/scalar.hpp"
#include "loom/core/status.hpp"
#include "loom/core/task_map.hpp"

namespace loom {

/// Natural form (M, f): the differential equation M xdd + f = 0.
template <int N>
struct NaturalSpec {
  static constexpr int dim = N;
  Mat<N, N> M = Mat<N, N>::Zero();
  Vec<N> f = Vec<N>::Zero();

  static NaturalSpec zero() { return NaturalSpec{}; }
  void set_zero() {
    M.setZero();
    f.setZero();
  }
  NaturalSpec& operator+=(const NaturalSpec& o) {
    M += o.M;
    f += o.f;
    return *this;
  }
};

/// Policy form [M, pi], stored as (M, M pi) so that a sum of specs is a plain
/// addition of both members: sum_i [M_i, pi_i] = [sum M_i, (sum M_i)^-1 sum M_i pi_i],
/// the metric-weighted average of the parts (paper, "Concrete design tools").
template <int N>
struct PolicySpec {
  static constexpr int dim = N;
  Mat<N, N> M = Mat<N, N>::Zero();
  Vec<N> Mpi = Vec<N>::Zero();

  static PolicySpec zero() { return PolicySpec{}; }
  /// [M, pi] from a metric and a policy.
  static PolicySpec from_policy(const Mat<N, N>& metric, const Vec<N>& pi) {
    PolicySpec s;
    s.M = metric;
    s.Mpi.noalias() = metric * pi;
    return s;
  }
  void set_zero() {
    M.setZero();
    Mpi.setZero();
  }
  PolicySpec& operator+=(const PolicySpec& o) {
    M += o.M;
    Mpi += o.Mpi;
    return *this;
  }
  /// The policy pi = M^-1 (M pi), solved with solve_metric (regularised when M
  /// is singular: then Status::singular_metric).
  Status policy(Vec<N>& pi) const { return solve_metric(M, Mpi, pi); }
};

/// A policy channel at the root: the sum of its terms' M pi, pulled back
/// (fabric.hpp). Every policy channel is prioritised by the energy channel's
/// metric M_e -- the root solve takes pi = M_e^-1 (sum M pi), speed_control.hpp
/// -- so a channel keeps no metric of its own.
template <int N>
struct PolicyChannel {
  static constexpr int dim = N;
  Vec<N> Mpi = Vec<N>::Zero();
  void set_zero() { Mpi.setZero(); }
};

template <int N>
NaturalSpec<N> operator+(NaturalSpec<N> a, const NaturalSpec<N>& b) {
  a += b;
  return a;
}

template <int N>
PolicySpec<N> operator+(PolicySpec<N> a, const PolicySpec<N>& b) {
  a += b;
  return a;
}

/// Pullback of a natural spec through the map whose state is `s`:
///   M xdd + f = 0 with xdd = J qdd + Jdot qd  =>  (J'M J) qdd + J'(f + M Jdot qd) = 0
/// (least-squares / metric-weighted projection, as in RMPflow).
template <int N, int D>
NaturalSpec<D> pullback(const NaturalSpec<N>& spec, const TaskState<N, D>& s) {
  NaturalSpec<D> out;
  const Mat<D, N> JtM = s.J.transpose() * spec.M;
  out.M.noalias() = JtM * s.J;
  out.f.noalias() = s.J.transpose() * spec.f;
  out.f.noalias() += JtM * s.Jdot_qd;
  return out;
}

/// Pullback of a policy spec: [M, pi] is the natural spec (M, -M pi), so
///   [J'M J, pi_root] with (J'M J) pi_root = J'M (pi - Jdot qd),
/// i.e. Mpi_root = J'(Mpi - M Jdot qd).
template <int N, int D>
PolicySpec<D> pullback(const PolicySpec<N>& spec, const TaskState<N, D>& s) {
  PolicySpec<D> out;
  const Mat<D, N> JtM = s.J.transpose() * spec.M;
  out.M.noalias() = JtM * s.J;
  out.Mpi.noalias() = s.J.transpose() * spec.Mpi;
  out.Mpi.noalias() -= JtM * s.Jdot_qd;
  return out;
}

/// Pullback of a forcing spec [M_f, pi_f] as a force: -d psi/dx = M_f pi_f is a
/// covector and pulls back as -d psi/dq = J'(M_f pi_f), with no Jdot qd term.
/// The curvature of the task map is already in the geometry and energy
/// channels; putting it here a second time would make the forcing channel do
/// work beyond -d psi/dq and break the energy decrease of the paper's
/// eq. SystemEnergyDecrease (the tests prove H_e + psi decreases).
template <int N, int D>
PolicySpec<D> pullback_force(const PolicySpec<N>& spec, const TaskState<N, D>& s) {
  PolicySpec<D> out;
  out.M.noalias() = s.J.transpose() * spec.M * s.J;
  out.Mpi.noalias() = s.J.transpose() * spec.Mpi;
  return out;
}

/// A symmetric D x D matrix summed as its lower triangle: D (D + 1) / 2
/// numbers, entry (i, j) with j <= i at i (i + 1) / 2 + j. Half the additions
/// of a full matrix while many pulled-back metrics are summed (RootChannelBatch
/// in fabric.hpp); add_to() adds it onto a full matrix, mirrored.
template <int D>
struct SymmetricSum {
  static constexpr int size = D * (D + 1) / 2;
  Scalar lower[size] = {};

  void set_zero() {
    for (Scalar& v : lower) v = Scalar(0);
  }
  Scalar& operator()(int i, int j) { return lower[i * (i + 1) / 2 + j]; }  ///< j <= i
  Scalar operator()(int i, int j) const { return lower[i * (i + 1) / 2 + j]; }
  void add_to(Mat<D, D>& a) const {
#pragma GCC unroll 8
    for (int i = 0; i < D; ++i) {
      a(i, i) += (*this)(i, i);
#pragma GCC unroll 8
      for (int j = 0; j < i; ++j) {
        a(i, j) += (*this)(i, j);
        a(j, i) += (*this)(i, j);
      }
    }
  }
};

// ---- In-place pullbacks, by the structure of the task state ----------------
// What accumulate() (fabric.hpp) uses: each adds onto a root quantity without
// forming the pulled-back spec as a temporary, and the structured states
// (CoordinateTaskState: J = sign e_i'; IdentityTaskState: J = I) skip the
// products with J altogether. The algebra is the one of pullback() above:
//   metric  J'M J,   covector  J'v,   bias  M Jdot qd.

/// a += J'M J. The product is symmetric (M is): each entry on and below the
/// diagonal is computed once, from J'M, and added on both sides.
template <int N, int D>
void add_pulled_metric(Mat<D, D>& a, const Mat<N, N>& M, const TaskState<N, D>& s) {
  Mat<D, N> JtM;
  JtM.noalias() = s.J.transpose() * M;
#pragma GCC unroll 8
  for (int j = 0; j < D; ++j) {
    a(j, j) += JtM.row(j).dot(s.J.col(j));
#pragma GCC unroll 8
    for (int i = j + 1; i < D; ++i) {
      const Scalar g = JtM.row(i).dot(s.J.col(j));
      a(i, j) += g;
      a(j, i) += g;
    }
  }
}
template <int D>
void add_pulled_metric(Mat<D, D>& a, const Mat<1, 1>& M, const CoordinateTaskState<D>& s) {
  // sign^2 = 1: the term's metric lands on one diagonal entry.
  a(s.index, s.index) += M(0, 0);
}
template <int D>
void add_pulled_metric(Mat<D, D>& a, const Mat<D, D>& M, const IdentityTaskState<D>&) {
  a += M;
}

/// a += J'(g I)J = g J'J: the pullback of an isotropic metric (same products
/// as add_pulled_metric with M = g I, without the zeros of M).
template <int N, int D>
void add_pulled_isotropic_metric(Mat<D, D>& a, Scalar g, const TaskState<N, D>& s) {
#pragma GCC unroll 8
  for (int j = 0; j < D; ++j) {
    const Vec<N> gJ = g * s.J.col(j);
    a(j, j) += gJ.dot(s.J.col(j));
#pragma GCC unroll 8
    for (int i = j + 1; i < D; ++i) {
      const Scalar v = gJ.dot(s.J.col(i));
      a(i, j) += v;
      a(j, i) += v;
    }
  }
}
template <int D>
void add_pulled_isotropic_metric(Mat<D, D>& a, Scalar g, const CoordinateTaskState<D>& s) {
  a(s.index, s.index) += g;
}
template <int D>
void add_pulled_isotropic_metric(Mat<D, D>& a, Scalar g, const IdentityTaskState<D>&) {
  a.diagonal().array() += g;
}

/// The same pullbacks into a SymmetricSum: only the entries on and below the diagonal.
template <int N, int D>
void add_pulled_metric(SymmetricSum<D>& a, const Mat<N, N>& M, const TaskState<N, D>& s) {
  Mat<D, N> JtM;
  JtM.noalias() = s.J.transpose() * M;
#pragma GCC unroll 8
  for (int i = 0; i < D; ++i)
#pragma GCC unroll 8
    for (int j = 0; j <= i; ++j) a(i, j) += JtM.row(i).dot(s.J.col(j));
}
template <int D>
void add_pulled_metric(SymmetricSum<D>& a, const Mat<1, 1>& M, const CoordinateTaskState<D>& s) {
  a(s.index, s.index) += M(0, 0);
}
template <int D>
void add_pulled_metric(SymmetricSum<D>& a, const Mat<D, D>& M, const IdentityTaskState<D>&) {
  for (int i = 0; i < D; ++i)
    for (int j = 0; j <= i; ++j) a(i, j) += M(i, j);
}
template <int N, int D>
void add_pulled_isotropic_metric(SymmetricSum<D>& a, Scalar g, const TaskState<N, D>& s) {
#pragma GCC unroll 8
  for (int i = 0; i < D; ++i) {
    const Vec<N> gJ = g * s.J.col(i);
#pragma GCC unroll 8
    for (int j = 0; j <= i; ++j) a(i, j) += gJ.dot(s.J.col(j));
  }
}
template <int D>
void add_pulled_isotropic_metric(SymmetricSum<D>& a, Scalar g, const CoordinateTaskState<D>& s) {
  a(s.index, s.index) += g;
}
template <int D>
void add_pulled_isotropic_metric(SymmetricSum<D>& a, Scalar g, const IdentityTaskState<D>&) {
  for (int i = 0; i < D; ++i) a(i, i) += g;
}

/// out += J'v.
template <int N, int D>
void add_pulled_covector(Vec<D>& out, const Vec<N>& v, const TaskState<N, D>& s) {
  out.noalias() += s.J.transpose() * v;
}
template <int D>
void add_pulled_covector(Vec<D>& out, const Vec<1>& v, const CoordinateTaskState<D>& s) {
  out(s.index) += s.sign * v(0);
}
template <int D>
void add_pulled_covector(Vec<D>& out, const Vec<D>& v, const IdentityTaskState<D>&) {
  out += v;
}

/// M Jdot qd in the task space (zero for the structured states).
template <int N, int D>
Vec<N> metric_bias(const Mat<N, N>& M, const TaskState<N, D>& s) {
  return M * s.Jdot_qd;
}
template <int D>
Vec<1> metric_bias(const Mat<1, 1>&, const CoordinateTaskState<D>&) {
  return Vec<1>::Zero();
}
template <int D>
Vec<D> metric_bias(const Mat<D, D>&, const IdentityTaskState<D>&) {
  return Vec<D>::Zero();
}

/// g Jdot qd: metric_bias of an isotropic metric g I.
template <int N, int D>
Vec<N> isotropic_metric_bias(Scalar g, const TaskState<N, D>& s) {
  return g * s.Jdot_qd;
}
template <int D>
Vec<1> isotropic_metric_bias(Scalar, const CoordinateTaskState<D>&) {
  return Vec<1>::Zero();
}
template <int D>
Vec<D> isotropic_metric_bias(Scalar, const IdentityTaskState<D>&) {
  return Vec<D>::Zero();
}

/// Whether the state's Jacobian and bias are finite (structured states: by construction).
template <int N, int D>
bool state_derivatives_finite(const TaskState<N, D>& s) {
  return all_finite(s.J) && all_finite(s.Jdot_qd);
}
template <int D>
bool state_derivatives_finite(const CoordinateTaskState<D>& s) {
  return s.index >= 0 && s.index < D && (s.sign == Scalar(1) || s.sign == Scalar(-1));
}
template <int D>
bool state_derivatives_finite(const IdentityTaskState<D>&) {
  return true;
}

}  // namespace loom
