#pragma once
// The data of a replay page for one Panda run: the scene (cubby walls, targets
// and way points), the arm's collision model (Franka's capsules, the
// simulator's contact model, and the spheres covering them, which the fabric's
// clearance is measured on), and the run sampled every `sample_period_s`: the
// poses of the links, each covering sphere's clearance, the end effector, its
// speed, and the commanded trajectory's limit ratios. Written as one JSON file
// beside the run's CSV (format: docs/replay.md); scripts/replay makes the page.
//
//   ReplayRecorder rec(model);                // the run's CubbyFabricModel
//   rec.add_cubby_target(i);                  // the tour, in order
//   every cycle: rec.record(t_s, q, goal, ratios);
//   rec.write("out/arm.replay.json");
//
// Host-only: record() keeps a sample per interval (and the largest ratios of
// the cycles in it); the kinematics and clearances are computed at write().
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "loom/platform/supervisor/trajectory_meter.hpp"
#include "loom/robots/panda/cubby_fabric.hpp"

namespace loom::sim::replay {

/// The frames whose poses a sample holds, in order (link0..link7, hand).
inline constexpr std::array<panda::Frame, 9> replay_frames{
    panda::Frame::link0, panda::Frame::link1, panda::Frame::link2, panda::Frame::link3, panda::Frame::link4,
    panda::Frame::link5, panda::Frame::link6, panda::Frame::link7, panda::Frame::hand};

/// What the page says about the run besides its trajectory.
struct ReplayRunInfo {
  std::string label;    ///< the run's name on the page, e.g. "0.50 m/s", "layers 1-2"
  std::string group;    ///< runs of one page that belong together, e.g. "speeds"
  int order = 0;        ///< the run's place in its group on a page (scripts/replay sorts by it)
  std::string program;  ///< the command that made it
  std::string csv;      ///< the trajectory CSV beside the JSON (file name), may be empty
  /// Shown beside the plots, in order: e.g. {"outcome", "completed"}.
  std::vector<std::pair<std::string, std::string>> facts;
};

/// A target of the run, robot frame.
struct ReplayTarget {
  std::string name;
  Vec<3> point = Vec<3>::Zero();
  bool has_waypoint = false;
  Vec<3> waypoint = Vec<3>::Zero();  ///< the cubby's way point (paper, "Way-Point Attraction")
};

/// A frame's pose in the robot's base frame.
struct FramePose {
  Vec<3> position_m = Vec<3>::Zero();
  Eigen::Quaternion<Scalar> rotation = Eigen::Quaternion<Scalar>::Identity();
};

/// One kept sample with what the page draws of it.
struct ReplaySample {
  double t_s = 0;
  Vec<panda::dof> q = Vec<panda::dof>::Zero();
  int goal = -1;
  /// The commanded trajectory's limit ratios (supervisor::TrajectoryMeter::last), the largest of
  /// the cycles since the previous sample (this one included); NaN: not known.
  supervisor::TrajectoryRatios ratios{};
  std::array<FramePose, replay_frames.size()> poses{};  ///< of replay_frames
  /// Each covering sphere's clearance (m; < 0: inside a wall), as the fabric
  /// measures it: the centre's distance to the scene minus the radius.
  std::array<double, panda::cover_point_count> clearance{};
  double min_clearance_m = 0;
  Vec<3> end_effector = Vec<3>::Zero();  ///< the fabric's end-effector point (TCP)
  double speed_m_s = 0;                  ///< the end effector's mean speed since the previous sample
};

class ReplayRecorder {
 public:
  /// `model` must outlive the recorder; `sample_period_s` > 0.
  explicit ReplayRecorder(const panda::CubbyFabricModel& model, double sample_period_s = 0.02);

  void set_info(ReplayRunInfo info) { info_ = std::move(info); }
  ReplayRunInfo& info() { return info_; }
  void add_target(const ReplayTarget& t) { targets_.push_back(t); }
  /// The scene's cubby `cubby` (its target and way point) as the next target.
  void add_cubby_target(int cubby);
  /// A moment worth naming on the time line (a target reached, a fault).
  void add_event(double t_s, std::string text) { events_.emplace_back(t_s, std::move(text)); }

  /// One control cycle at time `t_s` (non-decreasing): the arm's joint positions,
  /// the goal (index into the targets, -1: none) and the commanded trajectory's
  /// ratios this cycle (NaN: not known, written as null). A sample is kept at the
  /// first cycle and then once `sample_period_s` has passed; its ratios are the
  /// largest since the last one.
  void record(double t_s, const Vec<panda::dof>& q, int goal,
              const supervisor::TrajectoryRatios& ratios = {});

  std::size_t sample_count() const { return samples_.size() + (pending_ ? 1 : 0); }
  const std::vector<ReplayTarget>& targets() const { return targets_; }

  /// The kept samples (the last cycle recorded is the final one), evaluated.
  std::vector<ReplaySample> evaluate() const;
  /// The JSON document of evaluate() and the scene.
  std::string to_json() const;
  /// Writes to_json() to `path`; "" on success, else why not.
  std::string write(const std::string& path) const;

 private:
  struct Sample {
    double t_s = 0;
    Vec<panda::dof> q = Vec<panda::dof>::Zero();
    int goal = -1;
    supervisor::TrajectoryRatios ratios{};
  };

  const panda::CubbyFabricModel* model_;
  double sample_period_s_;
  ReplayRunInfo info_;
  std::vector<ReplayTarget> targets_;
  std::vector<std::pair<double, std::string>> events_;
  std::vector<Sample> samples_;
  Sample last_{};             ///< the latest cycle
  bool pending_ = false;      ///< last_ is not in samples_
  supervisor::TrajectoryRatios since_{};  ///< the largest ratios since the last sample
  double next_sample_t_ = 0;  ///< the time from which the next sample is kept
};

/// Where the replay data of a trajectory CSV goes: "x.csv" -> "x.replay.json"
/// (another name gets ".replay.json" appended).
std::string replay_path_for(const std::string& csv_path);

}  // namespace loom::sim::replay
