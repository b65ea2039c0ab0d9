#include "loom/sim/dynamics/panda_model.hpp"

#include <cmath>

namespace loom::sim::dynamics {
namespace {
constexpr Scalar half_pi = Scalar(1.5707963267948966);

RigidBodyInertia make_inertia(Scalar m, Scalar cx, Scalar cy, Scalar cz, Scalar ixx, Scalar iyy, Scalar izz,
                              Scalar ixy, Scalar ixz, Scalar iyz) {
  RigidBodyInertia b;
  b.mass = m;
  b.com = Vec3(cx, cy, cz);
  b.inertia_about_com << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  return b;
}
}  // namespace

// frankaemika/docs control_parameters.rst, "Denavit-Hartenberg parameters".
const std::array<DhRow, dof> dh_table = {{
    {0, Scalar(0.333), 0},
    {0, 0, -half_pi},
    {0, Scalar(0.316), half_pi},
    {Scalar(0.0825), 0, half_pi},
    {Scalar(-0.0825), Scalar(0.384), -half_pi},
    {0, 0, half_pi},
    {Scalar(0.088), 0, half_pi},
}};

// Gaz et al. RA-L 2019 Supplementary Material, Tables VIII and IX (p-hat):
// mass, CoM (x y z), inertia (xx yy zz xy xz yz). Link 1 CoM z from franka_ros.
const std::array<RigidBodyInertia, dof> gaz2019_link_inertia = {
    make_inertia(4.970684, 3.875e-03, 2.081e-03, -0.04762, 7.0337e-01, 7.0661e-01, 9.1170e-03, -1.3900e-04,
                 6.7720e-03, 1.9169e-02),
    make_inertia(0.646926, -3.141e-03, -2.872e-02, 3.495e-03, 7.9620e-03, 2.8110e-02, 2.5995e-02, -3.9250e-03,
                 1.0254e-02, 7.0400e-04),
    make_inertia(3.228604, 2.7518e-02, 3.9252e-02, -6.6502e-02, 3.7242e-02, 3.6155e-02, 1.0830e-02,
                 -4.7610e-03, -1.1396e-02, -1.2805e-02),
    make_inertia(3.587895, -5.317e-02, 1.04419e-01, 2.7454e-02, 2.5853e-02, 1.9552e-02, 2.8323e-02,
                 7.7960e-03, -1.3320e-03, 8.6410e-03),
    make_inertia(1.225946, -1.1953e-02, 4.1065e-02, -3.8437e-02, 3.5549e-02, 2.9474e-02, 8.6270e-03,
                 -2.1170e-03, -4.0370e-03, 2.2900e-04),
    make_inertia(1.666555, 6.0149e-02, -1.4117e-02, -1.0517e-02, 1.9640e-03, 4.3540e-03, 5.4330e-03,
                 1.0900e-04, -1.1580e-03, 3.4100e-04),
    make_inertia(7.35522e-01, 1.0517e-02, -4.252e-03, 6.1597e-02, 1.2516e-02, 1.0027e-02, 4.8150e-03,
                 -4.2800e-04, -1.1960e-03, -7.4100e-04),
};

// Gaz et al. RA-L 2019 Supplementary Material, Table I (phi1 Nm, phi2 s/rad, phi3 rad/s).
const std::array<JointFriction, dof> gaz2019_friction = {{
    {Scalar(0.54615), Scalar(5.1181), Scalar(0.039533)},
    {Scalar(0.87224), Scalar(9.0657), Scalar(0.025882)},
    {Scalar(0.64068), Scalar(10.136), Scalar(-0.04607)},
    {Scalar(1.2794), Scalar(5.5903), Scalar(0.036194)},
    {Scalar(0.83904), Scalar(8.3469), Scalar(0.026226)},
    {Scalar(0.30301), Scalar(17.133), Scalar(-0.021047)},
    {Scalar(0.56489), Scalar(10.336), Scalar(0.0035526)},
}};

RigidBodyInertia franka_hand_inertia() {
  // libfranka default Franka Hand load (frankaemika/docs getting_started.rst m_ee, F_x_Cee, I_ee),
  // placed in the hand frame as franka_ros and MuJoCo Menagerie do.
  return make_inertia(0.73, -0.01, 0, 0.03, 0.001, 0.0025, 0.0017, 0, 0, 0);
}

RigidTransform link7_to_hand() {
  const Scalar c = std::cos(-half_pi / 2), s = std::sin(-half_pi / 2);
  RigidTransform t;
  t.rotation << c, -s, 0, s, c, 0, 0, 0, 1;
  t.translation = Vec3(0, 0, flange_offset_m);
  return t;
}

RigidTransform craig_placement(const DhRow& row) {
  const Scalar ca = std::cos(row.alpha), sa = std::sin(row.alpha);
  RigidTransform t;
  t.rotation << 1, 0, 0, 0, ca, -sa, 0, sa, ca;
  t.translation = Vec3(row.a, -sa * row.d, ca * row.d);
  return t;
}

Model make_model(const ModelOptions& options) {
  Model m;
  for (int i = 0; i < dof; ++i) {
    m.joint_placement[i] = craig_placement(dh_table[i]);
    m.link_inertia[i] = gaz2019_link_inertia[i];
    m.friction[i] = gaz2019_friction[i];
  }
  if (options.with_hand) {
    const RigidTransform hand = link7_to_hand();
    m.link_inertia[6] = combine(m.link_inertia[6], franka_hand_inertia(), hand.rotation, hand.translation);
  }
  m.friction_enabled = options.friction;
  m.gravity = Vec3(0, 0, options.gravity_z);
  return m;
}

}  // namespace loom::sim::dynamics
