#pragma once
// The "MIT mode" actuator protocol (Ben Katz's mini-cheetah motor controller
// firmware, adopted by CubeMars AK and similar quasi-direct-drive actuators).
//
// Command, master -> motor, standard ID = motor ID, 8 bytes, big-endian bit fields:
//   [p15:8] [p7:0] [v11:4] [v3:0|kp11:8] [kp7:0] [kd11:4] [kd3:0|t11:8] [t7:0]
// Reply, motor -> master (on the master's reply ID), 6 bytes + optional vendor bytes:
//   [motor id] [p15:8] [p7:0] [v11:4] [v3:0|i11:8] [i7:0] (vendor bytes 6, 7: e.g. temperature, error)
// Scaling: u = round((clamp(x) - min) * (2^n - 1) / (max - min)), x = u * (max - min) / (2^n - 1) + min.
// Special frames: FF FF FF FF FF FF FF FC enter motor mode, ..FD exit, ..FE set zero.
//
// Both directions are here: master encode_command / decode_reply, motor side
// decode_command / encode_reply.
#include <array>
#include <cmath>
#include <cstdint>

#include "loom/core/scalar.hpp"
#include "loom/platform/can/frame.hpp"
#include "loom/platform/canopen/frame_status.hpp"

namespace loom::mit {

using canopen::FrameStatus;

struct Range {
  Scalar min = 0;
  Scalar max = 0;
};

/// Value ranges of one motor model: position rad, velocity rad/s, kp Nm/rad, kd Nm s/rad, torque Nm.
struct ModelRanges {
  const char* name = "";
  Range position{};
  Range velocity{};
  Range kp{};
  Range kd{};
  Range torque{};
};

enum class Model : std::uint8_t { mini_cheetah, ak10_9, ak60_6, ak70_10, ak80_6, ak80_9, ak80_64, count };

/// Ranges per model. Mini cheetah: Katz's motor controller firmware defaults
/// (P 12.5 rad, V 65 rad/s, KP 500, KD 5, T 18 Nm). AK series: CubeMars AK series
/// driver manual, MIT-mode parameter table (P 12.5 rad, KP 0..500, KD 0..5; V/T per model).
inline constexpr std::array<ModelRanges, static_cast<std::size_t>(Model::count)> model_table{{
    {"mini-cheetah", {-12.5, 12.5}, {-65.0, 65.0}, {0.0, 500.0}, {0.0, 5.0}, {-18.0, 18.0}},
    {"AK10-9", {-12.5, 12.5}, {-50.0, 50.0}, {0.0, 500.0}, {0.0, 5.0}, {-65.0, 65.0}},
    {"AK60-6", {-12.5, 12.5}, {-45.0, 45.0}, {0.0, 500.0}, {0.0, 5.0}, {-15.0, 15.0}},
    {"AK70-10", {-12.5, 12.5}, {-50.0, 50.0}, {0.0, 500.0}, {0.0, 5.0}, {-25.0, 25.0}},
    {"AK80-6", {-12.5, 12.5}, {-76.0, 76.0}, {0.0, 500.0}, {0.0, 5.0}, {-12.0, 12.0}},
    {"AK80-9", {-12.5, 12.5}, {-50.0, 50.0}, {0.0, 500.0}, {0.0, 5.0}, {-18.0, 18.0}},
    {"AK80-64", {-12.5, 12.5}, {-8.0, 8.0}, {0.0, 500.0}, {0.0, 5.0}, {-144.0, 144.0}},
}};

constexpr const ModelRanges& ranges(Model m) {
  return model_table[static_cast<std::size_t>(m) < model_table.size() ? static_cast<std::size_t>(m) : 0];
}

inline constexpr std::uint8_t position_bits = 16;
inline constexpr std::uint8_t velocity_bits = 12;
inline constexpr std::uint8_t gain_bits = 12;
inline constexpr std::uint8_t torque_bits = 12;
inline constexpr std::uint8_t command_length = 8;
inline constexpr std::uint8_t reply_min_length = 6;

enum class [[nodiscard]] EncodeStatus : std::uint8_t {
  ok,
  clamped,     ///< at least one value beyond its range was clamped to the limit
  non_finite,  ///< NaN/Inf in an input: no frame built (the caller must not send one)
};

/// u = round((clamp(x) - min) * (2^bits - 1) / (max - min)). `clamped` is set if x was outside.
inline std::uint32_t float_to_uint(Scalar x, Range r, std::uint8_t bits, bool& clamped) {
  const Scalar span = r.max - r.min;
  const auto full = static_cast<Scalar>((std::uint32_t{1} << bits) - 1);
  if (!(span > 0)) {  // a broken range table (max <= min or NaN): the lowest code, flagged
    clamped = true;
    return 0;
  }
  if (x < r.min) {
    clamped = true;
    x = r.min;
  } else if (x > r.max) {
    clamped = true;
    x = r.max;
  }
  const Scalar u = std::round((x - r.min) * full / span);
  return u <= 0 ? 0u : u >= full ? static_cast<std::uint32_t>(full) : static_cast<std::uint32_t>(u);
}
inline Scalar uint_to_float(std::uint32_t u, Range r, std::uint8_t bits) {
  const auto full = static_cast<Scalar>((std::uint32_t{1} << bits) - 1);
  return static_cast<Scalar>(u) * (r.max - r.min) / full + r.min;
}

struct Command {
  Scalar position_rad = 0;
  Scalar velocity_rad_s = 0;
  Scalar kp = 0;  ///< Nm/rad
  Scalar kd = 0;  ///< Nm s/rad
  Scalar torque_Nm = 0;
};

/// Raw command bit fields (what is on the wire).
struct RawCommand {
  std::uint16_t position = 0;
  std::uint16_t velocity = 0;  ///< 12 bits
  std::uint16_t kp = 0;        ///< 12 bits
  std::uint16_t kd = 0;        ///< 12 bits
  std::uint16_t torque = 0;    ///< 12 bits
};

constexpr can::Frame pack_command(std::uint8_t motor_id, const RawCommand& r) {
  can::Frame f = can::make_frame(motor_id, {});
  f.len = command_length;
  f.data[0] = static_cast<std::uint8_t>(r.position >> 8);
  f.data[1] = static_cast<std::uint8_t>(r.position);
  f.data[2] = static_cast<std::uint8_t>(r.velocity >> 4);
  f.data[3] = static_cast<std::uint8_t>(((r.velocity & 0xF) << 4) | ((r.kp >> 8) & 0xF));
  f.data[4] = static_cast<std::uint8_t>(r.kp);
  f.data[5] = static_cast<std::uint8_t>(r.kd >> 4);
  f.data[6] = static_cast<std::uint8_t>(((r.kd & 0xF) << 4) | ((r.torque >> 8) & 0xF));
  f.data[7] = static_cast<std::uint8_t>(r.torque);
  return f;
}

constexpr RawCommand unpack_command(const can::Frame& f) {
  RawCommand r;
  r.position = static_cast<std::uint16_t>(f.data[0] << 8 | f.data[1]);
  r.velocity = static_cast<std::uint16_t>(f.data[2] << 4 | f.data[3] >> 4);
  r.kp = static_cast<std::uint16_t>((f.data[3] & 0xF) << 8 | f.data[4]);
  r.kd = static_cast<std::uint16_t>(f.data[5] << 4 | f.data[6] >> 4);
  r.torque = static_cast<std::uint16_t>((f.data[6] & 0xF) << 8 | f.data[7]);
  return r;
}

inline bool all_finite(const Command& c) {
  return std::isfinite(c.position_rad) && std::isfinite(c.velocity_rad_s) && std::isfinite(c.kp) &&
         std::isfinite(c.kd) && std::isfinite(c.torque_Nm);
}

/// Master side: the command frame for motor `motor_id` (CAN ID = motor ID).
inline EncodeStatus encode_command(std::uint8_t motor_id, const ModelRanges& m, const Command& c,
                                   can::Frame& out) {
  out = can::Frame{};
  if (!all_finite(c)) return EncodeStatus::non_finite;
  bool clamped = false;
  RawCommand r;
  r.position = static_cast<std::uint16_t>(float_to_uint(c.position_rad, m.position, position_bits, clamped));
  r.velocity =
      static_cast<std::uint16_t>(float_to_uint(c.velocity_rad_s, m.velocity, velocity_bits, clamped));
  r.kp = static_cast<std::uint16_t>(float_to_uint(c.kp, m.kp, gain_bits, clamped));
  r.kd = static_cast<std::uint16_t>(float_to_uint(c.kd, m.kd, gain_bits, clamped));
  r.torque = static_cast<std::uint16_t>(float_to_uint(c.torque_Nm, m.torque, torque_bits, clamped));
  out = pack_command(motor_id, r);
  return clamped ? EncodeStatus::clamped : EncodeStatus::ok;
}

enum class SpecialCommand : std::uint8_t { enter_motor_mode = 0xFC, exit_motor_mode = 0xFD, set_zero = 0xFE };

constexpr can::Frame encode_special(std::uint8_t motor_id, SpecialCommand s) {
  return can::make_frame(motor_id, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, static_cast<std::uint8_t>(s)});
}

