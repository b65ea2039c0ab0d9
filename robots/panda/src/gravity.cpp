#include "loom/robots/panda/gravity.hpp"

namespace loom::panda {

Status gravity_torque(const PandaModel& model, PandaKinematicsData<Scalar>& data, const Vec<dof>& q,
                      Vec<dof>& tau) {
  if (const Status s = forward_kinematics(model, data, q); s != Status::ok) return s;
  Vec<dof> t = Vec<dof>::Zero();
  const Vec3<Scalar> up(0, 0, Scalar(standard_gravity_m_s2));  // -g
  for (const BodyMass& b : body_masses) {
    const PointOnFrame<Scalar> com{b.frame, Vec3<Scalar>(Scalar(b.com_m[0]), Scalar(b.com_m[1]), Scalar(b.com_m[2]))};
    const Vec3<Scalar> c = point_position(data, com);
    const Vec3<Scalar> weight = Scalar(b.mass_kg) * up;  // m_i (-g)
    // J_ci^T (m_i (-g)): column j is z_j x (c - p_j) for the joints that move the body.
    const int n = moving_joint_count(b.frame);
    for (int j = 1; j <= n; ++j) t(j - 1) += data.rotation[j].col(2).cross(c - data.position_m[j]).dot(weight);
  }
  tau = t;
  return Status::ok;
}

}  // namespace loom::panda
