#pragma once
// The safety supervisor: checks every cycle, an explicit state machine with
// latched faults and a reason for every transition, and the safe stop.
//
// Per cycle (executive phases "supervise" before and after "compute"):
//   check_feedback(inputs)   -- feedback age, NaN/Inf, measured position,
//                               drive faults, EMCY, heartbeats, bus-off
//   check_command(command)   -- position, velocity, acceleration and jerk of
//                               the commanded trajectory, torque where
//                               commanded, NaN/Inf; returns what to send
// and, from the executive, report_deadline_misses().
//
// Rate limits are checked on the trajectory the drives receive: backward
// differences of commanded positions at the period dt (the same way
// libfranka's rate limiter judges a command stream), starting from the
// measured position at rest when running begins.
//
// States (see reason.hpp):
//   init -enable_requested-> enabling -drives_enabled-> running
//   running -stop_requested / any fault-> stopping
//   stopping -standstill_reached-> stopped (requested stop) or fault (faults latched)
//   stopping (quick stop) -quick_stop_complete-> fault
//   stopped -enable_requested-> enabling;  init/enabling/stopped -fault-> fault
//   fault -reset_accepted-> init   (only when no fault condition is present)
// The safe action in stopping: a deceleration to zero within the acceleration
// and jerk limits, then hold (StopTrajectory); or, where feedback is gone
// (stale, NaN, heartbeat, bus-off, drive fault, EMCY), the drives' quick stop.
#include <array>
#include <cmath>
#include <cstdint>

#include "loom/core/scalar.hpp"
#include "loom/platform/supervisor/joint_limits.hpp"
#include "loom/platform/supervisor/reason.hpp"
#include "loom/platform/supervisor/stop_trajectory.hpp"

namespace loom::supervisor {

struct SupervisorConfig {
  std::uint64_t period_ns = 1'000'000;
  /// Feedback older than this is stale. 3 periods: libfranka tolerates 3 lost
  /// packets at 1 kHz (kTolNumberPacketsLost, panda_limits.csv).
  std::uint64_t max_feedback_age_ns = 3'000'000;
  /// A drive whose last heartbeat is older than this is lost (0: not checked).
  std::uint64_t heartbeat_timeout_ns = 100'000'000;
  std::uint64_t enable_timeout_ns = 500'000'000;
  /// How long the drives' quick stop is given before the supervisor calls it
  /// complete (their quick-stop ramp; CiA 402 object 0x6085).
  std::uint64_t quick_stop_duration_ns = 500'000'000;
  /// Fraction of the acceleration and jerk limits the safe stop uses.
  Scalar stop_margin = Scalar(0.95);
  /// While running or decelerating, a measured position farther than this from
  /// the last transmitted position is a tracking error (a frozen or jumping
  /// encoder value, a joint that does not follow). The feedback may be up to
  /// max_feedback_age_ns old, and a checked position goes out one period later
  /// (the cycle sends the previous period's set-points, platform/exec), so the
  /// window checked is this plus that age and one period at each joint's
  /// velocity limit. 0: not checked.
  Scalar max_tracking_error_rad = 0;
};

/// What the drives report each cycle (from the protocol layer).
template <int N>
struct SupervisorInputs {
  std::uint64_t now_ns = 0;
  std::array<Scalar, N> position{};                   ///< measured, rad
  std::array<Scalar, N> velocity{};                   ///< measured, rad/s
  std::array<Scalar, N> torque{};                     ///< measured, Nm
  std::array<std::uint64_t, N> feedback_stamp_ns{};   ///< arrival of each joint's latest feedback
  std::array<std::uint64_t, N> heartbeat_stamp_ns{};  ///< arrival of each drive's latest heartbeat
  std::array<bool, N> drive_enabled{};                ///< operation enabled (CiA 402)
  std::array<bool, N> drive_fault{};                  ///< fault bit set
  std::array<bool, N> emergency{};                    ///< an EMCY with a nonzero error code is active
  /// this period brought more feedback frames of the drive than it sends (Reason::feedback_conflict)
  std::array<bool, N> feedback_conflict{};
  bool bus_off = false;
};

/// The controller's command for this cycle.
template <int N>
struct JointCommand {
  std::array<Scalar, N> position{};  ///< rad (CSP target)
  std::array<Scalar, N> velocity{};  ///< rad/s (feed-forward)
  std::array<Scalar, N> torque{};    ///< Nm, checked only if torque_commanded
  bool torque_commanded = false;
};

enum class DriveMode : std::uint8_t {
  disabled,    ///< no motion command (init)
  hold,        ///< hold the given position
  follow,      ///< the controller's command, checked
  decelerate,  ///< the safe stop's trajectory
  quick_stop,  ///< command the drives' quick stop
};

constexpr const char* to_string(DriveMode m) {
  switch (m) {
    case DriveMode::disabled:
      return "disabled";
    case DriveMode::hold:
      return "hold";
    case DriveMode::follow:
      return "follow";
    case DriveMode::decelerate:
      return "decelerate";
    case DriveMode::quick_stop:
      return "quick stop";
  }
  return "unknown";
}

/// What to transmit this cycle.
template <int N>
struct DriveOutput {
  DriveMode mode = DriveMode::disabled;
  std::array<Scalar, N> position{};
  std::array<Scalar, N> velocity{};
  std::array<Scalar, N> torque{};
  bool torque_mode = false;
};

struct Transition {
  State from = State::init;
  State to = State::init;
  Reason reason = Reason::none;
  int joint = -1;  ///< the joint that caused it, -1 if none
  std::uint64_t time_ns = 0;
};

/// The outcome of a check or a request: none/accepted, or why not.
struct Verdict {
  Reason reason = Reason::none;
  int joint = -1;
  constexpr bool ok() const { return reason == Reason::none; }
};

template <int N>
class Supervisor {
 public:
  static constexpr int transition_log_size = 32;