enum class CommandKind : std::uint8_t { command, enter_motor_mode, exit_motor_mode, set_zero };

/// Motor side: what a received frame to `motor_id` asks. The three special
/// frames take precedence over a command with the same bytes (as in the firmware).
inline FrameStatus decode_command(const can::Frame& f, std::uint8_t motor_id, const ModelRanges& m,
                                  CommandKind& kind, Command& out) {
  if (auto s = canopen::check_basic(f); s != FrameStatus::ok) return s;
  if (f.id != motor_id) return FrameStatus::unexpected_id;
  if (f.len != command_length) return FrameStatus::wrong_length;
  bool ff = true;
  for (int i = 0; i < 7; ++i) ff = ff && f.data[i] == 0xFF;
  if (ff && f.data[7] >= 0xFC && f.data[7] <= 0xFE) {
    kind = f.data[7] == 0xFC   ? CommandKind::enter_motor_mode
           : f.data[7] == 0xFD ? CommandKind::exit_motor_mode
                               : CommandKind::set_zero;
    return FrameStatus::ok;
  }
  kind = CommandKind::command;
  const RawCommand r = unpack_command(f);
  out.position_rad = uint_to_float(r.position, m.position, position_bits);
  out.velocity_rad_s = uint_to_float(r.velocity, m.velocity, velocity_bits);
  out.kp = uint_to_float(r.kp, m.kp, gain_bits);
  out.kd = uint_to_float(r.kd, m.kd, gain_bits);
  out.torque_Nm = uint_to_float(r.torque, m.torque, torque_bits);
  return FrameStatus::ok;
}

