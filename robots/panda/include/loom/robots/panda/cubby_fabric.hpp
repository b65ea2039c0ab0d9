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

/// Every parameter of the cubby fabric, in one place. Values are ours (the
/// paper publishes the structure, not its gains), tuned on the cubby tour.
struct CubbyFabricParams {
  /// Which layers are on: 1, 2 or 3 (each includes the ones below).
  int layers = 3;
  // ---- Layer 1 ----
  ObjectiveShape objective{};  ///< forcing term (target set per goal)
  StraightLineShape straight_line{{}, Scalar(0.5), Scalar(4), Scalar(10)};
  JointLimitTerm::Params joint_limit{Scalar(0.2),  Scalar(0.02), Scalar(0.5),          Scalar(20),
                                     Scalar(0.15), true,         PolicyForm::geometric};
  /// A light posture pull: heavier ones make the arm spend its speed on
  /// null-space motion the end-effector execution energy does not see.
  DefaultConfigTerm<dof>::Params default_config{Scalar(0.03), Scalar(3), Scalar(3), PolicyForm::geometric};
  /// A candidate is a ready posture only where the scene leaves it free: one
  /// whose covering spheres (capsule_cover.hpp: a lower bound, within 5 mm, on
  /// the clearance of Franka's capsules, the simulator's contact model) come
  /// closer than this to a wall is not selected (select_default_configuration).
  /// The candidates are postures in the robot's frame. With the base shifted
  /// 0.1 m toward a side shelf (bases (-0.1,+-0.1,0)) the one pointing at that
  /// shelf puts the hand into the shelf's side wall (covering spheres -46 mm,
  /// the simulator's capsules 41 mm deep): a run started there began in
  /// contact, the barrier held the arm against the posture pull, and it never
  /// left (every pair from left-low, right-low and right-high on those bases).
  /// On the four (-0.1,+-0.1,+-pi/6) bases one candidate each is 7-15 mm in
  /// (capsules 2-15 mm deep, although the fitted spheres read +9..+20 mm).
  /// Nominal and rotated: every candidate is at least 39 mm clear.
  Scalar default_config_min_clearance_m = Scalar(0);
  // ---- Layer 2 ----
  ExtractionShape extraction{};
  /// ell of the extraction's speed factor [m/rad]: its push is (|xd|^2 + ell^2 |qd|^2) pi_l,
  /// where the paper's is |xd|^2 pi_l. The paper's factor vanishes while the hand creeps and
  /// the joints still move: under a shelf board the hand crawled at 0.005-0.05 m/s for 8 s
  /// with |qd| at 0.4-2.3 rad/s (null-space motion), the extraction outweighed the forcing term
  /// only above about 0.32 m/s of hand speed, and the objective held the hand under the board
  /// (8 of the 720 pairs of loom-paper cubbies not reached within 10 s). ell^2 |qd|^2 is HD2 in
  /// the root velocity, so the root geometry stays HD2 -- path-consistent, and zero at rest, so
  /// it does not bias where the arm comes to rest. 0 gives the paper's term.
  Scalar extraction_joint_length_m = Scalar(0.3);
  ColumnGatedAttractorShape target_cubby{{}, Vec<3>::Zero(), true, Scalar(2)};
  ColumnGatedAttractorShape waypoint{{}, Vec<3>::Zero(), false, Scalar(1)};
  // ---- Layer 3 ----
  /// The paper's psi_1b = alpha_b / y^8 is core's CircleRepulsionTerm with
  /// alpha_b doubled (it writes alpha_b / (2 x^8)). The paper's Layer 3 uses
  /// the position-only metric k_b / y^2; on 59 spheres that are always near
  /// some wall inside a cubby, the summed mass slows every motion out of and
  /// into the cubbies (39 of 90 tour pairs within 10 s in our tuning runs),
  /// so we use the velocity-gated metric s(yd) k_b / y^2 -- the paper's own
  /// obstacle metric in its planar and particle experiments -- which acts
  /// only while a sphere approaches a wall (85 of 90 in the same runs).
  /// Gated, it still sums over every sphere moving toward some wall, and
  /// with k_b = 0.02 that summed metric made a hand inside a cubby heavy:
  /// the last 1-2 cm took seconds (loom-paper cubbies --set
  /// collision.k_b=0.02: 715 of 720, 4 of the 5 misses 12-17 mm short at
  /// 10 s, still creeping). k_b = 0.01 halves that mass: with it
  /// all 720 pairs succeed. Of the values tried it is the lightest that keeps
  /// loom-panda's fast tours clear: at 0.0075 and 0.005 the tour at 1.5 m/s touched a wall
  /// (Franka's capsules 4 and 19 mm deep); at 0.01 the covering spheres come
  /// 1.6 mm into a wall at 2 m/s, inside their 5 mm inflation, with no
  /// contact in the simulator's check (loom-panda --virtual --speed 1.5
  /// --set collision.k_b=0.005). A stronger potential (alpha_b 3e-9 or
  /// 4e-9) holds the hand off the walls of the target cubby, and the final
  /// approach creeps again (pairs 10-14 mm short at 10 s).
  CircleRepulsionTerm::Params collision{Scalar(0.01), Scalar(2e-9), true, PolicyForm::geometric};
  /// The covering spheres (capsule_cover.hpp) always give the clearance the
  /// fabric reports; with cover_barrier they also get a barrier of their own
  /// (cover_collision). Off: in the nominal sim-plant sweep the covering
  /// spheres as the only collision points (k_b = 0.01, alpha_b = 1e-10) gave
  /// 94.4 % (arm held at a shelf edge, 5 pairs; 3 with contact) against 98.9 %
  /// with the fitted ones, and as a guard beside them a barrier strong enough
  /// to matter held the arm at the same edges, a weak one let contacts through.
  bool cover_barrier = false;
  /// Capsules (bit c: franka_capsules[c]) whose covering spheres get the cover barrier even with
  /// cover_barrier off. The finger capsule (index 9, finger_capsule_bit; hand frame,
  /// (0, +-0.05, 0.1), r = 0.02) spans the gap between the open fingers, where the cuRobo set has
  /// no sphere (its four finger spheres sit at |y| >= 0.05), so a wall edge between the fingers is
  /// invisible to the fitted barrier: in the 1,000,000-cycle fault soak the hand touched wall2
  /// (0.3 mm deep) while the fitted spheres kept 35.7 mm. With this capsule's five covering spheres
  /// under the barrier, the nominal sim-plant sweep (loom-paper cubbies --bases nominal
  /// --no-ablation) went from 89/90 pairs (98.9 %, min clearance 15 mm) to 90/90 (28 mm), but the
  /// fast runs lost targets: path consistency at 1.5 m/s reached 5 of 7 (test_sim_paper_speeds
  /// wants 7), loom-panda's tour at one of its six speeds 4 of 5, and the soak's tours 133 of 166
  /// targets within 8 s against 140 of 168. So it is off until the barrier is tuned for speed.
  std::uint32_t cover_barrier_capsules = 0;
  CircleRepulsionTerm::Params cover_collision{Scalar(0.01), Scalar(1e-10), true, PolicyForm::geometric};
  Scalar collision_margin_m = Scalar(0.0);   ///< subtracted from the clearance the barrier sees
  Scalar collision_floor_m = Scalar(0.002);  ///< clearance below this is clamped (inside a wall)
  // ---- Objective, damping, speed ----
  /// End-effector execution speed. At 0.5 m/s the fabric asks for more joint
  /// acceleration than the Panda has in 7 of the 90 tour pairs, and the
  /// limited motion then reaches a wall; at 0.35 m/s none does.
  Scalar desired_speed_m_s = Scalar(0.35);
  /// Speed control: heavy damping only in the last few centimetres (r), so
  /// the arm arrives at speed and then settles.
  SpeedControlParams speed{Scalar(0.5), Scalar(4), Scalar(30),   Scalar(0.06), Scalar(4),
                           Scalar(0.5), Scalar(4), Scalar(1e-2), Scalar(1)};
  /// The paper's Franka boost gain is k = -5 | |yd| - L_ex,d |. With a
  /// negative k, alpha_boost would brake a slow arm; we use its magnitude,
  /// k = boost_gain_scale | |yd| - v_d |.
  Scalar boost_gain_scale = Scalar(5);
  /// Joint-space share of the execution energy: L_ex = (|yd|^2 + w |qd|^2 [m^2/rad^2]) / v_d.
  /// The end-effector speed alone does not see null-space motion, which speed
  /// control (acting along all of qd) then boosts too. w = 0.2 halves the
  /// configuration-space path differences across speeds but drops the
  /// nominal tour from 90 to 79 of 90 pairs within 10 s, so it is off.
  Scalar joint_execution_weight = Scalar(0);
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
