#pragma once
// Master-side CiA 402 state machine for one drive: brings it to operation
// enabled, resets faults present at start-up, performs quick stop, shutdown and
// disable voltage, and detects drives that do not answer. Time comes in as
// now_ns; nothing here reads a clock.
//
// Use per cycle: on_statusword() for every statusword received (TPDO), then
// controlword(now_ns) gives the word to send in this cycle's RPDO.
#include <cstdint>

#include "loom/platform/cia402/statusword.hpp"

namespace loom::cia402 {

/// Timeouts that differ between drives (all in ns).
struct DriveTimeouts {
  /// No statusword at all since the request: the drive never answered.
  std::uint64_t first_feedback_ns = 2'000'000'000;
  /// Each state transition (one command) must complete within this.
  std::uint64_t transition_ns = 200'000'000;
  /// Statuswords must keep coming at least this often once the drive answered.
  std::uint64_t feedback_ns = 50'000'000;
  /// Not ready to switch on (drive self test) may last this long.
  std::uint64_t not_ready_ns = 5'000'000'000;
  /// Quick stop must reach quick stop active (or switch on disabled) within this.
  std::uint64_t quick_stop_ns = 1'000'000'000;
  /// Fault reset attempts before giving up (each waits transition_ns).
  std::uint8_t fault_reset_attempts = 3;
};

enum class DriveGoal : std::uint8_t {
  none,                ///< do nothing: send disable voltage
  operation_enabled,   ///< enable and hold enabled
  quick_stop,          ///< stop with the quick-stop ramp, hold
  ready_to_switch_on,  ///< shutdown: power stage off, ready for re-enable
  switch_on_disabled,  ///< disable voltage
};

enum class [[nodiscard]] DriveMachineStatus : std::uint8_t {
  idle,                ///< no goal
  in_progress,         ///< moving towards the goal
  reached,             ///< the drive is in the goal state
  fault,               ///< the drive faulted while enabled (latched; clear() then request again)
  fault_reset_failed,  ///< the start-up fault would not clear
  timed_out,           ///< a transition did not complete in time (latched)
  no_feedback,         ///< the drive never answered, or stopped answering (latched)
  unknown_state,       ///< the drive reports a statusword no state has (latched)
};

constexpr const char* to_string(DriveMachineStatus s) {
  switch (s) {
    case DriveMachineStatus::idle:
      return "idle";
    case DriveMachineStatus::in_progress:
      return "in progress";
    case DriveMachineStatus::reached:
      return "reached";
    case DriveMachineStatus::fault:
      return "drive fault";
    case DriveMachineStatus::fault_reset_failed:
      return "fault reset failed";
    case DriveMachineStatus::timed_out:
      return "transition timed out";
    case DriveMachineStatus::no_feedback:
      return "no feedback from drive";
    case DriveMachineStatus::unknown_state:
      return "unknown statusword";
  }
  return "unknown";
}

/// True for the latched failure statuses (the supervisor must act; clear() resets).
constexpr bool is_failure(DriveMachineStatus s) {
  return s == DriveMachineStatus::fault || s == DriveMachineStatus::fault_reset_failed ||
         s == DriveMachineStatus::timed_out || s == DriveMachineStatus::no_feedback ||
         s == DriveMachineStatus::unknown_state;
}

class DriveStateMachine {
 public:
  constexpr DriveStateMachine() = default;
  constexpr explicit DriveStateMachine(const DriveTimeouts& t) : timeouts_(t) {}

  /// Set a goal. Ignored while a failure is latched (call clear() first), so a
  /// fault can never be reset by a late re-request from an unaware caller.
  constexpr bool request(DriveGoal goal, std::uint64_t now_ns) {
    if (is_failure(status_)) return false;
    if (goal == goal_ && status_ != DriveMachineStatus::idle) return true;
    goal_ = goal;
    status_ = goal == DriveGoal::none ? DriveMachineStatus::idle : DriveMachineStatus::in_progress;
    requested_ns_ = now_ns;
    step_started_ns_ = now_ns;
    fault_resets_ = 0;
    return true;
  }
  constexpr bool request_enable(std::uint64_t now_ns) {
    return request(DriveGoal::operation_enabled, now_ns);
  }
  constexpr bool request_quick_stop(std::uint64_t now_ns) {
    // A quick stop overrides a latched failure (it only ever makes things safer).
    if (is_failure(status_)) {
      goal_ = DriveGoal::quick_stop;
      return true;
    }
    return request(DriveGoal::quick_stop, now_ns);
  }
  constexpr bool request_shutdown(std::uint64_t now_ns) {
    return request(DriveGoal::ready_to_switch_on, now_ns);
  }
  constexpr bool request_disable(std::uint64_t now_ns) {
    return request(DriveGoal::switch_on_disabled, now_ns);
  }

