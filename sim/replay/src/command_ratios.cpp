#include "loom/sim/replay/command_ratios.hpp"

#include <cmath>

namespace loom::replay {

CommandRatios max_of(const CommandRatios& a, const CommandRatios& b) {
  return {std::fmax(a.velocity, b.velocity), std::fmax(a.acceleration, b.acceleration),
          std::fmax(a.jerk, b.jerk)};
}

CommandRatios CommandRatioMeter::judge(const std::array<Scalar, command_joints>& sent,
                                       const Vec<command_joints>& measured) {
  CommandRatios r;
  const Scalar dt = period_s_;
  auto add = [&](int j, Scalar v, Scalar a, Scalar jerk) {
    r.velocity = std::fmax(r.velocity, std::fabs(v) / limits_.velocity_max[j]);
    r.acceleration = std::fmax(r.acceleration, std::fabs(a) / limits_.acceleration_max[j]);
    r.jerk = std::fmax(r.jerk, std::fabs(jerk) / limits_.jerk_max[j]);
    prev_q_[j] = sent[j];
    prev_v_[j] = v;
    prev_a_[j] = a;
  };
  for (int j = 0; j < command_joints; ++j) {
    if (!judging_) {
      // From rest at the measured position.
      const Scalar v = (sent[j] - measured(j)) / dt;
      add(j, v, v / dt, v / dt / dt);
    } else if (std::isfinite(sent[j])) {
      const Scalar v = (sent[j] - prev_q_[j]) / dt;
      const Scalar a = (v - prev_v_[j]) / dt;
      add(j, v, a, (a - prev_a_[j]) / dt);
    }
  }
  judging_ = true;
  return r;
}

bool command_judged(const controller::PandaController& c) {
  const supervisor::State ss = c.supervisor().state();
  const supervisor::DriveMode mode = c.supervisor().output().mode;
  const bool positioned = mode == supervisor::DriveMode::hold || mode == supervisor::DriveMode::follow ||
                          mode == supervisor::DriveMode::decelerate;
  return (ss == supervisor::State::running || ss == supervisor::State::stopping) && positioned &&
         c.phase() != controller::Phase::idle;
}

CommandRatios judge_controller(CommandRatioMeter& meter, const controller::PandaController& c) {
  if (!command_judged(c)) {
    meter.skip();
    return {};
  }
  return meter.judge(c.sent_position(), c.measured_position());
}

}  // namespace loom::replay
