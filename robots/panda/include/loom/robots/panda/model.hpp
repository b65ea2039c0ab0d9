#pragma once
// The Franka Emika Panda (FER) as constants: kinematic chain, hand and TCP
// offsets, joint and Cartesian limits, and the collision-sphere set. Immutable
// model data only (Pinocchio's Model); the per-cycle buffers live in
// PandaKinematicsData (kinematics.hpp).
//
// Frame conventions (see robots/panda/README.md and
// tests/data/panda/panda_reference.md section 0):
//  * Craig (modified) DH: ^{i-1}T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(q_i) TransZ(d_i).
//  * DH frame i == URDF/MJCF `link{i}`, i = 1..7; the flange is URDF `link8`.
//  * `hand` = flange rotated -pi/4 about z; `tcp` (`hand_tcp`, libfranka F_T_EE
//    for the Franka Hand) = hand + 0.1034 m along z.
//  * Everything is expressed in the base frame (link0) of the arm.
#include <array>
#include <numbers>

namespace loom::panda {

/// Number of arm joints (the gripper fingers are not part of the chain).
inline constexpr int dof = 7;

/// Every frame the forward pass computes, in chain order. A point on frame
/// `linkI` moves with joints 1..I; flange, hand and tcp move with all seven.
enum class Frame : int {
  link0 = 0,  ///< base, fixed
  link1,
  link2,
  link3,
  link4,
  link5,
  link6,
  link7,
  flange,  ///< URDF link8: link7 + 0.107 m along z7
  hand,    ///< URDF panda_hand: flange rotated -pi/4 about z
  tcp,     ///< URDF hand_tcp / libfranka EE: hand + 0.1034 m along z
};

/// Number of frames in Frame.
inline constexpr int frame_count = 11;

constexpr int frame_index(Frame f) {
  return static_cast<int>(f);
}

/// How many joints move a frame (its Jacobian columns beyond this are zero).
constexpr int moving_joint_count(Frame f) {
  return frame_index(f) < dof ? frame_index(f) : dof;
}

/// The link twist alpha_{i-1} of a Craig DH row. The Panda has only 0 and
/// +-pi/2; keeping it symbolic lets the forward pass use exact 0/+-1 for
/// cos/sin(alpha) and skip multiplications by structural zeros.
enum class Twist : int { zero, plus_half_pi, minus_half_pi };

/// One Craig DH row as Franka prints it: (a_{i-1}, d_i, alpha_{i-1}), theta_i = q_i.
struct DhRow {
  double a_m;   ///< a_{i-1}: along x_{i-1}, metres
  double d_m;   ///< d_i: along z_i, metres
  Twist alpha;  ///< alpha_{i-1}: about x_{i-1}
};

/// A collision sphere: centre fixed in a frame, radius in metres.
struct CollisionSphere {
  Frame frame;
  std::array<double, 3> center_m;  ///< in `frame` coordinates
  double radius_m;
};

/// Immutable model of the Panda. All tables are static constexpr; an object
/// exists so the kinematics follow the `(const Model&, Data&, inputs)` shape
/// and can gain run-time parameters (tool offsets) without an API change.
struct PandaModel {
  // ---- kinematic chain --------------------------------------------------
  /// Craig DH rows for joints 1..7. Source: Franka docs, control parameters,
  /// "Denavit-Hartenberg parameters" (frankaemika/docs
  /// source/control_parameters.rst @1da6bd33 and @e0258fde, identical numbers);
  /// copied from tests/data/panda/panda_dh.csv.
  static constexpr std::array<DhRow, dof> dh{{
      {0.0, 0.333, Twist::zero},               // joint 1
      {0.0, 0.0, Twist::minus_half_pi},        // joint 2
      {0.0, 0.316, Twist::plus_half_pi},       // joint 3
      {0.0825, 0.0, Twist::plus_half_pi},      // joint 4
      {-0.0825, 0.384, Twist::minus_half_pi},  // joint 5
      {0.0, 0.0, Twist::plus_half_pi},         // joint 6
      {0.088, 0.0, Twist::plus_half_pi},       // joint 7
  }};
  /// Flange row of the same table: a = 0, alpha = 0, d = 0.107 m, theta = 0.
  static constexpr double flange_d_m = 0.107;
  /// flange -> hand: rotation about z. franka_description
  /// end_effectors/franka_hand/franka_hand_arguments.xacro `rpy_ee` default
  /// "0 0 ${-pi/4}" @b299b39d; libfranka F_T_EE (Franka docs getting_started.rst).
  static constexpr double hand_rotation_rad = -std::numbers::pi / 4.0;
  /// hand -> tcp: translation along z, metres. franka_hand_arguments.xacro
  /// `tcp_xyz` default "0 0 0.1034"; libfranka F_T_EE translation z = 0.1034.
  static constexpr double tcp_offset_m = 0.1034;

