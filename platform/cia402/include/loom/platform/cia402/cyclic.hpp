#pragma once
// Cyclic synchronous position (CSP, mode 8) and torque (CST, mode 10) over the
// PDO layout of drive_config.hpp, with unit scaling: radians <-> counts
// (counts_per_rad), Nm <-> 0.1 % of rated torque (0x6071/0x6077 units, CiA 402).
// Master: encode_command, decode_feedback. Drive side: decode_command, encode_feedback,
// order_of_setpoint (set-points that carry the SYNC counter they are for).
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "loom/core/scalar.hpp"
#include "loom/platform/can/frame.hpp"
#include "loom/platform/canopen/frame_status.hpp"
#include "loom/platform/canopen/pdo.hpp"
#include "loom/platform/cia402/drive_config.hpp"

namespace loom::cia402 {

enum class [[nodiscard]] ScaleStatus : std::uint8_t {
  ok,
  clamped,         ///< value beyond the integer range: the nearest representable value was used
  non_finite,      ///< NaN/Inf: no value produced (the caller must not send a command)
  invalid_config,  ///< counts_per_rad or rated_torque_Nm not positive and finite: no frame built
};

/// Scaling factors must be positive and finite, or every conversion is meaningless.
inline bool has_valid_scaling(const DriveConfig& c) {
  return c.counts_per_rad > 0 && c.rated_torque_Nm > 0 && std::isfinite(c.counts_per_rad) &&
         std::isfinite(c.rated_torque_Nm);
}

namespace detail {
template <class Int>
inline ScaleStatus to_int(Scalar x, Int& out) {
  if (!(x == x) || x == std::numeric_limits<Scalar>::infinity() ||
      x == -std::numeric_limits<Scalar>::infinity())
    return ScaleStatus::non_finite;
  constexpr Scalar lo = static_cast<Scalar>(std::numeric_limits<Int>::min());
  constexpr Scalar hi = static_cast<Scalar>(std::numeric_limits<Int>::max());
  if (x <= lo) {
    out = std::numeric_limits<Int>::min();
    return x < lo ? ScaleStatus::clamped : ScaleStatus::ok;
  }
  if (x >= hi) {
    out = std::numeric_limits<Int>::max();
    return x > hi ? ScaleStatus::clamped : ScaleStatus::ok;
  }
  out = static_cast<Int>(std::llround(x));  // |x| < 2^31: fits long long everywhere
  return ScaleStatus::ok;
}
}  // namespace detail

inline ScaleStatus position_to_counts(const DriveConfig& c, Scalar rad, std::int32_t& counts) {
  return detail::to_int(rad * c.counts_per_rad, counts);
}
inline Scalar counts_to_position(const DriveConfig& c, std::int32_t counts) {
  return static_cast<Scalar>(counts) / c.counts_per_rad;
}
inline Scalar counts_to_velocity(const DriveConfig& c, std::int32_t counts_per_s) {
  return static_cast<Scalar>(counts_per_s) / c.counts_per_rad;
}
inline ScaleStatus velocity_to_counts(const DriveConfig& c, Scalar rad_per_s, std::int32_t& counts_per_s) {
  return detail::to_int(rad_per_s * c.counts_per_rad, counts_per_s);
}
/// Nm -> 0.1 % of rated torque (i16).
inline ScaleStatus torque_to_per_mille(const DriveConfig& c, Scalar torque_Nm, std::int16_t& per_mille) {
  return detail::to_int(torque_Nm * Scalar(1000) / c.rated_torque_Nm, per_mille);
}
inline Scalar per_mille_to_torque(const DriveConfig& c, std::int16_t per_mille) {
  return static_cast<Scalar>(per_mille) * c.rated_torque_Nm / Scalar(1000);
}

// ------------------------------------------------------------ master side

/// RPDO1 for this cycle. CSP: `setpoint` is the target position in rad; CST: the
/// target torque in Nm. A non-finite setpoint gives non_finite and no frame (len 0).
/// Where the mapping mirrors the SYNC counter (DriveConfig::sync_counter_overflow),
/// `sync_counter` is the counter of the SYNC that is to apply this set-point (the next one the
/// master's SyncProducer sends: SyncProducer::upcoming()); 0 sends it as "not given".
inline ScaleStatus encode_command(const DriveConfig& c, std::uint16_t cw, Scalar setpoint,
                                  std::uint8_t sync_counter, can::Frame& out) {
  out = can::Frame{};
  if (!has_valid_scaling(c)) return ScaleStatus::invalid_config;
  const CyclicMapping m = command_mapping(c);
  std::uint64_t raw = 0;
  ScaleStatus s;
  if (c.mode == OperationMode::cyclic_synchronous_torque) {
    std::int16_t t = 0;
    s = torque_to_per_mille(c, setpoint, t);
    raw = static_cast<std::uint16_t>(t);
  } else {
    std::int32_t p = 0;
    s = position_to_counts(c, setpoint, p);
    raw = static_cast<std::uint32_t>(p);
  }
  if (s == ScaleStatus::non_finite) return s;
  const std::array<std::uint64_t, 3> values{cw, raw, sync_counter};
  // One value per entry by construction; the COB-ID 0x200 + node ID is a standard identifier.
  if (canopen::encode_pdo(canopen::rpdo_cob_id(1, c.node_id), m,
                          std::span<const std::uint64_t>(values.data(), m.count), out) != canopen::FrameStatus::ok)
    return ScaleStatus::invalid_config;
  return s;
}
/// RPDO1 without a SYNC counter (0: "not given" where the mapping has one).
inline ScaleStatus encode_command(const DriveConfig& c, std::uint16_t cw, Scalar setpoint, can::Frame& out) {
  return encode_command(c, cw, setpoint, 0, out);
}

struct JointFeedback {
  std::uint16_t statusword = 0;
  Scalar position_rad = 0;
  Scalar velocity_rad_s = 0;
  Scalar torque_Nm = 0;
  std::int32_t position_counts = 0;
  std::int32_t velocity_counts = 0;
  std::int16_t torque_per_mille = 0;
  bool has_status_position = false;  ///< TPDO1 received this cycle
  bool has_velocity_torque = false;  ///< TPDO2 (classic) or TPDO1 (FD) received this cycle
  std::uint64_t received_ns = 0;     ///< time of the latest feedback PDO
  /// Start a new cycle (both flags false; values kept).
  constexpr void new_cycle() { has_status_position = has_velocity_torque = false; }
};

/// Decode one feedback PDO of drive `c` into `fb`. Frames of other identifiers
/// give unexpected_id (so a caller can offer every frame to every joint).
inline canopen::FrameStatus decode_feedback(const DriveConfig& c, const can::Frame& f, std::uint64_t now_ns,
                                            JointFeedback& fb) {
  std::array<std::uint64_t, 4> v{};
  if (f.id == canopen::tpdo_cob_id(1, c.node_id)) {
    const auto s = canopen::decode_pdo(f, f.id, feedback_mapping(c), v);
    if (s != canopen::FrameStatus::ok) return s;
    fb.statusword = static_cast<std::uint16_t>(v[0]);
    fb.position_counts = static_cast<std::int32_t>(canopen::pdo_sign_extend(v[1], 32));
    fb.position_rad = counts_to_position(c, fb.position_counts);
    fb.has_status_position = true;
    if (c.fd) {
      fb.velocity_counts = static_cast<std::int32_t>(canopen::pdo_sign_extend(v[2], 32));
      fb.torque_per_mille = static_cast<std::int16_t>(canopen::pdo_sign_extend(v[3], 16));
      fb.has_velocity_torque = true;
    }
  } else if (!c.fd && f.id == canopen::tpdo_cob_id(2, c.node_id)) {
    const auto s = canopen::decode_pdo(f, f.id, feedback2_mapping(c), v);
    if (s != canopen::FrameStatus::ok) return s;
    fb.velocity_counts = static_cast<std::int32_t>(canopen::pdo_sign_extend(v[0], 32));
    fb.torque_per_mille = static_cast<std::int16_t>(canopen::pdo_sign_extend(v[1], 16));
    fb.has_velocity_torque = true;
  } else {
    return canopen::FrameStatus::unexpected_id;
  }
  fb.velocity_rad_s = counts_to_velocity(c, fb.velocity_counts);
  fb.torque_Nm = per_mille_to_torque(c, fb.torque_per_mille);
  fb.received_ns = now_ns;
  return canopen::FrameStatus::ok;
}

// ------------------------------------------------------------- drive side

struct DriveCommand {
  std::uint16_t controlword = 0;
  std::int32_t target_position_counts = 0;   ///< CSP
  std::int16_t target_torque_per_mille = 0;  ///< CST
  std::uint8_t sync_counter = 0;             ///< the SYNC it is for (1..overflow); 0: not given / not mapped
};

/// Drive side: decode the RPDO1 the master sent to drive `c`.
inline canopen::FrameStatus decode_command(const DriveConfig& c, const can::Frame& f, DriveCommand& out) {
  std::array<std::uint64_t, 3> v{};
  const CyclicMapping m = command_mapping(c);
  const auto s = canopen::decode_pdo(f, canopen::rpdo_cob_id(1, c.node_id), m,
                                     std::span<std::uint64_t>(v.data(), m.count));
  if (s != canopen::FrameStatus::ok) return s;
  out.controlword = static_cast<std::uint16_t>(v[0]);
  if (c.mode == OperationMode::cyclic_synchronous_torque)
    out.target_torque_per_mille = static_cast<std::int16_t>(canopen::pdo_sign_extend(v[1], 16));
  else
    out.target_position_counts = static_cast<std::int32_t>(canopen::pdo_sign_extend(v[1], 32));
  out.sync_counter = mirrors_sync_counter(c) ? static_cast<std::uint8_t>(v[2]) : std::uint8_t{0};
  return canopen::FrameStatus::ok;
}

/// Drive side: where a set-point for SYNC counter `setpoint` stands against the SYNCs seen.
enum class SetpointOrder : std::uint8_t {
  unchecked,  ///< no counter given (0), or no SYNC counter seen yet: taken as without counters
  upcoming,   ///< for a SYNC still to come (the next one, or a later one after a lost SYNC)
  stale,      ///< for the SYNC last seen or an earlier one: late or overtaken, to be dropped
};

/// `last_sync`: the counter of the last SYNC seen (0: none yet); `overflow`: 0x1019 (2..240; 0:
/// unknown, then only a set-point for exactly the last SYNC is known to be stale). Counters run
/// 1..overflow and wrap: of the overflow values, the half after `last_sync` count as upcoming, the
/// rest (`last_sync` itself included) as stale -- a set-point delayed by more than half the counter's
/// period would be taken for an upcoming one, so the overflow must exceed twice the longest delay.
constexpr SetpointOrder order_of_setpoint(std::uint8_t setpoint, std::uint8_t last_sync, std::uint8_t overflow) {
  if (setpoint == 0 || last_sync == 0) return SetpointOrder::unchecked;
  if (setpoint == last_sync) return SetpointOrder::stale;
  if (overflow < 2 || setpoint > overflow || last_sync > overflow) return SetpointOrder::upcoming;
  const unsigned ahead = (unsigned{setpoint} + overflow - last_sync) % overflow;  // 1..overflow-1
  return ahead <= overflow / 2u ? SetpointOrder::upcoming : SetpointOrder::stale;
}

/// Drive side: the feedback PDOs (1 for FD, 2 for classic); returns how many were written (0 if
/// the node ID gives no standard COB-ID).
inline unsigned encode_feedback(const DriveConfig& c, std::uint16_t statusword, std::int32_t position_counts,
                                std::int32_t velocity_counts, std::int16_t torque_per_mille,
                                std::array<can::Frame, 2>& out) {
  const auto p = static_cast<std::uint32_t>(position_counts);
  const auto v = static_cast<std::uint32_t>(velocity_counts);
  const auto t = static_cast<std::uint16_t>(torque_per_mille);
  if (c.fd) {
    const std::array<std::uint64_t, 4> values{statusword, p, v, t};
    return canopen::encode_pdo(canopen::tpdo_cob_id(1, c.node_id), feedback_mapping(c), values, out[0]) ==
                   canopen::FrameStatus::ok
               ? 1u
               : 0u;
  }
  const std::array<std::uint64_t, 2> v1{statusword, p};
  const std::array<std::uint64_t, 2> v2{v, t};
  const bool ok = canopen::encode_pdo(canopen::tpdo_cob_id(1, c.node_id), feedback_mapping(c), v1, out[0]) ==
                      canopen::FrameStatus::ok &&
                  canopen::encode_pdo(canopen::tpdo_cob_id(2, c.node_id), feedback2_mapping(c), v2, out[1]) ==
                      canopen::FrameStatus::ok;
  return ok ? 2u : 0u;
}

}  // namespace loom::cia402
