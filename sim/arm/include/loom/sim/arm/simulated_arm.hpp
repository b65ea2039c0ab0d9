#pragma once
// The simulated Panda on its CAN buses: the rigid-body model (sim/dynamics),
// one virtual CiA 402 drive per joint (sim/drives) on the bus the bus plan
// assigns -- or, for joints whose bus-plan protocol is busplan::Protocol::mit, a
// virtual MIT-mode actuator (motor ID, reply ID and model from the bus plan) --
// fault injection and a CSV log of the true state. Host-only.
//
// Lockstep use (tests, `loom-paper cubbies`): the master sends its RPDOs and a
// SYNC on every bus, the bus is advanced, then step_cycle() lets every drive
// handle what arrived (SYNC: apply set-points, send TPDOs sampled now) and, once
// every bus has seen a SYNC, integrates one cycle (substeps with the drives'
// torques). Simulated time advances one cycle per SYNC, so runs are exactly
// reproducible. Free-running use (loom-sim real time): step_cycle() always
// advances one cycle; missing SYNCs then trip the drives' watchdogs.
// MIT buses have no SYNC: in lockstep a bus whose joints are all MIT actuators is
// ready once every actuator on it received a frame (its command of the cycle), or
// on a SYNC (COB-ID 0x080, which no MIT motor ID 0..127 answers) -- the master
// sends SYNC alone to let simulated time pass without commanding anybody.
#include <array>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>

#include "loom/platform/can/bus.hpp"
#include "loom/platform/controller/panda_bus_plan.hpp"
#include "loom/sim/drives/virtual_drive.hpp"
#include "loom/sim/drives/virtual_mit_actuator.hpp"
#include "loom/sim/dynamics/integrator.hpp"
#include "loom/sim/dynamics/panda_model.hpp"
#include "loom/sim/scene/scene.hpp"

namespace loom::sim::arm {

enum class TimingMode : std::uint8_t { lockstep, free_running };

struct SimulatedArmConfig {
  controller::PandaBusConfig buses = controller::make_panda_config(2, false);
  dynamics::ModelOptions model{};
  dynamics::IntegrationMethod method = dynamics::IntegrationMethod::semi_implicit_euler;
  int substeps = 10;  ///< 10 kHz inside the 1 ms cycle
  TimingMode timing = TimingMode::lockstep;
  dynamics::JointVector q0 =
      (dynamics::JointVector() << 0, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398).finished();
  dynamics::JointVector qd0 = dynamics::JointVector::Zero();
  /// CSP loop bandwidth w: PID kp = 3 M_ii w^2, kd = 3 M_ii w, ki = M_ii w^3 (triple pole at -w
  /// on the diagonal inertia M_ii(q0)).
  Scalar position_loop_hz = 15;
  std::uint32_t lost_frame_ppm = 0;  ///< frames the drives send that never reach the bus
  std::uint64_t lost_frame_from_ns = 0;  ///< ...from this simulated time on
  std::uint64_t loss_seed = 1;
};

class SimulatedArm {
 public:
  /// `buses[i]` is the bus named config.buses.buses[i]; it must outlive the arm.
  SimulatedArm(const SimulatedArmConfig& config, std::span<can::Bus* const> buses);

  /// Boot every drive (boot-up heartbeats).
  void power_on();
  /// Handle every received frame; advance one cycle if due (see above). True if time advanced.
  bool step_cycle();

  std::uint64_t time_ns() const { return time_ns_; }
  std::uint64_t cycles() const { return cycles_; }
  const dynamics::ChainState<panda::dof>& state() const { return state_; }
  const dynamics::JointVector& applied_torque() const { return tau_; }
  /// The CiA 402 drive of a joint (unused for MIT joints).
  drives::VirtualDrive& drive(int joint) { return drives_[joint]; }
  /// The MIT actuator of a joint (unused for CiA 402 joints).
  drives::VirtualMitActuator& mit_actuator(int joint) { return mit_[joint]; }
  bool is_mit(int joint) const { return config_.buses.joints[joint].protocol == busplan::Protocol::mit; }
  /// Fault injection of a joint, whichever its protocol.
  drives::DriveFaultInjection& fault_injection(int joint) {
    return is_mit(joint) ? mit_[joint].faults() : drives_[joint].faults();
  }
  const dynamics::Model& model() const { return model_; }
  /// Start a CSV log of the true state (one row per cycle): t_s, q1..7, qd1..7, tau1..7.
  /// Host-only: writes through stdio.
  bool open_log(const char* path);
  /// Check the arm against `scene` after every cycle (contact events in contacts()).
  /// The scene must outlive the arm. Host-only: the monitor allocates its event list.
  void set_scene(const scene::Scene& scene);
  const scene::ContactMonitor* contacts() const { return contacts_.get(); }
  ~SimulatedArm();

 private:
  class LossyBus;
  can::Bus& bus_of(int joint) const;
  void receive_all(bool& synced_all);
  void integrate_cycle_with_drives();
  bool lose_frame();

  SimulatedArmConfig config_;
  std::array<can::Bus*, controller::panda_max_buses> buses_{};
  std::array<drives::VirtualDrive, panda::dof> drives_{};
  std::array<drives::VirtualMitActuator, panda::dof> mit_{};
  std::array<bool, panda::dof> addressed_{};  ///< MIT: a frame arrived this cycle
  dynamics::Model model_;
  dynamics::Data data_;
  dynamics::ChainState<panda::dof> state_;
  dynamics::JointVector tau_ = dynamics::JointVector::Zero();
  std::array<bool, controller::panda_max_buses> synced_{};
  std::uint64_t time_ns_ = 0;
  std::uint64_t cycles_ = 0;
  std::uint64_t rng_ = 1;
  std::FILE* log_ = nullptr;
  std::unique_ptr<scene::ContactMonitor> contacts_;
};

}  // namespace loom::sim::arm
