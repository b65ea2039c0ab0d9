#pragma once
// A replay recorder fed by a PandaController run (loom-panda --virtual, the
// paper's sim plant, a fault case): per cycle the arm's true joint positions,
// the controller's current target and the limit ratios of what it transmitted
// (its supervisor::TrajectoryMeter, judged as the supervisor judges); per controller
// event a line on the time line (target reached, missed, supervisor stop).
// Host-only.
#include <span>
#include <string>

#include "loom/platform/controller/controller.hpp"
#include "loom/sim/replay/replay_recorder.hpp"

namespace loom::sim::replay {

class ControllerReplay {
 public:
  /// `tour`: the controller's targets, in order (the goal indices refer to it).
  ControllerReplay(const panda::CubbyFabricModel& model, std::span<const controller::Target> tour,
                   double sample_period_s = 0.02);

  /// After the controller's cycle: the time, the arm's true joint positions (rad).
  void on_cycle(double t_s, const Vec<panda::dof>& arm_q, const controller::PandaController& c);
  /// A controller event (as polled): reached, missed, supervisor stop and the end go on the time line.
  void on_event(const controller::ControllerEvent& e);

  ReplayRecorder& recorder() { return recorder_; }

 private:
  ReplayRecorder recorder_;
  std::vector<std::string> names_;
};

}  // namespace loom::sim::replay