  /// Forget a latched failure and the goal (the drive gets disable voltage).
  constexpr void clear() {
    status_ = DriveMachineStatus::idle;
    goal_ = DriveGoal::none;
    fault_resets_ = 0;
  }

  /// A statusword arrived at now_ns.
  constexpr void on_statusword(std::uint16_t sw, std::uint64_t now_ns) {
    const DriveState previous = state_;
    statusword_ = sw;
    state_ = decode_state(sw);
    last_feedback_ns_ = now_ns;
    has_feedback_ = true;
    if (state_ != previous) step_started_ns_ = now_ns;
    const bool fault_now = state_ == DriveState::fault || state_ == DriveState::fault_reaction_active;
    // A fault while enabled (or while stopping) is latched: resetting it is the supervisor's decision.
    if (fault_now &&
        (previous == DriveState::operation_enabled || previous == DriveState::quick_stop_active ||
         status_ == DriveMachineStatus::reached) &&
        goal_ != DriveGoal::none && !is_failure(status_)) {
      status_ = DriveMachineStatus::fault;
      ++faults_;
    }
  }

  /// The controlword to send at now_ns; updates status (timeouts, goal reached).
  constexpr std::uint16_t controlword(std::uint64_t now_ns) {
    last_cw_ = compute(now_ns);
    return last_cw_;
  }

  constexpr DriveMachineStatus status() const { return status_; }
  constexpr DriveGoal goal() const { return goal_; }
  constexpr DriveState drive_state() const { return state_; }
  constexpr std::uint16_t last_statusword() const { return statusword_; }
  constexpr bool has_feedback() const { return has_feedback_; }
  constexpr std::uint32_t faults() const { return faults_; }
  constexpr std::uint8_t fault_resets() const { return fault_resets_; }
  constexpr const DriveTimeouts& timeouts() const { return timeouts_; }

 private:
  static constexpr std::uint64_t age(std::uint64_t now, std::uint64_t then) {
    return now > then ? now - then : 0;
  }

  constexpr std::uint16_t fail(DriveMachineStatus s, std::uint16_t safe_cw) {
    status_ = s;
    return safe_cw;
  }

  constexpr std::uint16_t compute(std::uint64_t now_ns) {
    using namespace controlword;
    // A latched failure: keep the drive safe. Quick stop if asked, otherwise remove power.
    if (is_failure(status_)) return goal_ == DriveGoal::quick_stop ? quick_stop : disable_voltage;
    if (goal_ == DriveGoal::none) return disable_voltage;

    // Feedback supervision.
    if (!has_feedback_) {
      if (age(now_ns, requested_ns_) > timeouts_.first_feedback_ns)
        return fail(DriveMachineStatus::no_feedback, disable_voltage);
      status_ = DriveMachineStatus::in_progress;
      return disable_voltage;  // drive still booting: wait, command nothing
    }
    if (age(now_ns, last_feedback_ns_) > timeouts_.feedback_ns)
      return fail(DriveMachineStatus::no_feedback,
                  goal_ == DriveGoal::quick_stop ? quick_stop : disable_voltage);

    const std::uint64_t in_step = age(now_ns, step_started_ns_);
    switch (goal_) {
      case DriveGoal::operation_enabled:
        return toward_enabled(now_ns, in_step);
      case DriveGoal::quick_stop:
        return toward_quick_stop(in_step);
      case DriveGoal::ready_to_switch_on:
        return toward_ready(now_ns, in_step);
      case DriveGoal::switch_on_disabled:
        return toward_disabled(in_step);
      case DriveGoal::none:
        break;
    }
    return disable_voltage;
  }

  constexpr std::uint16_t step(std::uint64_t in_step, std::uint16_t cw) {
    if (in_step > timeouts_.transition_ns)
      return fail(DriveMachineStatus::timed_out, controlword::disable_voltage);
    status_ = DriveMachineStatus::in_progress;
    return cw;
  }

