#pragma once
// The Panda cubby-navigation fabric of the paper (section "Franka Arm
// Experiments", "Behavioral Layers", "Objective and Damping"), built in three
// layers on one shared forward-kinematics pass:
//
//  Layer 1 (global navigation): the objective (end-effector forcing term),
//    the straight-line geometric attractor xdd = -|xd|^2 dpsi_1/dx, joint-limit
//    avoidance on both limits of every joint, and a default configuration
//    chosen among five candidates (hand to the left, front-left, front,
//    front-right, right) by the proximity of their end effector to the target.
//  Layer 2 (cubby heuristics): cubby extraction with the G_w metric and its
//    switches, target-cubby attraction, way-point attraction.
//  Layer 3 (collision avoidance): every collision sphere against the cubby
//    walls, metric k_b / y^2 and potential alpha_b / y^8 (cubby_collision.hpp:
//    the nearest wall found with a broad phase per cluster of spheres, the
//    barriers summed in a RootChannelBatch).
//
// A cycle is evaluate_cubby_fabric(model, data, goal, q, qd): the forward pass
// (Panda kinematics, every point), the backward pass into core's four channels,
// and core's speed-controlled root solve. Allocation-free, no exceptions.
#include <array>
#include <cstdint>

#include "loom/core/fabric.hpp"
#include "loom/core/speed_control.hpp"
#include "loom/core/terms/circle_repulsion.hpp"
#include "loom/core/terms/default_config.hpp"
#include "loom/core/terms/execution_energy.hpp"
#include "loom/core/terms/joint_limit.hpp"
#include "loom/robots/panda/capsule_cover.hpp"
#include "loom/robots/panda/cubby_collision.hpp"
#include "loom/robots/panda/cubby_scene.hpp"
#include "loom/robots/panda/cubby_terms.hpp"
#include "loom/robots/panda/kinematics.hpp"

