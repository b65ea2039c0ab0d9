#pragma once
// Rigid-body dynamics of a serial chain of N revolute joints, compile-time sized
// and allocation-free: recursive Newton-Euler (inverse dynamics), the composite-
// rigid-body mass matrix and the articulated-body algorithm (forward dynamics),
// all from Featherstone, "Rigid Body Dynamics Algorithms" (2008), tables 5.1,
// 6.2 and 7.1. As in Pinocchio, the immutable model (SerialChainModel) is
// separate from the scratch buffers (SerialChainData); every algorithm is a free
// function of (const Model&, Data&, inputs) and writes its result into Data.
//
// Joint i rotates about the z axis of link frame i. Link frame i is reached from
// link frame i-1 by a fixed transform and then RotZ(q_i): this is the Craig
// (modified DH) convention of the Franka docs, ^{i-1}T_i = RotX(alpha) TransX(a)
// RotZ(theta) TransZ(d) = [RotX(alpha) TransX(a) TransZ(d)] RotZ(theta) because
// RotZ and TransZ commute.
#include <array>
#include <cmath>
#include <type_traits>

#include "loom/sim/dynamics/spatial.hpp"

namespace loom::sim::dynamics {

/// A joint-space vector in a parameter position that does not take part in template
/// argument deduction, so Eigen expressions (Vec<N>::Zero(), a + b) can be passed directly.
template <int N>
using JointVec = std::type_identity_t<Vec<N>>;

/// Pose of frame B in frame A: p_A = rotation * p_B + translation.
struct RigidTransform {
  Mat3 rotation = Mat3::Identity();
  Vec3 translation = Vec3::Zero();
};

/// Gaz et al. 2019 smooth friction model for one joint (Supplementary Material,
/// Table I): tau_f = phi1 / (1 + exp(-phi2 (qd + phi3))) - phi1 / (1 + exp(-phi2 phi3)),
/// zero at qd = 0. Units: phi1 Nm, phi2 s/rad, phi3 rad/s.
struct JointFriction {
  Scalar phi1 = 0;
  Scalar phi2 = 0;
  Scalar phi3 = 0;
  Scalar torque(Scalar qd) const {
    if (phi1 == 0) return 0;
    return phi1 / (1 + std::exp(-phi2 * (qd + phi3))) - phi1 / (1 + std::exp(-phi2 * phi3));
  }
};

template <int N>
struct SerialChainModel {
  static constexpr int dof = N;
  /// Fixed part of the transform from link frame i-1 (base for i = 0) to link frame i, before RotZ(q_i).
  std::array<RigidTransform, N> joint_placement{};
  /// Inertia of link i in link frame i (payloads already merged in).
  std::array<RigidBodyInertia, N> link_inertia{};
  /// Reflected rotor inertia added to the diagonal of the mass matrix (kg m^2); 0 if unknown.
  Vec<N> rotor_inertia = Vec<N>::Zero();
  /// Joint friction; applied only when friction_enabled.
  std::array<JointFriction, N> friction{};
  bool friction_enabled = false;
  /// Gravitational acceleration in base coordinates (m/s^2).
  Vec3 gravity = Vec3(0, 0, Scalar(-9.81));
};

/// Scratch buffers of the algorithms and their outputs. Sized once at compile time.
template <int N>
struct SerialChainData {
  std::array<SpatialTransform, N> parent_to_link{};  ///< X_i(q): link i-1 -> link i
  std::array<Vec6, N> velocity{};                    ///< spatial velocity of link i, link coordinates
  std::array<Vec6, N> acceleration{};
  std::array<Vec6, N> force{};
  std::array<Vec6, N> velocity_product{};     ///< c_i = v_i x S qd_i
  std::array<Mat6, N> articulated_inertia{};  ///< IA_i (ABA) / composite inertia Ic_i (CRBA)
  std::array<Vec6, N> bias_force{};           ///< pA_i
  std::array<Vec6, N> u_vector{};             ///< U_i = IA_i S
  Vec<N> d_inverse = Vec<N>::Zero();
  Vec<N> u_scalar = Vec<N>::Zero();
  std::array<RigidTransform, N> link_pose{};  ///< base_T_link_i (forward kinematics)

