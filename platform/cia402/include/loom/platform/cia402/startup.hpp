#pragma once
// The SDO writes that configure a CiA 402 drive for cyclic operation, run at
// start-up (NMT pre-operational) through canopen::SdoSequence: PDO mappings, the
// RPDO deadline 0x1400:05, mode of operation 0x6060, interpolation period 0x60C2,
// quick stop option 0x605A, SYNC counter 0x1019 (when SYNC carries one),
// communication cycle period 0x1006; the producer heartbeat time 0x1017 first.
#include <cstdint>

#include "loom/platform/canopen/identity.hpp"
#include "loom/platform/canopen/sdo_sequence.hpp"
#include "loom/platform/cia402/drive_config.hpp"
#include "loom/platform/cia402/objects.hpp"

namespace loom::cia402 {

/// Enough for RPDO1 + TPDO1 + TPDO2 (each 5 + entries), ten objects and the
/// identity checks (canopen::identity_check_count) in front of them.
inline constexpr std::size_t startup_write_capacity = 48;
using StartupWrites = canopen::SdoWriteList<startup_write_capacity>;
/// Room for a user's configuration (DriveConfig::configuration) behind the identity checks.
inline constexpr std::size_t configuration_write_capacity = startup_write_capacity - canopen::identity_check_count;

/// 0x60C2: period = value * 10^exponent s. Picks the largest exponent with value <= 255.
struct InterpolationPeriod {
  std::uint8_t value = 1;
  std::int8_t exponent = -3;
};
constexpr InterpolationPeriod interpolation_period_for(std::uint32_t cycle_us) {
  std::uint32_t v = cycle_us;
  std::int8_t e = -6;
  while (v % 10 == 0 && v > 0 && e < 0) {
    v /= 10;
    ++e;
  }
  while (v > 255) {  // not exactly representable: round to fewer digits
    v = (v + 5) / 10;
    ++e;
  }
  return {static_cast<std::uint8_t>(v), e};
}

/// RPDO deadline (0x1400:05, ms) for a SYNC period of `cycle_us`: the drive reacts
/// (0x6007) when no command came for more than three periods, as it bridges at most
/// three lost set-points by extrapolation; at least 1 ms (the object's resolution).
constexpr std::uint16_t rpdo_deadline_ms(std::uint32_t cycle_us) {
  const std::uint32_t ms = (3 * cycle_us + 999) / 1000;
  return static_cast<std::uint16_t>(ms < 1 ? 1 : ms > 0xFFFF ? 0xFFFF : ms);
}

/// Quick stop option code 0x605A written at start-up: 6, stop on the quick-stop ramp
/// and stay in quick stop active (holding), as the controller's quick stop expects;
/// the CiA 402 default 2 would leave it for switch on disabled.
inline constexpr std::int16_t quick_stop_stay_active = 6;

constexpr StartupWrites make_startup_writes(const DriveConfig& c) {
  StartupWrites w;
  using canopen::PdoKind;
  // The heartbeat first: it then runs through the rest of the configuration, so that the
  // supervisor's heartbeat check finds a fresh one however long the list took (the boot-up
  // message is the only one before it).
  w.add(object::producer_heartbeat_time, c.heartbeat_ms, 2);
  canopen::append_pdo_mapping_writes(w, PdoKind::rpdo, 1, canopen::rpdo_cob_id(1, c.node_id),
                                     command_mapping(c), canopen::pdo_transmission_synchronous,
                                     rpdo_deadline_ms(c.cycle_us));
  canopen::append_pdo_mapping_writes(w, PdoKind::tpdo, 1, canopen::tpdo_cob_id(1, c.node_id),
                                     feedback_mapping(c));
  if (!c.fd)
    canopen::append_pdo_mapping_writes(w, PdoKind::tpdo, 2, canopen::tpdo_cob_id(2, c.node_id),
                                       feedback2_mapping(c));
  w.add(object::modes_of_operation, static_cast<std::uint8_t>(c.mode), 1);
  const InterpolationPeriod p = interpolation_period_for(c.cycle_us);
  w.add(object::interpolation_period_value, p.value, 1);
  w.add(object::interpolation_period_exponent, static_cast<std::uint8_t>(p.exponent), 1);
  w.add(object::quick_stop_option_code, static_cast<std::uint16_t>(quick_stop_stay_active), 2);
  // 0x1019 may only change while 0x1006 is 0 (CiA 301), so before the cycle period.
  if (c.sync_counter_overflow != 0) w.add(object::sync_counter_overflow, c.sync_counter_overflow, 1);
  w.add(object::communication_cycle_period, c.cycle_us, 4);
  return w;
}

/// What the master does with a drive at start-up, in order: the identity checks
/// (canopen::append_identity_checks: 0x1000 first, then 0x1018 as `c.identity` asks), then the
/// configuration writes -- the user's (`c.configuration`) or the built-in ones. `overflowed`
/// if they do not fit.
constexpr StartupWrites make_startup_sequence(const DriveConfig& c) {
  StartupWrites w;
  canopen::append_identity_checks(w, c.identity);
  if (!c.configuration.empty()) {
    for (const canopen::SdoWrite& x : c.configuration) w.append(x);
    return w;
  }
  const StartupWrites built_in = make_startup_writes(c);
  for (std::size_t i = 0; i < built_in.count; ++i) w.append(built_in.writes[i]);
  w.overflowed = w.overflowed || built_in.overflowed;
  return w;
}

}  // namespace loom::cia402
