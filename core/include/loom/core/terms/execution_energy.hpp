#pragma once
// Execution energy for speed control (paper, "Execution and algorithms" and
// appendix "Experiments": L_ex = qd'qd / v_d). In general
//   L_ex = 1/2 xd' G xd / scale  with a constant G:  M = G / scale, f = 0.
// With G = I and scale = v_d / 2 this is the paper's qd'qd / v_d, whose value
// at speed |qd| = v_d is v_d: the desired execution energy is then v_d itself.
#include "loom/core/numeric.hpp"
#include "loom/core/terms/term.hpp"

namespace loom {

template <int N>
struct ExecutionEnergy {
  static constexpr int dim = N;
  struct Params {
    Mat<N, N> G = Mat<N, N>::Identity();
    Scalar scale = Scalar(1);
  };
  Params params{};

  /// The paper's L_ex = xd'xd / v_d.
  static ExecutionEnergy for_desired_speed(Scalar v_d) {
    ExecutionEnergy e;
    e.params.scale = v_d / Scalar(2);
    return e;
  }

  TermRole role() const { return TermRole::execution; }

  Scalar energy(const Vec<N>&, const Vec<N>& xd) const {
    return Scalar(0.5) * xd.dot(params.G * xd) / params.scale;
  }

  LOOM_INLINE TermEval<N> evaluate(const Vec<N>& x, const Vec<N>& xd) const {
    TermEval<N> e;
    if (!all_finite(x) || !all_finite(xd)) {
      e.status = Status::non_finite_input;
      return e;
    }
    e.M = params.G / params.scale;
    e.L = Scalar(0.5) * xd.dot(e.M * xd);
    if (!all_finite(e.M)) {
      e = TermEval<N>{};
      e.status = Status::non_finite_output;
    }
    return e;
  }
};

}  // namespace loom
