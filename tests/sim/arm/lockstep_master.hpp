#pragma once
// A minimal CANopen / CiA 402 master for the simulator tests (host-only test helper):
// configures each drive with the cia402 start-up writes, starts the nodes, enables the
// drives and exchanges one RPDO + SYNC per cycle with the SimulatedArm in lockstep.
#include <array>
#include <memory>
#include <vector>

#include "loom/platform/busplan/joint_config.hpp"
#include "loom/platform/can/virtual_bus.hpp"
#include "loom/platform/canopen/emcy.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/pdo.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sync.hpp"
#include "loom/platform/cia402/startup.hpp"
#include "loom/sim/arm/simulated_arm.hpp"

namespace loom::sim::simtest {

using TestBus = can::VirtualBus<2, 64, 256>;

struct JointFeedbackRaw {
  std::uint16_t statusword = 0;
  std::int32_t position = 0;
  std::int32_t velocity = 0;
  std::int16_t torque = 0;
};

class LockstepHarness {
  static arm::SimulatedArmConfig plain_setpoints(arm::SimulatedArmConfig c) {
    c.buses = busplan::without_setpoint_counter(c.buses);
    return c;
  }

 public:
  /// This master sends plain set-points and a SYNC without counter (CiA 301's default), so the
  /// drives are configured without the set-point counter (busplan::without_setpoint_counter).
  explicit LockstepHarness(arm::SimulatedArmConfig config) : config_(plain_setpoints(config)) {
    can::VirtualBusConfig bc;
    bc.timed = false;  // ideal bus: lockstep tests are about protocol and dynamics
    for (auto& b : buses_) b = std::make_unique<TestBus>(bc);
    std::array<can::Bus*, 2> endpoints{&buses_[0]->node(1), &buses_[1]->node(1)};
    arm_ = std::make_unique<arm::SimulatedArm>(config_, endpoints);
  }
  arm::SimulatedArm& arm() { return *arm_; }
  can::Bus& master(int bus) { return buses_[bus]->node(0); }
  int bus_of(int j) const { return config_.buses.joints[j].bus; }

