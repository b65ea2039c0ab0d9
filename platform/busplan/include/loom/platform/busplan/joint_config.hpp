#pragma once
// How a robot's joints sit on its CAN buses: protocol, node/motor ID, bus,
// unit scaling. Shared by the controller, the simulator and the bus plan.
#include <array>
#include <cstddef>
#include <cstdint>

#include "loom/core/scalar.hpp"
#include "loom/platform/cia402/drive_config.hpp"
#include "loom/platform/mit/mit.hpp"

namespace loom::busplan {

enum class Protocol : std::uint8_t { cia402, mit };

constexpr const char* to_string(Protocol p) {
  return p == Protocol::cia402 ? "CiA 402" : "MIT";
}

struct JointBusConfig {
  const char* name = "";
  std::uint8_t bus = 0;  ///< index into the robot's bus list
  Protocol protocol = Protocol::cia402;
  cia402::DriveConfig drive{};  ///< CiA 402: node ID, mode, counts/rad, rated torque, FD PDOs
  mit::Model mit_model = mit::Model::ak80_9;
  std::uint8_t mit_motor_id = 1;       ///< MIT: command CAN ID
  std::uint32_t mit_reply_can_id = 0;  ///< MIT: the master's ID the replies come on
};

/// One CAN bus. For classic buses data_bitrate is ignored.
struct BusConfig {
  const char* name = "";
  std::uint32_t bitrate = 1'000'000;       ///< nominal (arbitration) bit rate, bit/s
  std::uint32_t data_bitrate = 1'000'000;  ///< CAN FD data-phase bit rate (with BRS), bit/s
  bool fd = false;
};

template <std::size_t MaxJoints, std::size_t MaxBuses>
struct RobotBusConfig {
  std::array<JointBusConfig, MaxJoints> joints{};
  std::size_t joint_count = 0;
  std::array<BusConfig, MaxBuses> buses{};
  std::size_t bus_count = 0;
  std::uint64_t cycle_ns = 1'000'000;  ///< control cycle: one command and one feedback per joint
  /// SYNC with the 1-byte counter (implied where a joint's set-points carry it:
  /// cia402::DriveConfig::sync_counter_overflow).
  bool sync_counter = false;
};

/// The CiA 301 maximum of the SYNC counter (0x1019): a set-point delayed by up to half of it,
/// 120 periods, is still known to be stale (cia402::order_of_setpoint).
inline constexpr std::uint8_t panda_sync_counter_overflow = 240;

/// The same plan with plain CiA 402 set-points (RPDO1 controlword + target, SYNC without
/// counter), for drives that do not implement the set-point SYNC counter 0x2F00.
template <std::size_t J, std::size_t B>
constexpr RobotBusConfig<J, B> without_setpoint_counter(RobotBusConfig<J, B> c) {
  c.sync_counter = false;
  for (std::size_t j = 0; j < c.joint_count && j < J; ++j) c.joints[j].drive.sync_counter_overflow = 0;
  return c;
}

inline constexpr std::size_t panda_joint_count = 7;
inline constexpr std::size_t panda_max_buses = 4;
using PandaBusConfig = RobotBusConfig<panda_joint_count, panda_max_buses>;

/// Joint torque limits tau_max (Franka docs, "Robot and interface specifications"), used as rated torque.
inline constexpr std::array<Scalar, panda_joint_count> panda_rated_torque_Nm{87, 87, 87, 87, 12, 12, 12};
/// 2^20 counts per joint revolution (a 20-bit absolute encoder at the joint output).
inline constexpr Scalar panda_counts_per_rad = Scalar(1048576.0 / 6.283185307179586);

/// The Panda's seven joints spread over `bus_count` buses (1..4) in order
/// (joints 1-4 on bus 0 and 5-7 on bus 1 for two buses), all CiA 402 CSP,
/// node IDs 1..7, set-points that carry the SYNC counter (overflow 240: the drives drop a
/// set-point overtaken or late on the way; without_setpoint_counter() for drives that lack
/// object 0x2F00); or MIT-mode actuators with motor IDs 1..7: AK10-9 on joints 1-4 and
/// AK80-9 on 5-7 (an AK80-9's 18 Nm peak cannot hold joint 4, which needs 21.9 Nm against
/// gravity at the ready pose with the hand: sim/dynamics; peaks from mit.hpp's model table).
constexpr PandaBusConfig make_panda_config(std::size_t bus_count, bool fd,
                                           Protocol protocol = Protocol::cia402,
                                           std::uint32_t data_bitrate = 5'000'000) {
  PandaBusConfig c;
  constexpr const char* bus_names[panda_max_buses] = {"can0", "can1", "can2", "can3"};
  constexpr const char* joint_names[panda_joint_count] = {"panda_joint1", "panda_joint2", "panda_joint3",
                                                          "panda_joint4", "panda_joint5", "panda_joint6",
                                                          "panda_joint7"};
  if (bus_count < 1) bus_count = 1;
  if (bus_count > panda_max_buses) bus_count = panda_max_buses;
  c.bus_count = bus_count;
  for (std::size_t b = 0; b < bus_count; ++b)
    c.buses[b] = BusConfig{bus_names[b], 1'000'000, fd ? data_bitrate : 1'000'000, fd};
  c.joint_count = panda_joint_count;
  c.sync_counter = protocol == Protocol::cia402;
  // Contiguous blocks, the first buses taking the extra joints: 7 over 2 = 4 + 3.
  const std::size_t per_bus = (panda_joint_count + bus_count - 1) / bus_count;
  for (std::size_t j = 0; j < panda_joint_count; ++j) {
    JointBusConfig& jc = c.joints[j];
    jc.name = joint_names[j];
    jc.bus = static_cast<std::uint8_t>(j / per_bus);
    jc.protocol = protocol;
    jc.drive.node_id = static_cast<std::uint8_t>(j + 1);
    jc.drive.mode = cia402::OperationMode::cyclic_synchronous_position;
    jc.drive.counts_per_rad = panda_counts_per_rad;
    jc.drive.rated_torque_Nm = panda_rated_torque_Nm[j];
    jc.drive.fd = fd && protocol == Protocol::cia402;
    jc.drive.cycle_us = 1000;
    jc.drive.heartbeat_ms = 20;
    jc.drive.sync_counter_overflow = protocol == Protocol::cia402 ? panda_sync_counter_overflow : 0;
    jc.mit_model = j < 4 ? mit::Model::ak10_9 : mit::Model::ak80_9;
    jc.mit_motor_id = static_cast<std::uint8_t>(j + 1);
    jc.mit_reply_can_id = 0;
  }
  return c;
}

/// The default Panda plan: two CAN FD buses (1 Mbit/s arbitration, 5 Mbit/s data),
/// joints 1-4 on can0 and 5-7 on can1, CiA 402 CSP with one 7-byte RPDO (with the SYNC
/// counter) and one 12-byte TPDO per joint. It fits the 70 % limit at 1 kHz (loom-busplan
/// shows ~54 % and ~42 %, heartbeats included); one or two classic buses do not.
constexpr PandaBusConfig panda_default_config() {
  return make_panda_config(2, true);
}

}  // namespace loom::busplan
