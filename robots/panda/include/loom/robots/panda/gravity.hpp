#pragma once
// The joint torques that hold the Panda against gravity: tau_g(q) = dV/dq for the
// potential V = -sum_i m_i g . c_i(q) of its links and the hand,
//
//   tau_g = -sum_i m_i J_ci(q)^T g,   J_ci column j = z_j x (c_i - p_j) for j <= i,
//
// with c_i the centre of mass of body i in base coordinates and g = (0, 0, -9.81)
// m/s^2. For a controller that commands joint torques or impedances (MIT-mode
// actuators: tau = kp (q_des - q) + kd (qd_des - qd) + tau_ff), tau_ff = tau_g(q_des)
// holds the arm where the stiffness alone would let it sag by tau_g / kp.
//
// Masses and centres of mass: Gaz, Cognetti, Oliva, Robuffo Giordano, De Luca,
// "Dynamic Identification of the Franka Emika Panda Robot With Retrieval of Feasible
// Parameters Using Penalty-Based Optimization", IEEE RA-L 2019, Supplementary
// Material Tables VIII/IX (p-hat), centre of mass in DH frame i; link 1's centre
// of mass z, not identifiable there, -0.04762 m from franka_ros / MuJoCo
// Menagerie. The Franka Hand as libfranka's default load: 0.73 kg at
// (-0.01, 0, 0.03) m in the hand frame (frankaemika/docs getting_started.rst).
// The simulator (sim/dynamics) holds the same numbers with the inertia tensors;
// tests/sim/dynamics checks this closed form against its recursive Newton-Euler.
//
// Allocation-free, no exceptions; one forward pass of robots/panda kinematics.
#include <array>

#include "loom/core/scalar.hpp"
#include "loom/core/status.hpp"
#include "loom/robots/panda/kinematics.hpp"
#include "loom/robots/panda/model.hpp"

namespace loom::panda {

/// A body's mass and its centre of mass in the coordinates of the frame it is fixed to.
struct BodyMass {
  Frame frame = Frame::link1;
  double mass_kg = 0;
  std::array<double, 3> com_m{};
};

/// Links 1..7 (Gaz et al. 2019) and the hand (libfranka's default load), see above.
inline constexpr std::array<BodyMass, 8> body_masses{{
    {Frame::link1, 4.970684, {3.875e-03, 2.081e-03, -0.04762}},
    {Frame::link2, 0.646926, {-3.141e-03, -2.872e-02, 3.495e-03}},
    {Frame::link3, 3.228604, {2.7518e-02, 3.9252e-02, -6.6502e-02}},
    {Frame::link4, 3.587895, {-5.317e-02, 1.04419e-01, 2.7454e-02}},
    {Frame::link5, 1.225946, {-1.1953e-02, 4.1065e-02, -3.8437e-02}},
    {Frame::link6, 1.666555, {6.0149e-02, -1.4117e-02, -1.0517e-02}},
    {Frame::link7, 7.35522e-01, {1.0517e-02, -4.252e-03, 6.1597e-02}},
    {Frame::hand, 0.73, {-0.01, 0.0, 0.03}},
}};

/// Standard gravity, m/s^2, along -z of the base.
inline constexpr double standard_gravity_m_s2 = 9.81;

/// tau_g(q) into `tau` (Nm per joint). Uses `data` for the forward pass; non_finite_input
/// (and tau untouched) for a NaN/Inf q.
Status gravity_torque(const PandaModel& model, PandaKinematicsData<Scalar>& data, const Vec<dof>& q,
                      Vec<dof>& tau);

}  // namespace loom::panda