  /// Deliver everything pending in both directions; the arm handles frames without advancing.
  void exchange() {
    for (auto& b : buses_) b->run_until_idle();
    arm_->step_cycle();
    for (auto& b : buses_) b->run_until_idle();
  }
  std::vector<can::Frame> drain(int bus) {
    std::vector<can::Frame> out;
    std::array<can::Frame, 64> f;
    for (std::size_t n; (n = master(bus).receive(f)) > 0;) out.insert(out.end(), f.begin(), f.begin() + n);
    for (const can::Frame& fr : out) note(fr);
    return out;
  }
  void note(const can::Frame& f) {
    canopen::EmcyMessage m;
    if (canopen::decode_emcy(f, m) == canopen::FrameStatus::ok) emcys.push_back(m);
  }
  /// Configure every drive by SDO (cia402 start-up writes); returns the number of failed writes.
  int configure() {
    int failures = 0;
    for (int j = 0; j < 7; ++j) {
      const cia402::DriveConfig& dc = config_.buses.joints[j].drive;
      const cia402::StartupWrites w = cia402::make_startup_writes(dc);
      for (std::size_t k = 0; k < w.count; ++k) {
        master(bus_of(j)).send(canopen::encode_sdo_download_request(dc.node_id, w.writes[k].address,
                                                                    w.writes[k].value, w.writes[k].size));
        exchange();
        bool confirmed = false;
        for (const can::Frame& f : drain(bus_of(j))) {
          canopen::SdoResponse r;
          if (canopen::decode_sdo_response(f, dc.node_id, r) == canopen::FrameStatus::ok)
            confirmed = r.kind == canopen::SdoResponseKind::download_ack;
        }
        if (!confirmed) ++failures;
      }
    }
    for (int b = 0; b < 2; ++b)
      master(b).send(canopen::encode_nmt(canopen::NmtCommand::start_remote_node, 0));
    exchange();
    for (int b = 0; b < 2; ++b) drain(b);
    return failures;
  }
  /// One lockstep cycle: RPDO per joint (controlword + target), SYNC on both buses, feedback back.
  bool cycle(std::uint16_t controlword, const dynamics::JointVector& target_rad,
             const dynamics::JointVector& torque_Nm) {
    for (int j = 0; j < 7; ++j) {
      const cia402::DriveConfig& dc = config_.buses.joints[j].drive;
      const cia402::CyclicMapping m = cia402::command_mapping(dc);
      std::array<std::uint64_t, 2> v{controlword, 0};
      if (dc.mode == cia402::OperationMode::cyclic_synchronous_torque)
        v[1] = static_cast<std::uint16_t>(
            static_cast<std::int16_t>(std::lround(1000 * torque_Nm[j] / dc.rated_torque_Nm)));
      else
        v[1] = static_cast<std::uint32_t>(
            static_cast<std::int32_t>(std::lround(target_rad[j] * dc.counts_per_rad)));
      can::Frame f;
      // One value per entry, a standard COB-ID: it cannot fail; an empty frame would show in the drive.
      (void)canopen::encode_pdo(canopen::rpdo_cob_id(1, dc.node_id), m,
                                std::span<const std::uint64_t>(v.data(), m.count), f);
      master(bus_of(j)).send(f);
    }
    for (int b = 0; b < 2; ++b) master(b).send(canopen::encode_sync());
    for (auto& bus : buses_) bus->run_until_idle();
    const bool advanced = arm_->step_cycle();
    for (auto& bus : buses_) bus->run_until_idle();
    for (int b = 0; b < 2; ++b)
      for (const can::Frame& f : drain(b)) decode_feedback(f);
    return advanced;
  }
  void decode_feedback(const can::Frame& f) {
    for (int j = 0; j < 7; ++j) {
      const cia402::DriveConfig& dc = config_.buses.joints[j].drive;
      std::array<std::uint64_t, 4> v{};
      if (canopen::decode_pdo(f, canopen::tpdo_cob_id(1, dc.node_id), cia402::feedback_mapping(dc),
                              std::span(v)) == canopen::FrameStatus::ok) {
        feedback[j].statusword = static_cast<std::uint16_t>(v[0]);
        feedback[j].position = static_cast<std::int32_t>(canopen::pdo_sign_extend(v[1], 32));
      }
      if (canopen::decode_pdo(f, canopen::tpdo_cob_id(2, dc.node_id), cia402::feedback2_mapping(dc),
                              std::span(v)) == canopen::FrameStatus::ok) {
        feedback[j].velocity = static_cast<std::int32_t>(canopen::pdo_sign_extend(v[0], 32));
        feedback[j].torque = static_cast<std::int16_t>(canopen::pdo_sign_extend(v[1], 16));
      }
    }
  }
  dynamics::JointVector feedback_position() const {
    dynamics::JointVector q;
    for (int j = 0; j < 7; ++j) q[j] = feedback[j].position / config_.buses.joints[j].drive.counts_per_rad;
    return q;
  }
  /// A cycle in which the master sends nothing (free-running arm).
  void silent_cycle() {
    arm_->step_cycle();
    for (auto& bus : buses_) bus->run_until_idle();
    for (int b = 0; b < 2; ++b)
      for (const can::Frame& f : drain(b)) decode_feedback(f);
  }
  /// Shutdown, switch on, enable operation, holding the current feedback position.
  void enable(const dynamics::JointVector& hold) {
    for (int cw : {0x06, 0x07, 0x0F, 0x0F})
      cycle(static_cast<std::uint16_t>(cw), hold, dynamics::JointVector::Zero());
  }

  std::array<JointFeedbackRaw, 7> feedback{};
  std::vector<canopen::EmcyMessage> emcys;

 private:
  arm::SimulatedArmConfig config_;
  std::array<std::unique_ptr<TestBus>, 2> buses_;
  std::unique_ptr<arm::SimulatedArm> arm_;
};

}  // namespace loom::sim::simtest
