#pragma once
// loom-paper planar: the paper's section "Planar Manipulator Experiments".
// A 3-DoF planar arm reaches for (1) a target next to an obstacle, (2) an
// "awkward" target far from the default configuration, (3) an "extreme" target
// near the joint limits +-(pi/2 + 0.01), once with the geometric fabric and once
// with the Lagrangian fabric built from the same terms. Then a seeded family of
// random reachable targets, each with a random obstacle and the limits in place.
// Host code (std::vector, std::string).
#include <cstdint>
#include <string>
#include <vector>

#include "loom/core/speed_control.hpp"
#include "loom/robots/planar3/planar_fabric.hpp"
#include "loom/sim/paper/simulate.hpp"

namespace loom::sim::paper {

/// One of the paper's three hand-made cases.
struct PlanarCase {
  int id = 1;
  const char* name = "";
  Vec<2> target = Vec<2>::Zero();
  bool has_obstacle = false;
  planar3::Circle obstacle{};
  Scalar joint_limit = Scalar(3.14159265358979323846);
};

/// Every number of the planar experiment, in one place.
struct PlanarConfig {
  planar3::PlanarFabricParams fabric = default_fabric_params();
  SpeedControlParams speed_control{.damping_low = Scalar(0.5),
                                   .damping_high = Scalar(3),
                                   .alpha_beta = Scalar(20),
                                   .radius_r = Scalar(0.15),
                                   .alpha_eta = Scalar(10),
                                   .alpha_shift = Scalar(0.5),
                                   .boost_gain_k = Scalar(4),
                                   .epsilon = Scalar(1e-2),
                                   .desired_execution_energy = Scalar(1)};  ///< L_ex,d is set to v_d
  double dt_s = 0.005;     ///< RK4 step (paper: RK4 at <= 10 ms; 10 ms lets the Lagrangian
                           ///< fabric of case 3 jump a joint limit 0.01 rad away)
  double duration_s = 10;  ///< simulated time per run
  std::vector<PlanarCase> cases = default_cases();
  double reach_tolerance_m = 0.01;  ///< geometric must end closer than this (< 1 cm)
  double miss_distance_m = 0.05;    ///< Lagrangian is expected to end farther than this (> 5 cm)
  // The random family.
  int random_count = 100;
  std::uint32_t random_seed = 20201;
  double random_joint_margin_rad = 0.25;  ///< target configurations stay this far inside the limits
  /// The main family samples the region of the joint box that the default
  /// configuration covers (as the paper's cubby section covers regions of the
  /// workspace with separate default configurations): the base joint within
  /// random_base_span_rad of its default (pi/2), and the two elbows bent in the
  /// default's sense (q_1, q_2 in [-(pi - margin), 0], the default being
  /// -pi/2). Outside it the task potential itself has joint-limit local
  /// minima on the way from the start: targets past the base joint's +-pi cut,
  /// or needing an elbow to flip through its +-pi fold, where the descent ends
  /// folded against a limit; plain damped-least-squares IK from the start,
  /// clamped to the limits, fails there too (sim/programs/paper/README.md). The
  /// full-box family, without this restriction, is run and reported too.
  double random_base_span_rad = 1.0;
  bool random_default_posture = true;         ///< elbows bent in the default's sense (see above)
  bool run_full_box_family = true;            ///< also run the unrestricted family (information only)
  double random_obstacle_clearance_m = 0.03;  ///< obstacle surface to the arm at start and at the target pose

  static planar3::PlanarFabricParams default_fabric_params();
  static std::vector<PlanarCase> default_cases();
};

struct PlanarRun {
  int case_id = 0;  ///< 1..3, or 0 for a random sample
  PolicyForm form = PolicyForm::geometric;
  Trajectory<3> trajectory;
  Vec<2> target = Vec<2>::Zero();
  double final_error_m = 0;         ///< |p_ee(q(T)) - target|
  double min_clearance_m = 0;       ///< min over link points and time of the obstacle distance (inf: none)
  double min_limit_margin_rad = 0;  ///< min over joints and time of the distance to a limit
  bool reached = false;             ///< final error below reach_tolerance_m and no error status
};

struct RandomSample {
  int index = 0;
  Vec<3> target_config = Vec<3>::Zero();
  Vec<2> target = Vec<2>::Zero();
  planar3::Circle obstacle{};
  Scalar joint_limit = 0;
  double geometric_error_m = 0, lagrangian_error_m = 0;
  bool geometric_reached = false, lagrangian_reached = false;
};

struct PlanarResult {
  std::vector<PlanarRun> cases;  ///< case 1 geometric, case 1 lagrangian, case 2 ...
  std::vector<RandomSample> random;
  /// For information: the same experiment over the full joint box (no base restriction).
  std::vector<RandomSample> random_full_box;
  double full_box_geometric_success = 0, full_box_lagrangian_success = 0;
  double geometric_success = 0, lagrangian_success = 0;  ///< fractions of the random family
  bool geometric_reaches_all_cases = false;              ///< every case < 1 cm
  bool lagrangian_misses_all_cases = false;              ///< every case > 5 cm
  bool geometric_random_ok = false;                      ///< geometric_success >= 0.99
  bool all_expected() const {
    return geometric_reaches_all_cases && lagrangian_misses_all_cases && geometric_random_ok;
  }
};

using ProgressFn = void (*)(const char* line);

/// Runs one case with one fabric kind (exposed for tests).
PlanarRun run_planar_case(const PlanarConfig& config, const PlanarCase& c, PolicyForm form);

/// The seeded random family: the samples (targets, obstacles), not yet run.
/// base_restricted: the main family (base joint within random_base_span_rad
/// of its default, elbows in the default's sense if random_default_posture);
/// false: the full joint box (reported for information).
std::vector<RandomSample> make_random_family(const PlanarConfig& config, bool base_restricted);

PlanarResult run_planar(const PlanarConfig& config, ProgressFn progress = nullptr);

/// {"experiment":"planar","cases":[{"case":1,"fabric":"geometric","final_error_m":...},...],
///  "random":{"n":...,"geometric_success":...,"lagrangian_success":...}}
std::string planar_json(const PlanarConfig& config, const PlanarResult& result);

std::string write_planar_outputs(const std::string& dir, const PlanarConfig& config,
                                 const PlanarResult& result);

}  // namespace loom::sim::paper