  Supervisor(const JointLimits<N>& limits, const SupervisorConfig& config = {})
      : limits_(limits), config_(config) {
    dt_ = static_cast<Scalar>(config_.period_ns) * Scalar(1e-9);
    limits_valid_ = is_valid(limits_) && config_.period_ns > 0;
  }

  // --- requests ---------------------------------------------------------

  /// init or stopped -> enabling, if no fault condition is present.
  Verdict request_enable() {
    if (!limits_valid_) return {Reason::refused_invalid_limits, -1};
    if (state_ != State::init && state_ != State::stopped) return {Reason::refused_not_ready, -1};
    if (!active_.empty()) return {active_.first(), active_joint_};
    enable_start_ns_ = now_ns_;
    transition(State::enabling, Reason::enable_requested, -1);
    return {};
  }

  /// running -> stopping (deceleration); enabling -> stopped.
  Verdict request_stop() {
    if (state_ == State::running) {
      begin_stop(Reason::stop_requested, -1, false);
      return {};
    }
    if (state_ == State::enabling) {
      transition(State::stopped, Reason::stop_requested, -1);
      hold_position_ = inputs_.position;
      return {};
    }
    return {Reason::refused_not_ready, -1};
  }

  /// The executive missed its deadline too often in a row.
  void report_deadline_misses() { raise(Reason::deadline_misses, -1); }

  /// fault -> init, only once no fault condition is present any more (checked
  /// on the latest inputs and command). Clears the latched faults.
  Verdict reset() {
    if (state_ != State::fault) return {Reason::refused_not_in_fault, -1};
    if (!active_.empty()) return {active_.first(), active_joint_};
    latched_.clear();
    first_fault_ = {};
    quick_stopped_ = false;
    transition(State::init, Reason::reset_accepted, -1);
    return {};
  }

  // --- per-cycle checks ---------------------------------------------------

