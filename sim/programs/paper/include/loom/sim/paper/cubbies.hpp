#pragma once
// The paper's Franka cubby experiments (section "Franka Arm Experiments",
// "Experiment Results"): every ordered pair of the ten cubbies on several robot
// bases, the layer ablation, and path consistency across execution speeds.
// Host-only (results in std::vector).
#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "loom/robots/panda/cubby_fabric.hpp"
#include "loom/platform/supervisor/trajectory_meter.hpp"

namespace loom::sim::paper {

/// A robot base pose in the cubby world, with the name the report uses.
struct CubbyBase {
  std::string name;
  panda::BasePose pose;
};

/// Nominal, rotated 30 degrees counter-clockwise, and the perturbed bases of
/// the paper: (-0.1 m, +-0.1 m, +-pi/6) and (-0.1 m, +-0.1 m, 0).
std::vector<CubbyBase> paper_bases();

/// What moves the arm in a run.
enum class CubbyPlant {
  /// The controller of platform/controller (PandaController, lockstep.hpp)
  /// against sim's simulated arm -- rigid-body dynamics, seven virtual CiA 402
  /// drives with their own position loops -- on the in-process virtual bus, in
  /// lockstep: exactly reproducible. Measured on the arm's true state.
  sim,
  /// The motion generator's output is taken as the arm's state (perfect tracking).
  ideal,
};
const char* to_string(CubbyPlant p);

struct CubbyRunOptions {
  CubbyPlant plant = CubbyPlant::sim;
  int layers = 3;
  double speed_m_s = -1;     ///< end-effector execution speed; <= 0: the fabric's default
  double time_limit_s = 10;  ///< per target (the paper gives none; ours)
  /// Ideal plant: time to settle in the start cubby first, judged like the second leg (the
  /// start cubby must be reached), so the same limit by default. (Sim plant: the controller
  /// reaches the start cubby as its first target, within time_limit_s, and dwells there
  /// ControllerOptions::dwell_ns before the second.)
  double settle_s = 10;
  /// Sim plant: the controller's dwell at each reached target before the next
  /// goal (ControllerOptions::dwell_ns; loom-panda's default 0.2 s).
  double dwell_s = 0.2;
  double reach_tolerance_m = 0.01;
  /// A target counts as reached (time_to_target_s) within reach_tolerance_m and with the joint
  /// speed |qd| below this [rad/s]; <= 0: 0.1 rad/s per m/s of the execution speed, i.e. a stop
  /// criterion that scales with the speed (what a comparison of speeds needs: a fixed threshold
  /// is relatively stricter at higher speeds and makes the tour switch targets later there).
  double reach_joint_speed_rad_s = 0.05;
  /// Hold the generated motion to the Panda's velocity, acceleration and jerk
  /// limits (90 %). Off: the fabric's own integral curves, as the paper's
  /// path-consistency experiment studies them (ideal plant only: the
  /// controller always limits, and its supervisor enforces the limits).
  bool motion_limits = true;
  /// Tours: go on to the next target as soon as this one is reached.
  bool advance_when_reached = false;
  /// Fabric parameters changed for this run (`--set NAME=VALUE`, names in
  /// fabric_param_names()), applied after the defaults of robots/panda: for
  /// trying a change of the fabric's tuning without rebuilding it.
  std::vector<std::pair<std::string, double>> fabric_params;
};

/// The CubbyFabricParams fields --set can change, space-separated.
const char* fabric_param_names();
/// Sets one of them; false if `name` is not one.
bool set_fabric_param(panda::CubbyFabricParams& params, const std::string& name, double value);

/// Our own contact check: capsules around the Panda's links (a model separate
/// from the fabric's 59 collision spheres) against the scene walls, the table
/// included. Both plants; the sim plant adds the simulator's check (sim/scene:
/// Franka's coarse collision capsules against the shelf walls).
struct ContactEvent {
  double t_s = 0;
  int capsule = -1;
  double depth_m = 0;
};
int capsule_count();
const char* capsule_name(int i);
/// Largest penetration of any capsule into any wall at configuration q (<= 0: none), and which capsule
/// (infinity and -1 when q is not finite: no arm to measure counts as the deepest contact).
double capsule_penetration(const panda::CubbyScene& scene, const Vec<panda::dof>& q, int* capsule);

struct PairResult {
  int from = -1, to = -1;
  bool reached = false;  ///< within tolerance at the end, inside the target cubby
  bool success = false;  ///< start cubby reached first, then reached, no contact, no joint-limit violation
  double final_error_m = 0;
  double time_to_target_s = -1;  ///< first time within tolerance and nearly at rest
  double time_within_tolerance_s = -1;  ///< first time within reach_tolerance_m (moving or not)
  double path_length_m = 0;      ///< end-effector path length
  double min_clearance_m = 0;    ///< fabric's sphere-to-wall clearance, minimum over the run
  /// Contacts: sim plant, the contact events of the simulator's check
  /// (sim/scene ContactMonitor, a (link, wall) pair starting to touch) during
  /// the move, plus the cycles our capsule check flags; ideal plant, the
  /// cycles our capsule check flags.
  int contacts = 0;
  double max_depth_m = 0;
  bool limit_violation = false;  ///< a joint outside the Panda's limits (the arm's state)
  bool start_reached = true;     ///< the arm reached the start cubby first (run_pair)
  // Sim plant only.
  bool supervisor_fault = false;  ///< the controller's run ended in a supervisor fault
  std::string note;               ///< why it failed, in words (empty if it did not)
};

/// The trajectory of one run, for plots, path consistency and replay pages: one
/// sample per control step (1 ms).
struct CubbyTrace {
  std::vector<double> t;
  std::vector<Vec<panda::dof>> q;
  std::vector<Vec<3>> ee;
  std::vector<double> speed;
  std::vector<int> goal;  ///< the cubby that is the goal (scene index)
  /// The commanded trajectory's limit ratios (supervisor::TrajectoryMeter::last;
  /// sim plant: the controller's, of what it transmitted; ideal plant: of the
  /// trace's own positions, which are the command).
  std::vector<supervisor::TrajectoryRatios> command;
};

/// The verdict of a pair from its two legs: `move` (from the start cubby to the
/// target) judged with `start` (to the start cubby). The pair fails if the start
/// was not reached, or had a contact or a joint-limit violation on the way; those
/// count to the pair's contacts, depth, limit violation and clearance.
PairResult judged_with_start(PairResult move, const PairResult& start);

/// One run: settle in cubby `from`, then go to cubby `to` (indices into the
/// scene). Sim plant: the arm starts at rest in the default configuration
/// nearest `from`; the controller's tour is {from, to}.
PairResult run_pair(const panda::CubbyFabricModel& model, int from, int to, const CubbyRunOptions& options,
                    CubbyTrace* trace = nullptr);

/// The same for any two goals (points in cubbies, robot frame): settle at `start`, then go to `goal`.
/// Success as run_pair's: within the reach tolerance of goal.target, inside cubby goal.cubby.
PairResult run_between(const panda::CubbyFabricModel& model, const panda::CubbyGoal& start,
                       const panda::CubbyGoal& goal, const CubbyRunOptions& options,
                       CubbyTrace* trace = nullptr);

/// The random cubby family (`loom-paper cubbies --random N --seed S`): problems the sweep does not
/// name, drawn as the paper perturbs its setting -- the base anywhere in a box around the nominal
/// pose, the start and the target anywhere inside two different reachable cubbies.
struct RandomCubbyFamily {
  double base_xy_m = 0.1;          ///< base x and y uniform in [-base_xy_m, base_xy_m]
  double base_yaw_rad = 0.61;      ///< base yaw uniform in [-base_yaw_rad, base_yaw_rad] (35 degrees)
  double wall_clearance_m = 0.03;  ///< every drawn point at least this far from every wall and
                                   ///< behind the cubby's opening plane by as much
  /// A drawn point is kept only where the Panda can hold its TCP there with Franka's capsules this
  /// far from every wall (hand_can_hold); negative: every point is kept. The Franka Hand is 0.21 m
  /// across in a cubby 0.28 m wide, and a point deep in a cubby can lie beyond the arm's reach
  /// from a base moved back, so a point 3 cm from the walls is not always a problem with a solution.
  double hand_clearance_m = 0.01;
};

/// One problem: where the robot stands, where the arm starts (at rest in the default
/// configuration nearest `start`, then brought to it) and where it is sent.
struct CubbyProblem {
  int index = 0;             ///< position in its family's sequence
  int points_rejected = 0;   ///< points drawn and dropped because the hand cannot hold them
  panda::BasePose base{};    ///< world frame
  panda::CubbyGoal start{};  ///< robot frame, as the fabric sees it
  panda::CubbyGoal goal{};   ///< robot frame
};

/// Whether the Panda can hold its TCP at `point` with Franka's capsules (their covering spheres)
/// at least `clearance_m` from every wall and every joint inside its limits: a search over
/// configurations from the default ones, the hand rolled by 0 and +-90 degrees. The
/// configuration found goes to `q_out`.
bool hand_can_hold(const panda::CubbyScene& scene, const Vec<3>& point, double clearance_m,
                   Vec<panda::dof>* q_out = nullptr);

/// Problem `index` of the family drawn with `seed`: the same on every run of one build (its own
/// 64-bit Mersenne twister, std::mt19937_64, and the mapping to [0, 1) spelled out, not
/// std::uniform_real_distribution). Cubbies uniform among the reachable ones (start != target), the
/// points uniform inside each cubby's 0.3 m box, kept where they are clear of every wall.
CubbyProblem random_cubby_problem(std::uint64_t seed, int index, const RandomCubbyFamily& family = {});

struct RandomSweepResult {
  std::uint64_t seed = 0;
  int n = 0, successes = 0, contacts = 0, limit_violations = 0;
  double mean_time_s = 0;  ///< over the problems that reached their target
  double min_clearance_m = 0;
  std::vector<CubbyProblem> problems;
  std::vector<PairResult> results;
  double success_rate() const { return n > 0 ? double(successes) / n : 0; }
};

/// Problems first .. first + n - 1 of the family drawn with `seed`, each run with run_between.
RandomSweepResult run_random(std::uint64_t seed, int first, int n, const CubbyRunOptions& options,
                             const RandomCubbyFamily& family = {},
                             const std::function<void(const std::string&)>& progress = nullptr);

/// A tour through several cubbies from the default configuration nearest the first
/// (sim plant: the controller's tour, each target done on reaching it plus its dwell).
std::vector<PairResult> run_tour(const panda::CubbyFabricModel& model, const std::vector<int>& cubbies,
                                 const CubbyRunOptions& options, CubbyTrace* trace = nullptr);

struct SweepSummary {
  std::string base;
  std::string plant;
  int n = 0, successes = 0, contacts = 0, limit_violations = 0;
  double mean_time_s = 0;         ///< over the pairs that reached their target
  double mean_path_length_m = 0;  ///< end-effector path, over the successful pairs
  double min_clearance_m = 0;
  std::vector<PairResult> pairs;
  double success_rate() const { return n > 0 ? double(successes) / n : 0; }
};

/// All ordered pairs (or the first `max_pairs` of them, in a fixed order) on one base.
/// With `on_trace`, each pair's trajectory is recorded and handed to it.
SweepSummary run_sweep(const CubbyBase& base, const CubbyRunOptions& options, int max_pairs,
                       const std::function<void(const std::string&)>& progress,
                       const std::function<void(const PairResult&, const CubbyTrace&)>& on_trace = nullptr);

/// The paper's average arc-length integral of path `a` against path `b`
/// ("Experiment Results", the definition above Table config_path_diff):
///   L = (sum_t |qd_t| dt)^-1 sum_t c(q_t, Q) |qd_t| dt,
/// c(q_t, Q) the minimum distance from q_t to the path Q. Both paths are
/// polylines through their samples: |qd_t| dt is the length of a's segment
/// ending at q_t, and c the distance to the nearest point of b's polyline (not
/// only to its vertices, so sampling b coarser than the paper's 1 ms does not
/// add up to half a segment to every distance). Not symmetric in a and b.
double arc_length_integral(const std::vector<Vec<panda::dof>>& a, const std::vector<Vec<panda::dof>>& b);
/// The same in end-effector space (m), for comparison.
double arc_length_integral(const std::vector<Vec<3>>& a, const std::vector<Vec<3>>& b);

/// Path consistency across execution speeds (paper, "Experiment Results":
/// "Five different execution speeds are tested for the same task with targets
/// located in 7 different cubbies", Table config_path_diff).
struct SpeedsOptions {
  std::vector<double> speeds_m_s{0.5, 0.75, 1.0, 1.5, 2.0};
  /// The task: a tour through these cubbies (names in CubbyScene), one after the other.
  std::vector<std::string> tour{"front-mid-left",  "right-low", "front-low-center", "left-high",
                                "front-mid-right", "left-low",  "front-low-left"};
  /// ideal: the fabric's own integral curves (no motion limits, see CubbyRunOptions::motion_limits);
  /// sim: loom-panda's controller against the simulated arm (always limited).
  CubbyPlant plant = CubbyPlant::ideal;
  double time_limit_s = 10;                                   ///< per target
  int subsample = 10;                                         ///< 1 ms samples per path vertex
  std::vector<std::pair<std::string, double>> fabric_params;  ///< see CubbyRunOptions::fabric_params
};

struct SpeedRun {
  double speed_m_s = 0;
  int reached = 0;  ///< targets reached without contact or limit violation
  int targets = 0;
  double duration_s = 0;
  double joint_path_rad = 0;          ///< configuration-space arc length of the whole tour
  double ee_path_m = 0;               ///< end-effector arc length of the whole tour
  double peak_ee_speed_m_s = 0;       ///< the fastest the end effector went
  double peak_joint_speed_rad_s = 0;  ///< largest |qd| (all joints, 2-norm) over 10 ms
  /// Per joint, the largest |qd_i| (over 1 ms) divided by the Panda's velocity limit of joint i.
  std::array<double, panda::dof> peak_joint_speed_ratio{};
  double max_peak_joint_speed_ratio() const {
    return *std::max_element(peak_joint_speed_ratio.begin(), peak_joint_speed_ratio.end());
  }
  std::string note;                ///< why the first failing target failed (empty: none failed)
  std::vector<Vec<panda::dof>> q;  ///< subsampled joint path
  std::vector<Vec<3>> ee;          ///< subsampled end-effector path
  CubbyTrace trace;                ///< every 1 ms sample
};

struct SpeedsResult {
  std::vector<SpeedRun> runs;
  /// The paper's table: cell (i, j) = (L(i vs j) + L(j vs i)) / 2 in rad (the
  /// paper's table is symmetric; L itself is not), diagonal 0.
  std::vector<std::vector<double>> table;
  std::vector<std::vector<double>> directed;  ///< L(path i against path j), rad
  std::vector<std::vector<double>> ee_table;  ///< the same as `table` for the end-effector paths, m
};

/// The paper's Table config_path_diff (rad), rows and columns at 0.5, 0.75, 1.0, 1.5, 2.0 m/s.
inline constexpr double paper_path_table[5][5] = {{0.0, 0.0473, 0.0550, 0.0992, 0.1193},
                                                  {0.0473, 0.0, 0.0444, 0.0619, 0.0868},
                                                  {0.0550, 0.0444, 0.0, 0.0895, 0.1110},
                                                  {0.0992, 0.0619, 0.0895, 0.0, 0.0268},
                                                  {0.1193, 0.0868, 0.1110, 0.0268, 0.0}};

SpeedsResult run_speeds(const panda::CubbyFabricModel& model, const SpeedsOptions& options,
                        const std::function<void(const std::string&)>& progress = nullptr);

int cubbies_command(int argc, char** argv);
int speeds_command(int argc, char** argv);
int params_command(int argc, char** argv);

}  // namespace loom::sim::paper