  constexpr std::uint16_t fault_reset_step(std::uint64_t now_ns) {
    using namespace controlword;
    status_ = DriveMachineStatus::in_progress;
    // Hold bit 7 high while an attempt runs (some drives sample it slowly).
    if (fault_resets_ > 0 && age(now_ns, reset_started_ns_) <= timeouts_.transition_ns) return fault_reset;
    if (fault_resets_ >= timeouts_.fault_reset_attempts)
      return fail(DriveMachineStatus::fault_reset_failed, disable_voltage);
    // Bit 7 low for one cycle first, so the next high word is a rising edge.
    if ((last_cw_ & fault_reset_bit) != 0) return disable_voltage;
    ++fault_resets_;
    reset_started_ns_ = now_ns;
    return fault_reset;
  }

  constexpr std::uint16_t common(std::uint64_t now_ns, std::uint64_t in_step, bool& handled) {
    using namespace controlword;
    handled = true;
    switch (state_) {
      case DriveState::not_ready_to_switch_on:
        if (in_step > timeouts_.not_ready_ns) return fail(DriveMachineStatus::timed_out, disable_voltage);
        status_ = DriveMachineStatus::in_progress;
        return disable_voltage;
      case DriveState::fault_reaction_active:
        // The drive is stopping on its own; wait for fault (bounded like a transition).
        return step(in_step, disable_voltage);
      case DriveState::fault:
        return fault_reset_step(now_ns);
      case DriveState::unknown:
        return fail(DriveMachineStatus::unknown_state, disable_voltage);
      default:
        handled = false;
        return disable_voltage;
    }
  }

  constexpr std::uint16_t toward_enabled(std::uint64_t now_ns, std::uint64_t in_step) {
    using namespace controlword;
    bool handled = false;
    const std::uint16_t cw = common(now_ns, in_step, handled);
    if (handled) return cw;
    switch (state_) {
      case DriveState::switch_on_disabled:
        return step(in_step, shutdown);
      case DriveState::ready_to_switch_on:
        return step(in_step, switch_on);
      case DriveState::switched_on:
        return step(in_step, enable_operation);
      case DriveState::operation_enabled:
        status_ = DriveMachineStatus::reached;
        return enable_operation;
      case DriveState::quick_stop_active:
        return step(in_step, disable_voltage);  // via switch on disabled
      default:
        return disable_voltage;
    }
  }

  constexpr std::uint16_t toward_quick_stop(std::uint64_t in_step) {
    using namespace controlword;
    switch (state_) {
      case DriveState::quick_stop_active:
      case DriveState::switch_on_disabled:  // quick stop option codes 1-3 end here
      case DriveState::ready_to_switch_on:
      case DriveState::switched_on:
        status_ = DriveMachineStatus::reached;
        return quick_stop;
      case DriveState::operation_enabled:
        if (in_step > timeouts_.quick_stop_ns) return fail(DriveMachineStatus::timed_out, disable_voltage);
        status_ = DriveMachineStatus::in_progress;
        return quick_stop;
      case DriveState::fault:
      case DriveState::fault_reaction_active:
        status_ = DriveMachineStatus::reached;  // already without torque
        return disable_voltage;
      default:
        return step(in_step, quick_stop);
    }
  }

  constexpr std::uint16_t toward_ready(std::uint64_t now_ns, std::uint64_t in_step) {
    using namespace controlword;
    bool handled = false;
    const std::uint16_t cw = common(now_ns, in_step, handled);
    if (handled) return cw;
    switch (state_) {
      case DriveState::ready_to_switch_on:
        status_ = DriveMachineStatus::reached;
        return shutdown;
      case DriveState::quick_stop_active:
        return step(in_step, disable_voltage);
      default:
        return step(in_step, shutdown);
    }
  }

  constexpr std::uint16_t toward_disabled(std::uint64_t in_step) {
    using namespace controlword;
    if (state_ == DriveState::switch_on_disabled || state_ == DriveState::fault ||
        state_ == DriveState::not_ready_to_switch_on) {
      status_ = DriveMachineStatus::reached;
      return disable_voltage;
    }
    return step(in_step, disable_voltage);
  }

  DriveTimeouts timeouts_{};
  DriveGoal goal_ = DriveGoal::none;
  DriveMachineStatus status_ = DriveMachineStatus::idle;
  DriveState state_ = DriveState::unknown;
  std::uint16_t statusword_ = 0;
  std::uint16_t last_cw_ = 0;
  bool has_feedback_ = false;
  std::uint64_t last_feedback_ns_ = 0;
  std::uint64_t requested_ns_ = 0;
  std::uint64_t step_started_ns_ = 0;
  std::uint64_t reset_started_ns_ = 0;
  std::uint32_t faults_ = 0;
  std::uint8_t fault_resets_ = 0;
};

}  // namespace loom::cia402
