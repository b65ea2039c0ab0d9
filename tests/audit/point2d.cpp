// Heap audit of robots/point2d: one step of the paper's particle fabric (evaluate + root solve).
#include "loom/core/integrators.hpp"
#include "loom/core/speed_control.hpp"
#include "loom/robots/point2d/particle_fabric.hpp"

namespace loom::audit {
Scalar point2d_step(const point2d::ParticleFabric& fabric, point2d::ParticleFabric::Data& data, Vec<2>& q,
                    Vec<2>& qd) {
  // the status is data.channels.status, which the solve reads (this is audited, not run)
  (void)euler_step(q, qd, Scalar(1e-3), [&](const Vec<2>& qq, const Vec<2>& vv) {
    (void)evaluate(fabric, data, qq, vv);
    return solve_with_damping(data.channels, vv, Scalar(0.5)).qdd;
  });
  return q.x();
}
}  // namespace loom::audit
