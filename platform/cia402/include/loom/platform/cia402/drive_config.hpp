#pragma once
// Per-joint drive configuration and the cyclic PDO layout it implies.
// Shared by the controller (master) and the simulator (virtual drives).
#include <cstdint>
#include <span>

#include "loom/core/scalar.hpp"
#include "loom/platform/canopen/cob_id.hpp"
#include "loom/platform/canopen/identity.hpp"
#include "loom/platform/canopen/pdo.hpp"
#include "loom/platform/cia402/drive_state_machine.hpp"
#include "loom/platform/cia402/objects.hpp"

namespace loom::cia402 {

struct DriveConfig {
  std::uint8_t node_id = 1;
  OperationMode mode = OperationMode::cyclic_synchronous_position;
  /// Position counts per radian at the joint (0x6064/0x607A units; velocity is counts/s).
  Scalar counts_per_rad = Scalar(1);
  /// Rated torque (0x6076) in Nm at the joint: 0x6071/0x6077 are in 0.1 % of it.
  Scalar rated_torque_Nm = Scalar(1);
  /// CANopen FD PDOs (one 12-byte TPDO) instead of classic (two TPDOs).
  bool fd = false;
  /// Interpolation period 0x60C2 and SYNC period, us.
  std::uint32_t cycle_us = 1000;
  /// Producer heartbeat time 0x1017, ms.
  std::uint16_t heartbeat_ms = 20;
  /// The SYNC counter mirrored into the set-points. 0: RPDO1 is controlword + target. 2..240:
  /// the master's SYNC carries a counter running 1..this value (CiA 301 0x1019, written to the
  /// drive at start-up), and RPDO1 carries, as a third entry (object::setpoint_sync_counter, u8),
  /// the counter of the SYNC that is to apply it: the drive drops a set-point that arrives for a
  /// SYNC already gone or behind a newer one (late, or overtaken on the way), and bridges it as a
  /// lost one.
  std::uint8_t sync_counter_overflow = 0;
  /// The device the node must be, checked before it is configured (0x1000 read first). By
  /// default any CiA 402 device (the profile number 402 in the low 16 bits of 0x1000).
  canopen::ExpectedIdentity identity{0x00000192, 0x0000FFFF};
  /// The start-up writes, when the user gives them (e.g. from a DCF: canopen::parse_dcf,
  /// loom_add_dcf_header); empty: the built-in ones, make_startup_writes (startup.hpp).
  std::span<const canopen::SdoWrite> configuration{};
  DriveTimeouts timeouts{};
};

using CyclicMapping = canopen::PdoMapping<4>;

/// Whether RPDO1 carries the SYNC counter its set-point is for (sync_counter_overflow 2..240).
constexpr bool mirrors_sync_counter(const DriveConfig& c) {
  return c.sync_counter_overflow >= 2 && c.sync_counter_overflow <= 240;
}

// The mappings below add at most the 4 entries a CyclicMapping holds, of 8 to 32 bits, and at
// most 56 bits in a classic PDO (64 allowed; the 96-bit one is FD only): add() cannot fail.

/// RPDO1 (master -> drive): controlword + target position (CSP) or target torque (CST)
/// [+ the SYNC counter the set-point is for, see DriveConfig::sync_counter_overflow].
constexpr CyclicMapping command_mapping(const DriveConfig& c) {
  CyclicMapping m;
  m.fd = c.fd;
  (void)m.add(0x6040, 0, 16);
  if (c.mode == OperationMode::cyclic_synchronous_torque)
    (void)m.add(0x6071, 0, 16);
  else
    (void)m.add(0x607A, 0, 32);
  if (mirrors_sync_counter(c)) (void)m.add(object::setpoint_sync_counter.index, object::setpoint_sync_counter.sub, 8);
  return m;
}

/// TPDO1 (drive -> master). Classic: statusword + position actual (6 bytes);
/// FD: statusword + position + velocity + torque actual (12 bytes).
constexpr CyclicMapping feedback_mapping(const DriveConfig& c) {
  CyclicMapping m;
  m.fd = c.fd;
  (void)m.add(0x6041, 0, 16);
  (void)m.add(0x6064, 0, 32);
  if (c.fd) {
    (void)m.add(0x606C, 0, 32);
    (void)m.add(0x6077, 0, 16);
  }
  return m;
}

/// TPDO2 (classic only): velocity actual + torque actual (6 bytes). Empty for FD.
constexpr CyclicMapping feedback2_mapping(const DriveConfig& c) {
  CyclicMapping m;
  if (c.fd) return m;
  (void)m.add(0x606C, 0, 32);
  (void)m.add(0x6077, 0, 16);
  return m;
}

/// Number of feedback PDOs the drive sends per SYNC.
constexpr unsigned feedback_pdo_count(const DriveConfig& c) {
  return c.fd ? 1u : 2u;
}

}  // namespace loom::cia402