  Vec<N> tau = Vec<N>::Zero();         ///< output of rnea()
  Mat<N, N> mass = Mat<N, N>::Zero();  ///< output of crba()
  Vec<N> qdd = Vec<N>::Zero();         ///< output of aba()
};

namespace detail {
inline Mat3 rot_z(Scalar q) {
  const Scalar c = std::cos(q), s = std::sin(q);
  Mat3 r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}
/// S = rotation about the local z axis: component 2 of [angular; linear].
constexpr int joint_axis = 2;
}  // namespace detail

/// Link transforms X_i(q) and link poses in the base frame.
template <int N>
void update_kinematics(const SerialChainModel<N>& model, SerialChainData<N>& data, const JointVec<N>& q) {
  for (int i = 0; i < N; ++i) {
    const RigidTransform& placement = model.joint_placement[i];
    const Mat3 parent_R_link = placement.rotation * detail::rot_z(q[i]);
    data.parent_to_link[i].rotation = parent_R_link.transpose();
    data.parent_to_link[i].origin = placement.translation;
    if (i == 0) {
      data.link_pose[i] = RigidTransform{parent_R_link, placement.translation};
    } else {
      const RigidTransform& p = data.link_pose[i - 1];
      data.link_pose[i] =
          RigidTransform{p.rotation * parent_R_link, p.translation + p.rotation * placement.translation};
    }
  }
}

/// Spatial acceleration of the base: -g makes gravity appear as a fictitious upward acceleration.
template <int N>
Vec6 base_acceleration(const SerialChainModel<N>& model, bool with_gravity) {
  Vec6 a0 = Vec6::Zero();
  if (with_gravity) a0.tail<3>() = -model.gravity;
  return a0;
}

/// Recursive Newton-Euler: tau = M(q) qdd + C(q, qd) qd + g(q) (gravity optional), into data.tau.
/// Rotor inertia is included (tau += rotor_inertia .* qdd); friction is not.
template <int N>
void rnea(const SerialChainModel<N>& model, SerialChainData<N>& data, const JointVec<N>& q,
          const JointVec<N>& qd, const JointVec<N>& qdd, bool with_gravity = true) {
  update_kinematics(model, data, q);
  const Vec6 a0 = base_acceleration(model, with_gravity);
  for (int i = 0; i < N; ++i) {
    const SpatialTransform& x = data.parent_to_link[i];
    Vec6 v = i == 0 ? Vec6::Zero() : x.apply_motion(data.velocity[i - 1]);
    Vec6 a = x.apply_motion(i == 0 ? a0 : data.acceleration[i - 1]);
    v[detail::joint_axis] += qd[i];
    Vec6 s_qd = Vec6::Zero();
    s_qd[detail::joint_axis] = qd[i];
    a += cross_motion(v, s_qd);
    a[detail::joint_axis] += qdd[i];
    data.velocity[i] = v;
    data.acceleration[i] = a;
    const RigidBodyInertia& inertia = model.link_inertia[i];
    data.force[i] = inertia.apply(a) + cross_force(v, inertia.apply(v));
  }
  for (int i = N - 1; i >= 0; --i) {
    data.tau[i] = data.force[i][detail::joint_axis] + model.rotor_inertia[i] * qdd[i];
    if (i > 0) data.force[i - 1] += data.parent_to_link[i].apply_transpose_force(data.force[i]);
  }
}

/// Composite-rigid-body algorithm: the joint-space mass matrix M(q) into data.mass.
template <int N>
void crba(const SerialChainModel<N>& model, SerialChainData<N>& data, const JointVec<N>& q) {
  update_kinematics(model, data, q);
  std::array<Mat6, N>& composite = data.articulated_inertia;
  std::array<Mat6, N> x{};
  for (int i = 0; i < N; ++i) {
    composite[i] = model.link_inertia[i].spatial_matrix();
    x[i] = data.parent_to_link[i].motion_matrix();
  }
  for (int i = N - 1; i >= 0; --i) {
    if (i > 0) composite[i - 1] += x[i].transpose() * composite[i] * x[i];
    Vec6 f = composite[i].col(detail::joint_axis);  // Ic_i S
    data.mass(i, i) = f[detail::joint_axis] + model.rotor_inertia[i];
    for (int j = i; j > 0; --j) {
      f = data.parent_to_link[j].apply_transpose_force(f);
      data.mass(i, j - 1) = f[detail::joint_axis];
      data.mass(j - 1, i) = f[detail::joint_axis];
    }
  }
}

/// Articulated-body algorithm: qdd = M^-1 (tau - C qd - g) into data.qdd. O(N), no matrix inverse.
template <int N>
void aba(const SerialChainModel<N>& model, SerialChainData<N>& data, const JointVec<N>& q,
         const JointVec<N>& qd, const JointVec<N>& tau, bool with_gravity = true) {
  update_kinematics(model, data, q);
  constexpr int k = detail::joint_axis;
  for (int i = 0; i < N; ++i) {
    const SpatialTransform& x = data.parent_to_link[i];
    Vec6 v = i == 0 ? Vec6::Zero() : x.apply_motion(data.velocity[i - 1]);
    v[k] += qd[i];
    Vec6 s_qd = Vec6::Zero();
    s_qd[k] = qd[i];
    data.velocity[i] = v;
    data.velocity_product[i] = i == 0 ? Vec6::Zero() : cross_motion(v, s_qd);
    data.articulated_inertia[i] = model.link_inertia[i].spatial_matrix();
    data.bias_force[i] = cross_force(v, model.link_inertia[i].apply(v));
  }
  for (int i = N - 1; i >= 0; --i) {
    const Mat6& ia = data.articulated_inertia[i];
    data.u_vector[i] = ia.col(k);
    const Scalar d = data.u_vector[i][k] + model.rotor_inertia[i];
    data.d_inverse[i] = 1 / d;
    data.u_scalar[i] = tau[i] - data.bias_force[i][k];
    if (i > 0) {
      const Mat6 ia_reduced = ia - data.u_vector[i] * data.u_vector[i].transpose() * data.d_inverse[i];
      const Vec6 pa = data.bias_force[i] + ia_reduced * data.velocity_product[i] +
                      data.u_vector[i] * (data.u_scalar[i] * data.d_inverse[i]);
      const Mat6 x = data.parent_to_link[i].motion_matrix();
      data.articulated_inertia[i - 1] += x.transpose() * ia_reduced * x;
      data.bias_force[i - 1] += data.parent_to_link[i].apply_transpose_force(pa);
    }
  }
  const Vec6 a0 = base_acceleration(model, with_gravity);
  for (int i = 0; i < N; ++i) {
    Vec6 a = data.parent_to_link[i].apply_motion(i == 0 ? a0 : data.acceleration[i - 1]) +
             data.velocity_product[i];
    data.qdd[i] = (data.u_scalar[i] - data.u_vector[i].dot(a)) * data.d_inverse[i];
    a[k] += data.qdd[i];
    data.acceleration[i] = a;
  }
}

/// Joint friction torques (zero if the model's friction is switched off).
template <int N>
Vec<N> friction_torque(const SerialChainModel<N>& model, const JointVec<N>& qd) {
  Vec<N> tau_f = Vec<N>::Zero();
  if (!model.friction_enabled) return tau_f;
  for (int i = 0; i < N; ++i) tau_f[i] = model.friction[i].torque(qd[i]);
  return tau_f;
}

struct ChainEnergy {
  Scalar kinetic = 0;
  Scalar potential = 0;
  Scalar total() const { return kinetic + potential; }
};

/// Kinetic energy 1/2 qd^T M qd (from link velocities, plus rotors) and potential energy
/// -sum m_i g . c_i (zero at the base origin).
template <int N>
ChainEnergy energy(const SerialChainModel<N>& model, SerialChainData<N>& data, const JointVec<N>& q,
                   const JointVec<N>& qd) {
  rnea(model, data, q, qd, Vec<N>::Zero(), false);  // fills link velocities and poses
  ChainEnergy e;
  for (int i = 0; i < N; ++i) {
    const RigidBodyInertia& inertia = model.link_inertia[i];
    e.kinetic += Scalar(0.5) * data.velocity[i].dot(inertia.apply(data.velocity[i])) +
                 Scalar(0.5) * model.rotor_inertia[i] * qd[i] * qd[i];
    const RigidTransform& pose = data.link_pose[i];
    e.potential -= inertia.mass * model.gravity.dot(pose.translation + pose.rotation * inertia.com);
  }
  return e;
}

}  // namespace loom::sim::dynamics