struct Reply {
  std::uint8_t motor_id = 0;
  Scalar position_rad = 0;
  Scalar velocity_rad_s = 0;
  Scalar torque_Nm = 0;                  ///< the current field scaled with the model's torque range
  std::uint8_t vendor_count = 0;         ///< 0..2 bytes after the six standard ones
  std::array<std::uint8_t, 2> vendor{};  ///< e.g. temperature, error code (model specific)
};

struct RawReply {
  std::uint8_t motor_id = 0;
  std::uint16_t position = 0;
  std::uint16_t velocity = 0;  ///< 12 bits
  std::uint16_t current = 0;   ///< 12 bits
};

/// Motor side: the reply, sent on `reply_can_id` (the master's ID, 0 in Katz's firmware).
inline EncodeStatus encode_reply(std::uint32_t reply_can_id, std::uint8_t motor_id, const ModelRanges& m,
                                 const Reply& r, can::Frame& out) {
  out = can::Frame{};
  if (!std::isfinite(r.position_rad) || !std::isfinite(r.velocity_rad_s) || !std::isfinite(r.torque_Nm))
    return EncodeStatus::non_finite;
  bool clamped = false;
  const auto p = float_to_uint(r.position_rad, m.position, position_bits, clamped);
  const auto v = float_to_uint(r.velocity_rad_s, m.velocity, velocity_bits, clamped);
  const auto t = float_to_uint(r.torque_Nm, m.torque, torque_bits, clamped);
  out = can::make_frame(reply_can_id, {motor_id, static_cast<std::uint8_t>(p >> 8),
                                       static_cast<std::uint8_t>(p), static_cast<std::uint8_t>(v >> 4),
                                       static_cast<std::uint8_t>(((v & 0xF) << 4) | ((t >> 8) & 0xF)),
                                       static_cast<std::uint8_t>(t)});
  const std::uint8_t extra = r.vendor_count > 2 ? 2 : r.vendor_count;
  for (std::uint8_t i = 0; i < extra; ++i) out.data[6 + i] = r.vendor[i];
  out.len = static_cast<std::uint8_t>(6 + extra);
  return clamped ? EncodeStatus::clamped : EncodeStatus::ok;
}

/// Master side: decode a reply that must come on `reply_can_id` from `motor_id`.
/// Lengths 6..8 are accepted (vendor bytes kept); byte 0 must be the motor ID.
inline FrameStatus decode_reply(const can::Frame& f, std::uint32_t reply_can_id, std::uint8_t motor_id,
                                const ModelRanges& m, Reply& out) {
  if (auto s = canopen::check_basic(f); s != FrameStatus::ok) return s;
  if (f.id != reply_can_id) return FrameStatus::unexpected_id;
  if (f.len < reply_min_length) return FrameStatus::wrong_length;
  if (f.data[0] != motor_id) return FrameStatus::node_mismatch;
  const auto p = static_cast<std::uint16_t>(f.data[1] << 8 | f.data[2]);
  const auto v = static_cast<std::uint16_t>(f.data[3] << 4 | f.data[4] >> 4);
  const auto i = static_cast<std::uint16_t>((f.data[4] & 0xF) << 8 | f.data[5]);
  out.motor_id = f.data[0];
  out.position_rad = uint_to_float(p, m.position, position_bits);
  out.velocity_rad_s = uint_to_float(v, m.velocity, velocity_bits);
  out.torque_Nm = uint_to_float(i, m.torque, torque_bits);
  out.vendor_count = static_cast<std::uint8_t>(f.len - reply_min_length);
  out.vendor = {f.len > 6 ? f.data[6] : std::uint8_t{0}, f.len > 7 ? f.data[7] : std::uint8_t{0}};
  return FrameStatus::ok;
}

}  // namespace loom::mit
