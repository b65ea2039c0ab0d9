#pragma once
// The SDO writes that configure a CiA 402 drive for cyclic operation, run at
// start-up (NMT pre-operational) through canopen::SdoSequence:
// PDO mappings, mode of operation 0x6060, interpolation period 0x60C2,
// producer heartbeat time 0x1017, and the SYNC counter overflow 0x1019 where
// the set-points carry the SYNC counter (DriveConfig::sync_counter_overflow).
#include <cstdint>

#include "loom/platform/canopen/sdo_sequence.hpp"
#include "loom/platform/cia402/drive_config.hpp"
#include "loom/platform/cia402/objects.hpp"

namespace loom::cia402 {

/// Enough for RPDO1 + TPDO1 + TPDO2 (each 5 + entries: 8 + 9 + 7 at most) and five objects.
inline constexpr std::size_t startup_write_capacity = 32;
using StartupWrites = canopen::SdoWriteList<startup_write_capacity>;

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

constexpr StartupWrites make_startup_writes(const DriveConfig& c) {
  StartupWrites w;
  using canopen::PdoKind;
  canopen::append_pdo_mapping_writes(w, PdoKind::rpdo, 1, canopen::rpdo_cob_id(1, c.node_id),
                                     command_mapping(c));
  canopen::append_pdo_mapping_writes(w, PdoKind::tpdo, 1, canopen::tpdo_cob_id(1, c.node_id),
                                     feedback_mapping(c));
  if (!c.fd)
    canopen::append_pdo_mapping_writes(w, PdoKind::tpdo, 2, canopen::tpdo_cob_id(2, c.node_id),
                                       feedback2_mapping(c));
  w.add(object::modes_of_operation, static_cast<std::uint8_t>(c.mode), 1);
  const InterpolationPeriod p = interpolation_period_for(c.cycle_us);
  w.add(object::interpolation_period_value, p.value, 1);
  w.add(object::interpolation_period_exponent, static_cast<std::uint8_t>(p.exponent), 1);
  w.add(object::producer_heartbeat_time, c.heartbeat_ms, 2);
  if (mirrors_sync_counter(c)) w.add(object::sync_counter_overflow, c.sync_counter_overflow, 1);
  return w;
}

}  // namespace loom::cia402
