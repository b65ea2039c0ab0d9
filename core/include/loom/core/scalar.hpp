#pragma once
// The one scalar type of loom and the fixed-size Eigen aliases built on it.
// Architecture: "One scalar type. loom::Scalar is double by default and float by
// a build option (LOOM_SCALAR_FLOAT), for FPUs without double precision."
#include <Eigen/Core>

namespace loom {

#if defined(LOOM_SCALAR_FLOAT)
using Scalar = float;
#else
using Scalar = double;
#endif

/// Marks the small functions of the per-cycle path (term evaluations, 1-D
/// pullbacks) that belong inlined into their caller: there the TermEval they
/// return stays in registers and the checks the caller repeats fold away.
/// Compilers at -O2 call functions of this size otherwise (about 70
/// instructions of work behind a call and a 48-byte result in memory).
#if defined(__GNUC__)
#define LOOM_INLINE inline __attribute__((always_inline))
#else
#define LOOM_INLINE inline
#endif

/// Fixed-size column vector of dimension N (never Eigen::Dynamic).
template <int N, typename S = Scalar>
using Vec = Eigen::Matrix<S, N, 1>;

/// Fixed-size R x C matrix (never Eigen::Dynamic).
template <int R, int C, typename S = Scalar>
using Mat = Eigen::Matrix<S, R, C>;

}  // namespace loom