  /// Checks the feedback; call before compute. Returns the first problem found.
  Verdict check_feedback(const SupervisorInputs<N>& in) {
    inputs_ = in;
    now_ns_ = in.now_ns;
    clear_feedback_conditions();
    Verdict first;
    auto flag = [&](Reason r, int j) {
      active_.add(r);
      if (first.ok()) first = {r, j};
    };
    if (in.bus_off) flag(Reason::bus_off, -1);
    for (int j = 0; j < N; ++j) {
      if (!std::isfinite(in.position[j]) || !std::isfinite(in.velocity[j]) || !std::isfinite(in.torque[j]))
        flag(Reason::non_finite_feedback, j);
      if (in.now_ns > in.feedback_stamp_ns[j] &&
          in.now_ns - in.feedback_stamp_ns[j] > config_.max_feedback_age_ns)
        flag(Reason::feedback_stale, j);
      if (config_.heartbeat_timeout_ns != 0 && in.now_ns > in.heartbeat_stamp_ns[j] &&
          in.now_ns - in.heartbeat_stamp_ns[j] > config_.heartbeat_timeout_ns)
        flag(Reason::heartbeat_lost, j);
      if (in.drive_fault[j]) flag(Reason::drive_fault, j);
      if (in.emergency[j]) flag(Reason::emergency_message, j);
      if (in.feedback_conflict[j]) flag(Reason::feedback_conflict, j);
      if (std::isfinite(in.position[j]) &&
          (in.position[j] < limits_.position_min[j] || in.position[j] > limits_.position_max[j]))
        flag(Reason::feedback_position_limit, j);
      if (tracking_checked() && std::isfinite(in.position[j]) &&
          std::fabs(in.position[j] - output_.position[j]) > tracking_window(j))
        flag(Reason::tracking_error, j);
    }
    if (!first.ok()) active_joint_ = first.joint;

    // In init a missing or bad feedback only blocks enabling; elsewhere it is a fault.
    if (!first.ok() && state_ != State::init) raise_all_active_feedback(first);

    if (state_ == State::enabling && first.ok()) {
      bool all_enabled = true;
      for (int j = 0; j < N; ++j) all_enabled = all_enabled && in.drive_enabled[j];
      if (all_enabled) {
        // Running starts at the measured position, at rest.
        cmd_q_ = in.position;
        cmd_v_ = {};
        cmd_a_ = {};
        transition(State::running, Reason::drives_enabled, -1);
      } else if (now_ns_ - enable_start_ns_ > config_.enable_timeout_ns) {
        raise(Reason::enable_timeout, -1);
      }
    }
    return first;
  }

  /// Checks the controller's command; call after compute. Returns what to
  /// transmit: the command itself while it is safe, else the safe action.
  const DriveOutput<N>& check_command(const JointCommand<N>& cmd) {
    last_command_verdict_ = evaluate_command(cmd);
    switch (state_) {
      case State::init:
        output_ = {};
        output_.mode = DriveMode::disabled;
        break;
      case State::enabling:
        make_hold(inputs_.position);
        break;
      case State::running:
        if (last_command_verdict_.ok()) {
          follow(cmd);
        } else {
          begin_stop(last_command_verdict_.reason, last_command_verdict_.joint, false);
          advance_stop();
        }
        break;
      case State::stopping:
        advance_stop();
        break;
      case State::stopped:
        make_hold(hold_position_);
        break;
      case State::fault:
        if (quick_stopped_) {
          output_.mode = DriveMode::quick_stop;
        } else {
          make_hold(hold_position_);
        }
        break;
    }
    return output_;
  }

  // --- observers ----------------------------------------------------------

  State state() const { return state_; }
  /// Faults seen since the last reset.
  const FaultSet& latched() const { return latched_; }
  /// Fault conditions present on the latest inputs and command.
  const FaultSet& active() const { return active_; }
  /// The fault that started the current stop / fault, with its joint.
  Verdict first_fault() const { return first_fault_; }
  const DriveOutput<N>& output() const { return output_; }
  Verdict last_command_verdict() const { return last_command_verdict_; }
  bool quick_stopped() const { return quick_stopped_; }
  const JointLimits<N>& limits() const { return limits_; }

  std::uint32_t transition_count() const { return transitions_; }
  /// The i-th most recent transition (0 = latest); i < min(count, log size).
  const Transition& transition_back(std::uint32_t i) const {
    return log_[(transitions_ - 1 - i) % transition_log_size];
  }
  const Transition& last_transition() const { return transition_back(0); }

