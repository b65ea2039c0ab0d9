#pragma once
// How close a commanded joint trajectory comes to the Panda's limits, cycle by
// cycle: |velocity|, |acceleration| and |jerk| of the commanded positions over
// their limits, the largest over the joints, by backward differences at the
// control period. A run of judged cycles starts from the measured position at
// rest -- the rule the supervisor (platform/supervisor) and libfranka's rate
// limiter judge a command by. Host-only: for the fault campaign's invariants
// and the replay pages' plots.
#include <array>

#include "loom/core/scalar.hpp"
#include "loom/platform/controller/controller.hpp"
#include "loom/platform/supervisor/joint_limits.hpp"

namespace loom::replay {

inline constexpr int command_joints = controller::joint_count;

/// |commanded| / limit, the largest over the joints (1 = at a limit).
struct CommandRatios {
  Scalar velocity = 0, acceleration = 0, jerk = 0;
};

/// The larger of each ratio.
CommandRatios max_of(const CommandRatios& a, const CommandRatios& b);

class CommandRatioMeter {
 public:
  CommandRatioMeter(const supervisor::JointLimits<command_joints>& limits, Scalar period_s)
      : limits_(limits), period_s_(period_s) {}

  /// A cycle whose command is judged. `sent`: the positions transmitted (rad);
  /// `measured`: the measured positions, where the first judged cycle after
  /// unjudged ones starts, at rest. A joint whose command is not finite is left
  /// out of the differences after the first cycle (its last finite value stays).
  CommandRatios judge(const std::array<Scalar, command_joints>& sent, const Vec<command_joints>& measured);
  /// A cycle whose command is not judged: the next judged one starts at rest again.
  void skip() { judging_ = false; }
  bool judging() const { return judging_; }

 private:
  supervisor::JointLimits<command_joints> limits_;
  Scalar period_s_;
  bool judging_ = false;
  std::array<Scalar, command_joints> prev_q_{}, prev_v_{}, prev_a_{};
};

/// Whether `c`'s command this cycle is judged: its supervisor commands motion
/// or the safe stop (state running or stopping, drive mode hold, follow or
/// decelerate) and the controller is not idle.
bool command_judged(const controller::PandaController& c);

/// The meter's step for a controller after its cycle: judged or skipped.
CommandRatios judge_controller(CommandRatioMeter& meter, const controller::PandaController& c);

}  // namespace loom::replay