namespace loom::panda {

/// The fabric's collision points, two sets: first the cuRobo spheres of
/// PandaModel (fitted to the meshes; the avoidance is tuned on them), then the
/// spheres covering Franka's collision capsules (capsule_cover.hpp), the model
/// the simulator judges contact with. The covering spheres have their own
/// barrier and give the clearance the fabric reports, so that a positive
/// clearance means no contact in the simulator's capsule check.
inline constexpr int fitted_point_count = PandaModel::collision_sphere_count;
inline constexpr int cover_point_count = capsule_cover_count;
inline constexpr int collision_point_count = fitted_point_count + cover_point_count;
inline constexpr int default_configuration_count = 5;
/// CubbyFabricParams::cover_barrier_capsules bit of Franka's finger capsule (franka_capsules[9]).
inline constexpr std::uint32_t finger_capsule_bit = 1u << 9;
static_assert(franka_capsules[9].frame == Frame::hand && franka_capsules[9].radius_m == 0.02,
              "finger_capsule_bit names the finger capsule");

/// Every parameter of the cubby fabric, in one place. Values are ours (the paper publishes the
/// structure, not its gains); docs/tuning.md records the runs behind them and the `--set NAME=VALUE`
/// commands that reproduce them (`loom-paper params` lists the names and defaults).
struct CubbyFabricParams {
  /// Which layers are on: 1, 2 or 3 (each includes the ones below).
  int layers = 3;
  // ---- Layer 1 ----
  /// Forcing term (target set per goal): metric m_low far from the target rising to m_high
  /// within about `radius` [m] at rate alpha_m [1/m], so the objective outweighs the barriers'
  /// metrics only near its minimum; gain k [m/s^2], alpha_psi [1/m] of the potential.
  ObjectiveShape objective{};
  /// Straight-line geometry xdd = -|xd|^2 dpsi_1/dx toward the target: metric mass, k [1/m], alpha_psi [1/m].
  StraightLineShape straight_line{{}, Scalar(0.5), Scalar(4), Scalar(10)};
  /// Joint-limit avoidance on both limits of every joint (JointLimitTerm: lambda [1/rad], alpha_1..4).
  JointLimitTerm::Params joint_limit{Scalar(0.2),  Scalar(0.02), Scalar(0.5),          Scalar(20),
                                     Scalar(0.15), true,         PolicyForm::geometric};
  /// Posture pull toward the selected default configuration (DefaultConfigTerm: metric lambda_dc,
  /// k [rad/s^2 per (rad/s)^2, i.e. 1/rad], alpha_psi [1/rad], path_damping b [1/rad]).
  DefaultConfigTerm<dof>::Params default_config{Scalar(0.03), Scalar(3), Scalar(3), PolicyForm::geometric};
  /// Smallest covering-sphere clearance [m] of a default configuration against the scene for it to
  /// be selectable (select_default_configuration); the covering spheres (capsule_cover.hpp) bound
  /// Franka's capsules, the simulator's contact model, from outside within 5 mm.
  Scalar default_config_min_clearance_m = Scalar(0);
  // ---- Layer 2 ----
  ExtractionShape extraction{};
  /// ell of the extraction's speed factor [m/rad]: its push is (|xd|^2 + ell^2 |qd|^2) pi_l, where
  /// the paper's is |xd|^2 pi_l. ell^2 |qd|^2 is HD2 in the root velocity, so the root geometry
  /// stays HD2 (path-consistent), and it is zero at rest. 0 gives the paper's term.
  Scalar extraction_joint_length_m = Scalar(0.3);
  ColumnGatedAttractorShape target_cubby{{}, Vec<3>::Zero(), true, Scalar(2)};
  ColumnGatedAttractorShape waypoint{{}, Vec<3>::Zero(), false, Scalar(1)};
  // ---- Layer 3 ----
  /// Barrier of every fitted collision sphere against the walls: metric s(yd) k_b / y^2 (velocity
  /// gated, the paper's obstacle metric of its planar and particle experiments; its Franka text
  /// writes the position-only k_b / y^2) and potential psi_1b = alpha_b / (2 y^8), i.e. the paper's
  /// alpha_b / y^8 with alpha_b doubled (CircleRepulsionTerm). y in m.
  CircleRepulsionTerm::Params collision{Scalar(0.01), Scalar(2.5e-10), true, PolicyForm::geometric};
  /// Whether the covering spheres (capsule_cover.hpp), which always give the clearance the fabric
  /// reports, also get a barrier of their own (cover_collision).
  bool cover_barrier = false;
  /// Capsules (bit c: franka_capsules[c]) whose covering spheres get the cover barrier even with
  /// cover_barrier off. The finger capsule (index 9, finger_capsule_bit; hand frame,
  /// (0, +-0.05, 0.1), r = 0.02) spans the gap between the open fingers, where the cuRobo set has
  /// no sphere (its four finger spheres sit at |y| >= 0.05).
  std::uint32_t cover_barrier_capsules = 0;
  CircleRepulsionTerm::Params cover_collision{Scalar(0.01), Scalar(1e-10), true, PolicyForm::geometric};
  Scalar collision_margin_m = Scalar(0.0);   ///< subtracted from the clearance the barrier sees
  Scalar collision_floor_m = Scalar(0.002);  ///< clearance below this is clamped (inside a wall)
  // ---- Objective, damping, speed ----
  /// Execution speed v_d [m/s]: L_ex = (|yd|^2 + w |qd|^2) / v_d, desired L_ex,d = v_d, so the end
  /// effector moves at v_d when the joints do not (w = joint_execution_weight) and slower while
  /// they do (about 0.67 v_d on the cubby tours, where |qd| is about 3 rad/s per m/s).
  Scalar desired_speed_m_s = Scalar(0.6);
  /// The execution speed the forcing and speed-control gains are stated for [m/s]; 0: the gains
  /// hold at every speed (the paper's fixed potential). At v_d = c v_ref the forcing gain is scaled
  /// by c^2, the damping rates, the boost's gain scale and its epsilon by c, the energy gate's rate
  /// by 1/c: the forced fabric at v_d is then the one at v_ref with time run c times faster, so
  /// its paths do not depend on the execution speed (the geometry, HD2, does that by itself).
  Scalar gain_reference_speed_m_s = Scalar(0.35);
  /// Speed control (SpeedControlParams): damping B_low and B [1/s], the damping switch s_beta
  /// (alpha_beta [1/m], radius r [m] around the target), the energy gate (alpha_eta, alpha_shift),
  /// boost epsilon [rad/s]; boost_gain_k and desired_execution_energy are set per cycle.
  SpeedControlParams speed{Scalar(0.5), Scalar(4), Scalar(30),   Scalar(0.06), Scalar(4),
                           Scalar(0.5), Scalar(4), Scalar(1e-2), Scalar(1)};
  /// The boost's gain: k = boost_gain_scale | |yd| - v_d | [1/s]. The paper's Franka gain is
  /// k = -5 | |yd| - L_ex,d |; with a negative k, alpha_boost would brake a slow arm, so we use
  /// its magnitude.
  Scalar boost_gain_scale = Scalar(5);
  /// Joint-space share w of the execution energy [m^2/rad^2]:
  /// L_ex = (|yd|^2 + w |qd|^2) / v_d. With w > 0 its energy tensor (J'J + w I) / (v_d / 2) is
  /// invertible, as the paper asks of an execution energy; 0: the end effector's alone (rank 3).
  Scalar joint_execution_weight = Scalar(0.15);
};

/// What the controller asks for: a point for the end effector, and the cubby
/// it lies in (index into CubbyScene::cubbies), or -1 for free space.
struct CubbyGoal {
  Vec<3> target = Vec<3>::Zero();
  int cubby = -1;
};

/// The immutable part (Model): kinematics, scene, parameters, candidates.
struct CubbyFabricModel {
  PandaModel kinematics{};
  CubbyScene scene{};
  CubbyFabricParams params{};
  std::array<Vec<dof>, default_configuration_count> default_configurations{};
  std::array<Vec<3>, default_configuration_count> default_end_effector{};  ///< TCP of each candidate
  /// Covering-sphere clearance of each candidate against the scene (computed
  /// once, here; default_selectable compares it with the parameter, so a
  /// changed params.default_config_min_clearance_m takes effect at once).
  std::array<Scalar, default_configuration_count> default_clearance_m{};
  std::array<PointOnFrame<Scalar>, collision_point_count> collision_points{};
  std::array<Scalar, collision_point_count> collision_radii{};
  std::array<bool, collision_point_count> collision_cover{};  ///< true for the covering spheres
  SphereClusters<collision_point_count> collision_clusters{};  ///< the points by frame (cubby_collision.hpp)
  std::array<int, cover_point_count> cover_capsule{};  ///< franka_capsules index of each covering sphere
  PointOnFrame<Scalar> end_effector{Frame::tcp, Vec<3>::Zero()};
};

/// The five default configurations (hand pointing left, front-left, front,
/// front-right, right): one posture with the hand level at cubby height,
/// turned by joint 1. Ours, checked against the joint limits in the tests.
std::array<Vec<dof>, default_configuration_count> cubby_default_configurations();

/// A model for a robot whose base sits at `base` in the cubby world.
CubbyFabricModel make_cubby_fabric_model(const BasePose& base = {}, const CubbyFabricParams& params = {});

/// Per-cycle scratch and diagnostics (Data).
struct CubbyFabricData {
  PandaKinematicsData<Scalar> kinematics{};
  TaskState<3, dof> end_effector{};
  RootChannels<dof> channels{};
  RootChannelBatch<dof> barriers{};  ///< layer 3, summed on its own and added onto channels
  /// The collision spheres' nearest walls as the last cycles proved them (cubby_collision.hpp):
  /// spares most cycles the search, changes no result.
  CollisionCache<collision_point_count> collision_cache{};
  RootSolveResult<dof> solve{};
  Scalar min_clearance_m = Scalar(0);         ///< smallest covering-sphere-to-wall clearance this cycle
  int closest_point = -1;                     ///< collision point with that clearance
  Scalar min_fitted_clearance_m = Scalar(0);  ///< the same for the fitted (cuRobo) spheres
  int default_configuration = -1;             ///< candidate in use
  int current_cubby = -1;                     ///< cubby the end effector is nearest to (layer 2)
  std::uint32_t term_failures = 0;            ///< terms that could not contribute this cycle
};

/// Whether candidate `c` is at least params.default_config_min_clearance_m clear of the scene.
inline bool default_selectable(const CubbyFabricModel& model, int c) {
  return model.default_clearance_m[c] >= model.params.default_config_min_clearance_m;
}

/// Index of the candidate whose end effector is closest to `target`, among
/// those the scene leaves free (default_selectable); the closest of all when
/// none is.
int select_default_configuration(const CubbyFabricModel& model, const Vec<3>& target);

/// Index of the cubby whose interior is nearest to the point `x`.
int nearest_cubby(const CubbyScene& scene, const Vec<3>& x);

/// One evaluation: data.solve.qdd is the joint acceleration (zero, with an
/// error status, when an input is not finite or the goal is invalid).
Status evaluate_cubby_fabric(const CubbyFabricModel& model, CubbyFabricData& data, const CubbyGoal& goal,
                             const Vec<dof>& q, const Vec<dof>& qd);

}  // namespace loom::panda
