#pragma once
// The Panda's bus plan: how its seven joints sit on its CAN buses, built from
// robots/panda's PandaModel (joint count, torque limits) with the generic plan
// types of platform/busplan. It lives in the controller layer, the one that
// combines robots/ with platform/, so that platform/ stays free of any robot.
// Header-only and freestanding (target loom::panda_bus_plan): the controller,
// the simulator, loom-busplan and the bare-metal builds share this one plan.
#include <array>
#include <cstddef>
#include <cstdint>

#include "loom/core/scalar.hpp"
#include "loom/platform/busplan/joint_config.hpp"
#include "loom/robots/panda/model.hpp"

namespace loom::controller {

inline constexpr std::size_t panda_joint_count = panda::dof;
inline constexpr std::size_t panda_max_buses = 4;
using PandaBusConfig = busplan::RobotBusConfig<panda_joint_count, panda_max_buses>;

/// 2^20 counts per joint revolution (a 20-bit absolute encoder at the joint output).
inline constexpr Scalar panda_counts_per_rad = Scalar(1048576.0 / 6.283185307179586);

/// A drive's rated torque (0x6076, the unit of its torque objects): the joint's torque
/// limit tau_max (PandaModel::tau_max_Nm).
constexpr Scalar panda_rated_torque_Nm(std::size_t joint) {
  return static_cast<Scalar>(panda::PandaModel::tau_max_Nm[joint]);
}

/// The joint drive the Panda plan expects at every node, checked at start-up (0x1000, 0x1018:01,
/// :02): a CiA 402 servo drive (0x00020192) of vendor 0x4C4F4F4D, product 0x402 -- the device
/// sim/drives simulates (sim/drives/loom_virtual_drive.eds); a vendor-ID not assigned by CiA (the
/// ASCII of "LOOM"). Real drives: give their identity (e.g. from their DCF, canopen::parse_dcf).
inline constexpr canopen::ExpectedIdentity panda_drive_identity{0x00020192, 0xFFFFFFFFu, 0x4C4F4F4D, 0x00000402, 0, 0};

/// The Panda's seven joints spread over `bus_count` buses (1..4) in order
/// (joints 1-4 on bus 0 and 5-7 on bus 1 for two buses), all CiA 402 CSP,
/// node IDs 1..7; or MIT-mode actuators with motor IDs 1..7: AK10-9 on joints 1-4 and
/// AK80-9 on 5-7 (an AK80-9's 18 Nm peak cannot hold joint 4, which needs 21.9 Nm against
/// gravity at the ready pose with the hand: sim/dynamics; peaks from mit.hpp's model table).
constexpr PandaBusConfig make_panda_config(std::size_t bus_count, bool fd,
                                           busplan::Protocol protocol = busplan::Protocol::cia402,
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
    c.buses[b] = busplan::BusConfig{bus_names[b], 1'000'000, fd ? data_bitrate : 1'000'000, fd};
  c.joint_count = panda_joint_count;
  // Contiguous blocks, the first buses taking the extra joints: 7 over 2 = 4 + 3.
  const std::size_t per_bus = (panda_joint_count + bus_count - 1) / bus_count;
  for (std::size_t j = 0; j < panda_joint_count; ++j) {
    busplan::JointBusConfig& jc = c.joints[j];
    jc.name = joint_names[j];
    jc.bus = static_cast<std::uint8_t>(j / per_bus);
    jc.protocol = protocol;
    jc.drive.node_id = static_cast<std::uint8_t>(j + 1);
    jc.drive.mode = cia402::OperationMode::cyclic_synchronous_position;
    jc.drive.counts_per_rad = panda_counts_per_rad;
    jc.drive.rated_torque_Nm = panda_rated_torque_Nm(j);
    jc.drive.fd = fd && protocol == busplan::Protocol::cia402;
    jc.drive.cycle_us = 1000;
    jc.drive.heartbeat_ms = 20;
    jc.drive.identity = panda_drive_identity;
    jc.mit_model = j < 4 ? mit::Model::ak10_9 : mit::Model::ak80_9;
    jc.mit_motor_id = static_cast<std::uint8_t>(j + 1);
    jc.mit_reply_can_id = 0;
  }
  return c;
}

/// The default Panda plan: two CAN FD buses (1 Mbit/s arbitration, 5 Mbit/s data),
/// joints 1-4 on can0 and 5-7 on can1, CiA 402 CSP with one 6-byte RPDO and one
/// 12-byte TPDO per joint. It fits the 70 % limit at 1 kHz (loom-busplan shows
/// ~52 % and ~40 %); one or two classic buses do not.
constexpr PandaBusConfig panda_default_config() {
  return make_panda_config(2, true);
}

}  // namespace loom::controller
