// Core's heap audit (tests/audit): explicit instantiations of the spec algebra
// and the metric solve for the dimensions loom's robots use (1-D barriers, 2-D
// particle, 3-D planar arm and Cartesian points, 7-D Panda), so that the audit
// inspects the maths that runs in the control loop.
#include "loom/core/linalg.hpp"
#include "loom/core/maps.hpp"
#include "loom/core/spec.hpp"

namespace loom {

#define LOOM_INSTANTIATE_DIM(N)                                                \
  template struct NaturalSpec<N>;                                              \
  template struct PolicySpec<N>;                                               \
  template class MetricFactorization<N>;                                       \
  template Status solve_metric<N>(const Mat<N, N>&, const Vec<N>&, Vec<N>&);   \
  template NaturalSpec<N> operator+<N>(NaturalSpec<N>, const NaturalSpec<N>&); \
  template PolicySpec<N> operator+<N>(PolicySpec<N>, const PolicySpec<N>&);

LOOM_INSTANTIATE_DIM(1)
LOOM_INSTANTIATE_DIM(2)
LOOM_INSTANTIATE_DIM(3)
LOOM_INSTANTIATE_DIM(7)

#define LOOM_INSTANTIATE_PULLBACK(N, D)                                                      \
  template NaturalSpec<D> pullback<N, D>(const NaturalSpec<N>&, const TaskState<N, D>&);     \
  template PolicySpec<D> pullback<N, D>(const PolicySpec<N>&, const TaskState<N, D>&);       \
  template PolicySpec<D> pullback_force<N, D>(const PolicySpec<N>&, const TaskState<N, D>&); \
  template TaskState<N, D> compose<N, N, D>(const TaskState<N, N>&, const TaskState<N, D>&);

LOOM_INSTANTIATE_PULLBACK(1, 2)
LOOM_INSTANTIATE_PULLBACK(1, 3)
LOOM_INSTANTIATE_PULLBACK(1, 7)
LOOM_INSTANTIATE_PULLBACK(2, 2)
LOOM_INSTANTIATE_PULLBACK(2, 3)
LOOM_INSTANTIATE_PULLBACK(3, 3)
LOOM_INSTANTIATE_PULLBACK(3, 7)
LOOM_INSTANTIATE_PULLBACK(7, 7)

template struct OffsetMap<2>;
template struct OffsetMap<3>;
template struct OffsetMap<7>;
template struct CircleDistanceMap<2>;
template struct CircleDistanceMap<3>;
template struct CoordinateLimitMap<2>;
template struct CoordinateLimitMap<3>;
template struct CoordinateLimitMap<7>;

}  // namespace loom
