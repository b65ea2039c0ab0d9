// Core's heap audit (tests/audit): explicit instantiations of the fabric terms and of accumulate() for the
// dimensions loom's robots use (core_specs.cpp).
#include "loom/core/fabric.hpp"
#include "loom/core/terms.hpp"

namespace loom {

template struct AttractorTerm<2>;
template struct AttractorTerm<3>;
template struct DefaultConfigTerm<2>;
template struct DefaultConfigTerm<3>;
template struct DefaultConfigTerm<7>;
template struct ExecutionEnergy<2>;
template struct ExecutionEnergy<3>;
template struct ExecutionEnergy<7>;

template struct RootChannels<2>;
template struct RootChannels<3>;
template struct RootChannels<7>;
template struct RootChannelBatch<7>;
template Status accumulate<RootChannelBatch<7>, TaskState<1, 7>, CircleRepulsionTerm>(
    RootChannelBatch<7>&, const TaskState<1, 7>&, const CircleRepulsionTerm&);

#define LOOM_INSTANTIATE_ACCUMULATE(N, D, TERM)                                        \
  template Status accumulate<RootChannels<D>, TaskState<N, D>, TERM>(RootChannels<D>&, \
                                                                     const TaskState<N, D>&, const TERM&);
#define LOOM_INSTANTIATE_ACCUMULATE_STATE(STATE, D, TERM) \
  template Status accumulate<RootChannels<D>, STATE<D>, TERM>(RootChannels<D>&, const STATE<D>&, const TERM&);

LOOM_INSTANTIATE_ACCUMULATE(1, 2, CircleRepulsionTerm)
LOOM_INSTANTIATE_ACCUMULATE(1, 3, CircleRepulsionTerm)
LOOM_INSTANTIATE_ACCUMULATE(1, 7, CircleRepulsionTerm)
LOOM_INSTANTIATE_ACCUMULATE(1, 3, JointLimitTerm)
LOOM_INSTANTIATE_ACCUMULATE(1, 7, JointLimitTerm)
LOOM_INSTANTIATE_ACCUMULATE(2, 2, AttractorTerm<2>)
LOOM_INSTANTIATE_ACCUMULATE(2, 3, AttractorTerm<2>)
LOOM_INSTANTIATE_ACCUMULATE(3, 7, AttractorTerm<3>)
LOOM_INSTANTIATE_ACCUMULATE(3, 3, DefaultConfigTerm<3>)
LOOM_INSTANTIATE_ACCUMULATE(7, 7, DefaultConfigTerm<7>)
LOOM_INSTANTIATE_ACCUMULATE(2, 2, ExecutionEnergy<2>)
LOOM_INSTANTIATE_ACCUMULATE(2, 3, ExecutionEnergy<2>)
LOOM_INSTANTIATE_ACCUMULATE(3, 7, ExecutionEnergy<3>)
LOOM_INSTANTIATE_ACCUMULATE_STATE(CoordinateTaskState, 3, JointLimitTerm)
LOOM_INSTANTIATE_ACCUMULATE_STATE(CoordinateTaskState, 7, JointLimitTerm)
LOOM_INSTANTIATE_ACCUMULATE_STATE(IdentityTaskState, 3, DefaultConfigTerm<3>)
LOOM_INSTANTIATE_ACCUMULATE_STATE(IdentityTaskState, 7, DefaultConfigTerm<7>)
LOOM_INSTANTIATE_ACCUMULATE_STATE(IdentityTaskState, 3, ExecutionEnergy<3>)
LOOM_INSTANTIATE_ACCUMULATE_STATE(IdentityTaskState, 7, ExecutionEnergy<7>)

}  // namespace loom
