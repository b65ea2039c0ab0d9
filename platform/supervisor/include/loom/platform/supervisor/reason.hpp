#pragma once
// States of the supervisor and the reason codes of its transitions and faults.
#include <cstdint>

namespace loom::supervisor {

enum class State : std::uint8_t {
  init,      ///< powered, drives not enabled, nothing commanded
  enabling,  ///< drives being switched on, holding the measured position
  running,   ///< the controller's commands pass through, checked every cycle
  stopping,  ///< the safe stop in progress (deceleration or the drives' quick stop)
  stopped,   ///< at standstill after a requested stop, holding; may enable again
  fault,     ///< at standstill (or quick-stopped) with latched faults; needs reset()
};

constexpr const char* to_string(State s) {
  switch (s) {
    case State::init:
      return "init";
    case State::enabling:
      return "enabling";
    case State::running:
      return "running";
    case State::stopping:
      return "stopping";
    case State::stopped:
      return "stopped";
    case State::fault:
      return "fault";
  }
  return "unknown";
}

enum class Reason : std::uint8_t {
  none,
  // Requests and progress (not faults).
  enable_requested,
  drives_enabled,
  stop_requested,
  standstill_reached,
  quick_stop_complete,
  reset_accepted,
  // Faults (latched). Keep first_fault_reason / last_fault_reason in step with this list.
  enable_timeout,              ///< the drives did not report enabled in time
  command_position_limit,      ///< commanded position outside [min, max]
  command_velocity_limit,      ///< commanded (or implied) velocity above the limit
  command_acceleration_limit,  ///< acceleration of the commanded trajectory above the limit
  command_jerk_limit,          ///< jerk of the commanded trajectory above the limit
  command_torque_limit,        ///< commanded torque above the limit
  non_finite_command,          ///< NaN/Inf in a commanded value
  feedback_position_limit,     ///< measured position outside [min, max]
  feedback_stale,              ///< a joint's feedback is older than allowed
  non_finite_feedback,         ///< NaN/Inf in measured position, velocity or torque
  drive_fault,                 ///< a drive reports a fault
  emergency_message,           ///< a drive sent an EMCY
  heartbeat_lost,              ///< a drive's heartbeat stopped
  bus_off,                     ///< the CAN controller is bus-off
  tracking_error,              ///< a measured position far from the command (frozen or jumping feedback)
  deadline_misses,             ///< the executive missed its deadline too often in a row
  /// more feedback frames of a drive than its protocol lets it send (a CiA 402 drive sends each
  /// TPDO once per SYNC, an MIT actuator one reply per frame it was sent): another node sends
  /// with its identifier (the bus carries no authentication), and no feedback of it can be trusted
  feedback_conflict,
  // Refusals (returned, no transition).
  refused_not_in_fault,
  refused_not_ready,
  refused_invalid_limits,  ///< the limits are not all finite and positive: never enabled
};

inline constexpr Reason first_fault_reason = Reason::enable_timeout;
inline constexpr Reason last_fault_reason = Reason::feedback_conflict;

constexpr bool is_fault(Reason r) {
  return r >= first_fault_reason && r <= last_fault_reason;
}

/// Faults that say the drives cannot be trusted to follow a trajectory (or we
/// cannot see them): the safe action is the drives' own quick stop.
constexpr bool is_feedback_loss(Reason r) {
  return r == Reason::feedback_stale || r == Reason::non_finite_feedback || r == Reason::drive_fault ||
         r == Reason::emergency_message || r == Reason::heartbeat_lost || r == Reason::bus_off ||
         r == Reason::tracking_error || r == Reason::feedback_conflict;
}

/// Faults that are conditions, re-evaluated every cycle: reset() is refused
/// while one is present. The others (rate-limit violations, deadline misses,
/// enable timeout) are events, gone once the robot is stopped.
constexpr bool is_condition(Reason r) {
  return r == Reason::command_position_limit || r == Reason::command_torque_limit ||
         r == Reason::non_finite_command || r == Reason::feedback_position_limit || is_feedback_loss(r);
}

constexpr const char* to_string(Reason r) {
  switch (r) {
    case Reason::none:
      return "none";
    case Reason::enable_requested:
      return "enable requested";
    case Reason::drives_enabled:
      return "drives enabled";
    case Reason::stop_requested:
      return "stop requested";
    case Reason::standstill_reached:
      return "standstill reached";
    case Reason::quick_stop_complete:
      return "quick stop complete";
    case Reason::reset_accepted:
      return "reset accepted";
    case Reason::enable_timeout:
      return "enable timeout";
    case Reason::command_position_limit:
      return "commanded position outside limits";
    case Reason::command_velocity_limit:
      return "commanded velocity above limit";
    case Reason::command_acceleration_limit:
      return "commanded acceleration above limit";
    case Reason::command_jerk_limit:
      return "commanded jerk above limit";
    case Reason::command_torque_limit:
      return "commanded torque above limit";
    case Reason::non_finite_command:
      return "NaN/Inf in command";
    case Reason::feedback_position_limit:
      return "measured position outside limits";
    case Reason::feedback_stale:
      return "stale feedback";
    case Reason::non_finite_feedback:
      return "NaN/Inf in feedback";
    case Reason::drive_fault:
      return "drive fault";
    case Reason::emergency_message:
      return "EMCY received";
    case Reason::heartbeat_lost:
      return "heartbeat lost";
    case Reason::bus_off:
      return "bus-off";
    case Reason::tracking_error:
      return "measured position far from the command";
    case Reason::deadline_misses:
      return "deadline missed repeatedly";
    case Reason::feedback_conflict:
      return "more feedback frames of a drive than it sends (another node on its identifier)";
    case Reason::refused_not_in_fault:
      return "refused: not in fault";
    case Reason::refused_not_ready:
      return "refused: not ready";
    case Reason::refused_invalid_limits:
      return "refused: invalid limits";
  }
  return "unknown";
}

/// A set of fault reasons, one bit each.
class FaultSet {
 public:
  constexpr void add(Reason r) {
    if (is_fault(r)) bits_ |= bit(r);
  }
  constexpr void remove(Reason r) {
    if (is_fault(r)) bits_ &= ~bit(r);
  }
  constexpr bool has(Reason r) const { return is_fault(r) && (bits_ & bit(r)) != 0; }
  constexpr bool empty() const { return bits_ == 0; }
  constexpr void clear() { bits_ = 0; }
  constexpr std::uint32_t bits() const { return bits_; }
  /// The lowest-numbered reason in the set, none if empty.
  constexpr Reason first() const {
    for (auto r = static_cast<unsigned>(first_fault_reason); r <= static_cast<unsigned>(last_fault_reason);
         ++r)
      if (bits_ & bit(static_cast<Reason>(r))) return static_cast<Reason>(r);
    return Reason::none;
  }
  constexpr bool operator==(const FaultSet&) const = default;

 private:
  static constexpr std::uint32_t bit(Reason r) {
    return std::uint32_t{1} << (static_cast<unsigned>(r) - static_cast<unsigned>(first_fault_reason));
  }
  std::uint32_t bits_ = 0;
};

}  // namespace loom::supervisor
