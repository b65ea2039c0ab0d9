// Core's heap audit (tests/audit): explicit instantiations of the root solve (energization, speed control) for
// the root dimensions loom's robots use (core_specs.cpp).
#include "loom/core/speed_control.hpp"

namespace loom {

#define LOOM_INSTANTIATE_ROOT(D)                                                                             \
  template Scalar energization_coefficient<D>(const Mat<D, D>&, const Vec<D>&, const Vec<D>&, const Vec<D>&, \
                                              Status&);                                                      \
  template RootSolveResult<D> solve_with_speed_control<D>(const RootChannels<D>&, const Vec<D>&, Scalar,     \
                                                          const SpeedControlParams&);                        \
  template RootSolveResult<D> solve_with_damping<D>(const RootChannels<D>&, const Vec<D>&, Scalar);          \
  template RootSolveResult<D> solve_energized<D>(const RootChannels<D>&, const Vec<D>&);

LOOM_INSTANTIATE_ROOT(2)
LOOM_INSTANTIATE_ROOT(3)
LOOM_INSTANTIATE_ROOT(7)

}  // namespace loom