 private:
  void transition(State to, Reason reason, int joint) {
    Transition& t = log_[transitions_ % transition_log_size];
    t.from = state_;
    t.to = to;
    t.reason = reason;
    t.joint = joint;
    t.time_ns = now_ns_;
    ++transitions_;
    state_ = to;
    state_since_ns_ = now_ns_;
  }

  /// The tracking check applies while the drives follow positions we sent:
  /// running, or the deceleration (not the drives' quick stop).
  bool tracking_checked() const {
    if (config_.max_tracking_error_rad <= 0) return false;
    const bool following = output_.mode == DriveMode::follow || output_.mode == DriveMode::decelerate;
    return following && (state_ == State::running || (state_ == State::stopping && !quick_stopped_));
  }
  Scalar tracking_window(int j) const {
    const Scalar age_s = static_cast<Scalar>(config_.max_feedback_age_ns + config_.period_ns) * Scalar(1e-9);
    return config_.max_tracking_error_rad + age_s * limits_.velocity_max[j];
  }

  void clear_feedback_conditions() {
    const Reason feedback_reasons[] = {Reason::bus_off,
                                       Reason::non_finite_feedback,
                                       Reason::feedback_stale,
                                       Reason::heartbeat_lost,
                                       Reason::drive_fault,
                                       Reason::emergency_message,
                                       Reason::feedback_position_limit,
                                       Reason::tracking_error,
                                       Reason::feedback_conflict};
    for (Reason r : feedback_reasons) active_.remove(r);
  }

  void raise_all_active_feedback(Verdict first) {
    // Latch every present condition; the first one names the transition.
    raise(first.reason, first.joint);
    for (auto r = static_cast<unsigned>(first_fault_reason); r <= static_cast<unsigned>(last_fault_reason);
         ++r)
      if (active_.has(static_cast<Reason>(r)) && static_cast<Reason>(r) != first.reason)
        raise(static_cast<Reason>(r), -1);
  }

  /// Latches a fault and moves to the safe state for the current state.
  void raise(Reason r, int joint) {
    // In init nothing moves and nothing is enabled: conditions stay visible in
    // active() and refuse enabling; nothing is latched.
    if (state_ == State::init) return;
    const bool new_fault = !latched_.has(r);
    latched_.add(r);
    if (first_fault_.ok()) first_fault_ = {r, joint};
    switch (state_) {
      case State::running:
        begin_stop(r, joint, is_feedback_loss(r));
        break;
      case State::stopping:
        // Feedback lost during a deceleration: hand over to the drives' quick stop.
        if (is_feedback_loss(r) && !quick_stopped_) {
          quick_stopped_ = true;
          transition(State::stopping, r, joint);
        }
        break;
      case State::enabling:
      case State::stopped:
        quick_stopped_ = is_feedback_loss(r);
        hold_position_ = state_ == State::stopped ? hold_position_ : inputs_.position;
        transition(State::fault, r, joint);
        break;
      case State::init:
        break;
      case State::fault:
        if (new_fault && is_feedback_loss(r)) quick_stopped_ = true;
        break;
    }
  }

  void begin_stop(Reason r, int joint, bool quick) {
    quick_stopped_ = quick;
    if (!quick) stop_.start(cmd_q_, cmd_v_, cmd_a_, limits_, dt_, config_.stop_margin);
    transition(State::stopping, r, joint);
  }

  void advance_stop() {
    if (quick_stopped_) {
      output_.mode = DriveMode::quick_stop;
      output_.position = cmd_q_;
      output_.velocity = {};
      output_.torque = {};
      output_.torque_mode = false;
      if (now_ns_ - state_since_ns_ >= config_.quick_stop_duration_ns)
        transition(State::fault, Reason::quick_stop_complete, -1);
      return;
    }
    const bool done = stop_.step();
    output_.mode = DriveMode::decelerate;
    output_.position = stop_.position();
    output_.velocity = stop_.velocity();
    output_.torque = {};
    output_.torque_mode = false;
    if (done) {
      hold_position_ = stop_.position();
      transition(latched_.empty() ? State::stopped : State::fault, Reason::standstill_reached, -1);
    }
  }

