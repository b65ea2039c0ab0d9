#pragma once
// The Franka Emika Panda as a 7-joint serial chain for the simulator.
//
// Kinematics: the official Craig (modified DH) table, frankaemika/docs
// control_parameters.rst (see tests/data/panda/panda_dh.csv).
// Inertials of links 1-7: Gaz, Cognetti, Oliva, Robuffo Giordano, De Luca,
// "Dynamic Identification of the Franka Emika Panda Robot With Retrieval of
// Feasible Parameters Using Penalty-Based Optimization", IEEE RA-L 2019,
// Supplementary Material Tables VIII/IX (p-hat), CoM in DH frame i, inertia about
// the CoM; link 1's CoM z is not identifiable there, -0.04762 m from franka_ros /
// MuJoCo Menagerie is used. Gaz's link 7 does NOT include the hand
// (panda_reference.md section 3.5): the Franka Hand is attached as a payload,
// 0.73 kg at (-0.01, 0, 0.03) m, I = diag(0.001, 0.0025, 0.0017) kg m^2 in the
// `hand` frame (flange rotated -pi/4 about z, flange = link 7 + 0.107 m along z),
// which is where franka_ros and Menagerie put libfranka's default hand load.
// Friction: Gaz et al. Supplementary Material Table I (smooth model).
#include <array>

#include "loom/sim/dynamics/serial_chain.hpp"

namespace loom::sim::dynamics {

inline constexpr int dof = 7;
using Model = SerialChainModel<dof>;
using Data = SerialChainData<dof>;
using JointVector = Vec<dof>;

/// Craig DH rows (a_{i-1}, d_i, alpha_{i-1}) for joints 1..7 (Franka docs).
struct DhRow {
  Scalar a;
  Scalar d;
  Scalar alpha;
};
extern const std::array<DhRow, dof> dh_table;
inline constexpr Scalar flange_offset_m = 0.107;  ///< Franka docs DH table, flange row d

/// Inertia of link i (1..7, index 0..6) from Gaz et al. 2019, without the hand.
extern const std::array<RigidBodyInertia, dof> gaz2019_link_inertia;
/// libfranka's default Franka Hand load, in the hand frame (franka_ros / Menagerie placement).
RigidBodyInertia franka_hand_inertia();
/// flange -> hand: RotZ(-pi/4) (franka_description franka_hand_arguments.xacro rpy_ee).
RigidTransform link7_to_hand();
/// Gaz et al. 2019 Table I friction parameters.
extern const std::array<JointFriction, dof> gaz2019_friction;

/// Fixed transform of one Craig row: RotX(alpha) TransX(a) TransZ(d).
RigidTransform craig_placement(const DhRow& row);

struct ModelOptions {
  bool with_hand = true;
  bool friction = false;
  Scalar gravity_z = Scalar(-9.81);
};

/// The simulator's Panda model.
Model make_model(const ModelOptions& options = {});

}  // namespace loom::sim::dynamics
