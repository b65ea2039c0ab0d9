#pragma once
// CiA 402 (IEC 61800-7-201) statusword 0x6041 and controlword 0x6040, both
// directions: the master decodes statuswords and encodes controlwords; a
// simulated drive decodes controlwords (decode_command, next_state) and
// encodes statuswords (encode_statusword).
#include <cstdint>

namespace loom::cia402 {

/// Power drive system states (CiA 402 Figure "state machine").
enum class DriveState : std::uint8_t {
  not_ready_to_switch_on,
  switch_on_disabled,
  ready_to_switch_on,
  switched_on,
  operation_enabled,
  quick_stop_active,
  fault_reaction_active,
  fault,
  unknown,  ///< a statusword pattern no state has
};

constexpr const char* to_string(DriveState s) {
  switch (s) {
    case DriveState::not_ready_to_switch_on:
      return "not ready to switch on";
    case DriveState::switch_on_disabled:
      return "switch on disabled";
    case DriveState::ready_to_switch_on:
      return "ready to switch on";
    case DriveState::switched_on:
      return "switched on";
    case DriveState::operation_enabled:
      return "operation enabled";
    case DriveState::quick_stop_active:
      return "quick stop active";
    case DriveState::fault_reaction_active:
      return "fault reaction active";
    case DriveState::fault:
      return "fault";
    case DriveState::unknown:
      return "unknown";
  }
  return "unknown";
}

namespace statusword {
inline constexpr std::uint16_t ready_to_switch_on = 1u << 0;
inline constexpr std::uint16_t switched_on = 1u << 1;
inline constexpr std::uint16_t operation_enabled = 1u << 2;
inline constexpr std::uint16_t fault = 1u << 3;
inline constexpr std::uint16_t voltage_enabled = 1u << 4;
inline constexpr std::uint16_t quick_stop = 1u << 5;  ///< active low: 0 = quick stop in progress
inline constexpr std::uint16_t switch_on_disabled = 1u << 6;
inline constexpr std::uint16_t warning = 1u << 7;
inline constexpr std::uint16_t remote = 1u << 9;
inline constexpr std::uint16_t target_reached = 1u << 10;
inline constexpr std::uint16_t internal_limit_active = 1u << 11;
/// CSP/CST bit 12: "drive follows the command value".
inline constexpr std::uint16_t following_command = 1u << 12;
/// The state bits: 0x006F (bits 0-3, 5, 6).
inline constexpr std::uint16_t state_mask = 0x006F;

// State patterns under state_mask (CiA 402 Table 30).
inline constexpr std::uint16_t pattern_not_ready = 0x0000;
inline constexpr std::uint16_t pattern_switch_on_disabled = 0x0040;
inline constexpr std::uint16_t pattern_ready = 0x0021;
inline constexpr std::uint16_t pattern_switched_on = 0x0023;
inline constexpr std::uint16_t pattern_operation_enabled = 0x0027;
inline constexpr std::uint16_t pattern_quick_stop_active = 0x0007;
inline constexpr std::uint16_t pattern_fault_reaction_active = 0x000F;
inline constexpr std::uint16_t pattern_fault = 0x0008;
}  // namespace statusword

/// The state a statusword reports. The usual mask is 0x006F; CiA 402 Table 30
/// leaves bit 5 (quick stop) "don't care" in not ready, switch on disabled, fault
/// reaction active and fault, and real drives do set it there (0x0060 is a
/// common switch-on-disabled word), so those four states are matched under 0x004F.
constexpr DriveState decode_state(std::uint16_t sw) {
  using namespace statusword;
  switch (sw & 0x004F) {
    case pattern_not_ready:
      return DriveState::not_ready_to_switch_on;
    case pattern_switch_on_disabled:
      return DriveState::switch_on_disabled;
    case pattern_fault_reaction_active:
      return DriveState::fault_reaction_active;
    case pattern_fault:
      return DriveState::fault;
    default:
      break;
  }
  switch (sw & state_mask) {
    case pattern_ready:
      return DriveState::ready_to_switch_on;
    case pattern_switched_on:
      return DriveState::switched_on;
    case pattern_operation_enabled:
      return DriveState::operation_enabled;
    case pattern_quick_stop_active:
      return DriveState::quick_stop_active;
    default:
      return DriveState::unknown;
  }
}

struct StatuswordInfo {
  DriveState state = DriveState::unknown;
  bool voltage_enabled = false;
  bool warning = false;
  bool remote = false;
  bool target_reached = false;
  bool internal_limit_active = false;
  bool following_command = false;
};

constexpr StatuswordInfo decode_statusword(std::uint16_t sw) {
  using namespace statusword;
  return {decode_state(sw),
          (sw & voltage_enabled) != 0,
          (sw & warning) != 0,
          (sw & remote) != 0,
          (sw & target_reached) != 0,
          (sw & internal_limit_active) != 0,
          (sw & following_command) != 0};
}

/// Drive side: the statusword of `state` (bit 5 set outside quick stop active,
/// voltage-enabled bit set where the drive has power on), plus flag bits.
constexpr std::uint16_t encode_statusword(DriveState state, std::uint16_t flags = 0) {
  using namespace statusword;
  std::uint16_t base = 0;
  switch (state) {
    case DriveState::not_ready_to_switch_on:
      base = pattern_not_ready;
      break;
    case DriveState::switch_on_disabled:
      base = pattern_switch_on_disabled;
      break;
    case DriveState::ready_to_switch_on:
      base = pattern_ready | voltage_enabled;
      break;
    case DriveState::switched_on:
      base = pattern_switched_on | voltage_enabled;
      break;
    case DriveState::operation_enabled:
      base = pattern_operation_enabled | voltage_enabled;
      break;
    case DriveState::quick_stop_active:
      base = pattern_quick_stop_active | voltage_enabled;
      break;
    case DriveState::fault_reaction_active:
      base = pattern_fault_reaction_active | voltage_enabled;
      break;
    case DriveState::fault:
      base = pattern_fault;
      break;
    case DriveState::unknown:
      base = 0x006F;
      break;  // not a valid pattern on purpose
  }
  return static_cast<std::uint16_t>(base | (flags & ~0x007Fu));
}

// ------------------------------------------------------------- controlword

namespace controlword {
inline constexpr std::uint16_t switch_on_bit = 1u << 0;
inline constexpr std::uint16_t enable_voltage_bit = 1u << 1;
inline constexpr std::uint16_t quick_stop_bit = 1u << 2;  ///< active low
inline constexpr std::uint16_t enable_operation_bit = 1u << 3;
inline constexpr std::uint16_t fault_reset_bit = 1u << 7;  ///< acts on its rising edge
inline constexpr std::uint16_t halt_bit = 1u << 8;

// Commands (CiA 402 Table 28 "command coding").
inline constexpr std::uint16_t shutdown = 0x0006;
inline constexpr std::uint16_t switch_on = 0x0007;
inline constexpr std::uint16_t disable_operation = 0x0007;
inline constexpr std::uint16_t enable_operation = 0x000F;
inline constexpr std::uint16_t disable_voltage = 0x0000;
inline constexpr std::uint16_t quick_stop = 0x0002;
inline constexpr std::uint16_t fault_reset = 0x0080;
}  // namespace controlword

enum class Command : std::uint8_t {
  shutdown,
  switch_on,  ///< also "disable operation" from operation enabled
  enable_operation,
  disable_voltage,
  quick_stop,
  fault_reset,  ///< rising edge of bit 7
  none,         ///< no recognised command (e.g. bit 7 held high without an edge)
};

constexpr const char* to_string(Command c) {
  switch (c) {
    case Command::shutdown:
      return "shutdown";
    case Command::switch_on:
      return "switch on";
    case Command::enable_operation:
      return "enable operation";
    case Command::disable_voltage:
      return "disable voltage";
    case Command::quick_stop:
      return "quick stop";
    case Command::fault_reset:
      return "fault reset";
    case Command::none:
      return "none";
  }
  return "unknown";
}

/// The controlword that issues `c` (fault_reset: the word with bit 7 high; the
/// previous word must have had bit 7 low for the edge).
constexpr std::uint16_t encode_command(Command c) {
  switch (c) {
    case Command::shutdown:
      return controlword::shutdown;
    case Command::switch_on:
      return controlword::switch_on;
    case Command::enable_operation:
      return controlword::enable_operation;
    case Command::disable_voltage:
      return controlword::disable_voltage;
    case Command::quick_stop:
      return controlword::quick_stop;
    case Command::fault_reset:
      return controlword::fault_reset;
    case Command::none:
      return controlword::disable_voltage;
  }
  return controlword::disable_voltage;
}

/// Drive side: the command in controlword `cw` given the previous word (for
/// the fault reset edge). Patterns per CiA 402 Table 28 (x = don't care):
/// shutdown 0xxx x110, switch on 0xxx 0111, enable operation 0xxx 1111,
/// disable voltage 0xxx xx0x, quick stop 0xxx x01x.
constexpr Command decode_command(std::uint16_t previous_cw, std::uint16_t cw) {
  using namespace controlword;
  if ((cw & fault_reset_bit) != 0)
    return (previous_cw & fault_reset_bit) == 0 ? Command::fault_reset : Command::none;
  if ((cw & enable_voltage_bit) == 0) return Command::disable_voltage;
  if ((cw & quick_stop_bit) == 0) return Command::quick_stop;
  if ((cw & switch_on_bit) == 0) return Command::shutdown;
  return (cw & enable_operation_bit) != 0 ? Command::enable_operation : Command::switch_on;
}

/// Drive side: the state after `cmd` in `s` (CiA 402 transitions 2-12, 15, 16).
/// `quick_stop_to_disabled` models quick stop option codes 1-3 (0x605A), where the
/// drive leaves quick stop active for switch on disabled once stopped; the caller
/// applies that after its stop time. Fault reaction -> fault (14) is the drive's own.
constexpr DriveState next_state(DriveState s, Command cmd) {
  switch (s) {
    case DriveState::switch_on_disabled:
      return cmd == Command::shutdown ? DriveState::ready_to_switch_on : s;  // 2
    case DriveState::ready_to_switch_on:
      if (cmd == Command::switch_on) return DriveState::switched_on;               // 3
      if (cmd == Command::enable_operation) return DriveState::operation_enabled;  // 3 + 4
      if (cmd == Command::disable_voltage || cmd == Command::quick_stop)
        return DriveState::switch_on_disabled;  // 7
      return s;
    case DriveState::switched_on:
      if (cmd == Command::enable_operation) return DriveState::operation_enabled;  // 4
      if (cmd == Command::shutdown) return DriveState::ready_to_switch_on;         // 6
      if (cmd == Command::disable_voltage || cmd == Command::quick_stop)
        return DriveState::switch_on_disabled;  // 10
      return s;
    case DriveState::operation_enabled:
      if (cmd == Command::switch_on) return DriveState::switched_on;               // 5
      if (cmd == Command::shutdown) return DriveState::ready_to_switch_on;         // 8
      if (cmd == Command::disable_voltage) return DriveState::switch_on_disabled;  // 9
      if (cmd == Command::quick_stop) return DriveState::quick_stop_active;        // 11
      return s;
    case DriveState::quick_stop_active:
      if (cmd == Command::disable_voltage) return DriveState::switch_on_disabled;  // 12
      if (cmd == Command::enable_operation) return DriveState::operation_enabled;  // 16
      return s;
    case DriveState::fault:
      return cmd == Command::fault_reset ? DriveState::switch_on_disabled : s;  // 15
    case DriveState::not_ready_to_switch_on:
    case DriveState::fault_reaction_active:
    case DriveState::unknown:
      return s;
  }
  return s;
}

}  // namespace loom::cia402