  void make_hold(const std::array<Scalar, N>& q) {
    output_.mode = DriveMode::hold;
    output_.position = q;
    output_.velocity = {};
    output_.torque = {};
    output_.torque_mode = false;
  }

  void follow(const JointCommand<N>& cmd) {
    for (int j = 0; j < N; ++j) {
      const Scalar v = (cmd.position[j] - cmd_q_[j]) / dt_;
      cmd_a_[j] = (v - cmd_v_[j]) / dt_;
      cmd_v_[j] = v;
      cmd_q_[j] = cmd.position[j];
    }
    output_.mode = DriveMode::follow;
    output_.position = cmd.position;
    output_.velocity = cmd.velocity;
    output_.torque = cmd.torque;
    output_.torque_mode = cmd.torque_commanded;
  }

  /// Stateless checks update the command conditions in active_; the rate
  /// checks (against the accepted trajectory) run only while running.
  Verdict evaluate_command(const JointCommand<N>& cmd) {
    active_.remove(Reason::non_finite_command);
    active_.remove(Reason::command_position_limit);
    active_.remove(Reason::command_torque_limit);
    Verdict first;
    FaultSet found;
    auto flag = [&](Reason r, int j) {
      if (is_condition(r)) active_.add(r);
      found.add(r);
      if (first.ok()) first = {r, j};
    };
    for (int j = 0; j < N; ++j) {
      const bool finite = std::isfinite(cmd.position[j]) && std::isfinite(cmd.velocity[j]) &&
                          (!cmd.torque_commanded || std::isfinite(cmd.torque[j]));
      if (!finite) {
        flag(Reason::non_finite_command, j);
        continue;
      }
      if (cmd.position[j] < limits_.position_min[j] || cmd.position[j] > limits_.position_max[j])
        flag(Reason::command_position_limit, j);
      if (cmd.torque_commanded && std::fabs(cmd.torque[j]) > limits_.torque_max[j])
        flag(Reason::command_torque_limit, j);
      if (state_ != State::running) continue;
      const Scalar v = (cmd.position[j] - cmd_q_[j]) / dt_;
      const Scalar a = (v - cmd_v_[j]) / dt_;
      const Scalar jerk = (a - cmd_a_[j]) / dt_;
      if (std::fabs(v) > limits_.velocity_max[j] || std::fabs(cmd.velocity[j]) > limits_.velocity_max[j])
        flag(Reason::command_velocity_limit, j);
      if (std::fabs(a) > limits_.acceleration_max[j]) flag(Reason::command_acceleration_limit, j);
      if (std::fabs(jerk) > limits_.jerk_max[j]) flag(Reason::command_jerk_limit, j);
    }
    if (!first.ok()) {
      if (is_condition(first.reason)) active_joint_ = first.joint;
      if (state_ == State::running) {
        for (auto r = static_cast<unsigned>(first_fault_reason);
             r <= static_cast<unsigned>(last_fault_reason); ++r)
          if (found.has(static_cast<Reason>(r))) latched_.add(static_cast<Reason>(r));
        if (first_fault_.ok()) first_fault_ = first;
      }
    }
    return first;
  }

  JointLimits<N> limits_;
  SupervisorConfig config_;
  Scalar dt_;
  bool limits_valid_ = false;
  State state_ = State::init;
  FaultSet latched_;
  FaultSet active_;
  int active_joint_ = -1;
  Verdict first_fault_;
  Verdict last_command_verdict_;
  SupervisorInputs<N> inputs_;
  std::uint64_t now_ns_ = 0;
  std::uint64_t state_since_ns_ = 0;
  std::uint64_t enable_start_ns_ = 0;
  // The accepted commanded trajectory: last position, velocity, acceleration.
  std::array<Scalar, N> cmd_q_{}, cmd_v_{}, cmd_a_{};
  std::array<Scalar, N> hold_position_{};
  bool quick_stopped_ = false;
  StopTrajectory<N> stop_;
  DriveOutput<N> output_;
  Transition log_[transition_log_size];
  std::uint32_t transitions_ = 0;
};

}  // namespace loom::supervisor