  // ---- reach --------------------------------------------------------------
  /// The shoulder: joints 1 and 2 share the origin of frame 1, d_1 = 0.333 m
  /// above the base, on its z axis; no joint moves it.
  static constexpr double shoulder_height_m = 0.333;
  /// No configuration puts the TCP farther than this from the shoulder, by the
  /// triangle inequality along the chain of frame origins (our bound from the
  /// DH rows above, not Franka's "reach 855 mm", which has no stated reference
  /// point): o2 -> o3 is d_3 = 0.316; o3 -> o4 is a_3 = 0.0825; o4 -> o5 is
  /// a_4 x4 + d_5 z5 with x4 and z5 orthogonal (alpha_4 = -pi/2), hypot(0.0825,
  /// 0.384) = 0.392762; o5 = o6; o6 -> tcp is a_6 x6 + (0.107 + 0.1034) z7 with
  /// x6 and z7 orthogonal, hypot(0.088, 0.2104) = 0.228061. Sum 1.019323,
  /// rounded up. A target farther than this plus the reach tolerance is one no
  /// motion can reach (PandaController refuses it). The tests check the sum
  /// against the table and that sampled configurations come within 0.1 m of it.
  static constexpr double tcp_reach_bound_m = 1.0194;

  // ---- joint limits (Franka docs, control parameters, "Limits for Panda":
  // frankaemika/docs source/control-parameters-joint-panda.csv @1da6bd33;
  // copied from tests/data/panda/panda_limits.csv) -------------
  /// Lower joint position limit, rad.
  static constexpr std::array<double, dof> q_min_rad{-2.8973, -1.7628, -2.8973, -3.0718,
                                                     -2.8973, -0.0175, -2.8973};
  /// Upper joint position limit, rad.
  static constexpr std::array<double, dof> q_max_rad{2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
  /// Joint velocity limit (symmetric), rad/s.
  static constexpr std::array<double, dof> qd_max_rad_s{2.1750, 2.1750, 2.1750, 2.1750,
                                                        2.6100, 2.6100, 2.6100};
  /// Joint acceleration limit (symmetric), rad/s^2.
  static constexpr std::array<double, dof> qdd_max_rad_s2{15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0};
  /// Joint jerk limit (symmetric), rad/s^3.
  static constexpr std::array<double, dof> qddd_max_rad_s3{7500.0, 3750.0,  5000.0, 6250.0,
                                                           7500.0, 10000.0, 10000.0};
  /// Joint torque limit (symmetric), Nm.
  static constexpr std::array<double, dof> tau_max_Nm{87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0};
  /// Joint torque rate limit (symmetric), Nm/s.
  static constexpr std::array<double, dof> tau_rate_max_Nm_s{1000.0, 1000.0, 1000.0, 1000.0,
                                                             1000.0, 1000.0, 1000.0};

  // ---- Cartesian limits (same page, "Limits for Panda") -----------------
  static constexpr double ee_translational_velocity_max_m_s = 1.7;        ///< m/s
  static constexpr double ee_rotational_velocity_max_rad_s = 2.5;         ///< rad/s
  static constexpr double ee_translational_acceleration_max_m_s2 = 13.0;  ///< m/s^2
  static constexpr double ee_rotational_acceleration_max_rad_s2 = 25.0;   ///< rad/s^2
  static constexpr double ee_translational_jerk_max_m_s3 = 6500.0;        ///< m/s^3
  static constexpr double ee_rotational_jerk_max_rad_s3 = 12500.0;        ///< rad/s^3

  // ---- collision spheres ------------------------------------------------
  /// Opening of each gripper finger assumed by the finger spheres, metres
  /// (0 = closed, 0.04 = fully open; franka_hand.xacro finger joint range
  /// 0..0.04). The fabric drives the 7 arm joints only, so the fingers are a
  /// fixed geometry here; fully open is the widest envelope and the state in
  /// which the hand approaches an object.
  static constexpr double finger_opening_m = 0.04;
  /// Finger frame origin above the hand frame (franka_hand.xacro finger
  /// joint origin z = 0.0584 m).
  static constexpr double finger_origin_z_m = 0.0584;

  /// Number of collision spheres (all on moving links).
  static constexpr int collision_sphere_count = 59;

  /// Collision spheres: the cuRobo v2 Franka set (NVlabs/curobo
  /// curobo/content/configs/robot/franka.yml @a35a708e, Apache-2.0; copied
  /// from tests/data/panda/panda_collision_spheres.csv), centres in
  /// URDF link frames (== our frames), with two changes:
  ///  * link0's two spheres are dropped: link0 is the fixed base, their
  ///    Jacobian is zero, so no fabric term on them could ever act;
  ///  * the four finger spheres are moved into the hand frame at
  ///    finger_opening_m (left finger at +y, right finger at -y), because the
  ///    fingers are not joints of this chain.
  /// Why cuRobo v2 over STORM: it is fitted to the meshes more tightly (radii
  /// 0.02-0.06 m, no 0.08 m base blob), it covers the fingers, its licence is
  /// Apache-2.0, and the fabric adds its own clearance margins, so the
  /// tighter set leaves more free space in a cubby. 59 points keep the
  /// collision pass well below the 1 kHz budget (see tests/bench/panda).
  static constexpr std::array<CollisionSphere, collision_sphere_count> collision_spheres{{
      {Frame::link1, {0.0, -0.08, 0.0}, 0.055},
      {Frame::link1, {0.0, -0.03, 0.0}, 0.06},
      {Frame::link1, {0.0, 0.0, -0.12}, 0.06},
      {Frame::link1, {0.0, 0.0, -0.17}, 0.06},
      {Frame::link2, {0.0, 0.0, 0.03}, 0.055},
      {Frame::link2, {0.0, 0.0, 0.08}, 0.055},
      {Frame::link2, {0.0, -0.12, 0.0}, 0.055},
      {Frame::link2, {0.0, -0.17, 0.0}, 0.055},
      {Frame::link3, {0.0, 0.0, -0.06}, 0.05},
      {Frame::link3, {0.0, 0.0, -0.1}, 0.06},
      {Frame::link3, {0.08, 0.06, 0.0}, 0.052},
      {Frame::link3, {0.08, 0.02, 0.0}, 0.052},
      {Frame::link4, {0.0, 0.0, 0.02}, 0.052},
      {Frame::link4, {0.0, 0.0, 0.06}, 0.052},
      {Frame::link4, {-0.08, 0.095, 0.0}, 0.055},
      {Frame::link4, {-0.08, 0.06, 0.0}, 0.052},
      {Frame::link5, {0.0, 0.03, 0.0}, 0.05},
      {Frame::link5, {0.0, 0.082, 0.0}, 0.05},
      {Frame::link5, {0.0, 0.0, -0.22}, 0.05},
      {Frame::link5, {0.0, 0.052, -0.18}, 0.04},
      {Frame::link5, {0.01, 0.08, -0.14}, 0.022},
      {Frame::link5, {0.01, 0.085, -0.11}, 0.022},
      {Frame::link5, {0.01, 0.09, -0.08}, 0.022},
      {Frame::link5, {0.01, 0.095, -0.05}, 0.022},
      {Frame::link5, {-0.01, 0.08, -0.14}, 0.022},
      {Frame::link5, {-0.01, 0.085, -0.11}, 0.022},
      {Frame::link5, {-0.01, 0.09, -0.08}, 0.022},
      {Frame::link5, {-0.01, 0.095, -0.05}, 0.022},
      {Frame::link5, {0.0, -0.009, 0.0}, 0.05},
      {Frame::link6, {0.085, 0.035, 0.0}, 0.045},
      {Frame::link6, {0.085, 0.0, 0.0}, 0.045},
      {Frame::link6, {0.085, -0.015, 0.0}, 0.045},
      {Frame::link7, {0.0, 0.0, 0.07}, 0.045},
      {Frame::link7, {0.02, 0.04, 0.08}, 0.024},
      {Frame::link7, {0.04, 0.02, 0.08}, 0.024},
      {Frame::link7, {0.04, 0.06, 0.085}, 0.02},
      {Frame::link7, {0.06, 0.04, 0.085}, 0.02},
      {Frame::hand, {0.0, -0.075, 0.01}, 0.023},
      {Frame::hand, {0.0, -0.045, 0.01}, 0.023},
      {Frame::hand, {0.0, -0.015, 0.01}, 0.023},
      {Frame::hand, {0.0, 0.015, 0.01}, 0.023},
      {Frame::hand, {0.0, 0.045, 0.01}, 0.023},
      {Frame::hand, {0.0, 0.075, 0.01}, 0.023},
      {Frame::hand, {0.0, -0.08, 0.03}, 0.022},
      {Frame::hand, {0.0, -0.045, 0.03}, 0.022},
      {Frame::hand, {0.0, -0.015, 0.03}, 0.022},
      {Frame::hand, {0.0, 0.015, 0.03}, 0.022},
      {Frame::hand, {0.0, 0.045, 0.03}, 0.022},
      {Frame::hand, {0.0, 0.08, 0.03}, 0.022},
      {Frame::hand, {0.0, -0.08, 0.045}, 0.022},
      {Frame::hand, {0.0, -0.045, 0.045}, 0.022},
      {Frame::hand, {0.0, -0.015, 0.045}, 0.022},
      {Frame::hand, {0.0, 0.015, 0.045}, 0.022},
      {Frame::hand, {0.0, 0.045, 0.045}, 0.022},
      {Frame::hand, {0.0, 0.08, 0.045}, 0.022},
      // Fingers: cuRobo finger-frame centres (0, +-0.01, 0.043) and
      // (0, +-0.02, 0.015) shifted by (0, +-finger_opening_m, finger_origin_z_m).
      {Frame::hand, {0.0, finger_opening_m + 0.01, finger_origin_z_m + 0.043}, 0.011},
      {Frame::hand, {0.0, finger_opening_m + 0.02, finger_origin_z_m + 0.015}, 0.011},
      {Frame::hand, {0.0, -finger_opening_m - 0.01, finger_origin_z_m + 0.043}, 0.011},
      {Frame::hand, {0.0, -finger_opening_m - 0.02, finger_origin_z_m + 0.015}, 0.011},
  }};
};

}  // namespace loom::panda
