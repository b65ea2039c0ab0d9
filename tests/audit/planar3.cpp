// Heap audit of robots/planar3: the paper's planar arm fabric with one obstacle, built and
// evaluated with speed control at the root.
#include "loom/core/core.hpp"
#include "loom/robots/planar3/planar_fabric.hpp"

namespace loom::audit {
planar3::PlanarFabric<1> planar3_fabric(const planar3::PlanarScene<1>& scene, const planar3::PlanarFabricParams& p) {
  return planar3::make_planar_fabric(scene, p);
}
Vec<3> planar3_cycle(const planar3::PlanarFabric<1>& fabric, planar3::PlanarFabric<1>::Data& data,
                     const SpeedControlParams& p, const Vec<3>& q, const Vec<3>& qd) {
  // the status is data.channels.status, which the solve reads (this is audited, not run)
  (void)evaluate(fabric, data, q, qd);
  return solve_with_speed_control(data.channels, qd, std::get<0>(data.states).x.norm(), p).qdd;
}
}  // namespace loom::audit
