#pragma once
// How a robot's joints sit on its CAN buses: protocol, node/motor ID, bus,
// unit scaling. Shared by the controller, the simulator and the bus plan. The
// types are generic; a robot's own plan is built from its model above
// platform/ (the Panda's: loom/platform/controller/panda_bus_plan.hpp).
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
  bool sync_counter = false;           ///< SYNC with the 1-byte counter
};

}  // namespace loom::busplan
