#pragma once
// A controller of one's own from loom's parts: an XY stage, two linear axes
// on two CiA 402 drives (cyclic synchronous position) on one CAN bus, moved
// by a geometric fabric around a clamp on the table. loom::Scalar positions
// are metres here: cia402's "rad" is the axis unit, counts_per_rad its scale.
//
// Parts used (each one replaceable on its own):
//   canopen::SdoClient + SdoSequence   the start-up writes of each drive
//                                      (cia402::make_startup_writes: PDO
//                                      mappings, mode, interpolation period)
//   canopen::encode_nmt, encode_sync   start the drives, clock the cycle
//   cia402::DriveStateMachine          enable, and quick stop at the end
//   cia402::encode_command /           the cyclic exchange (RPDO1, TPDO1-2)
//     decode_feedback
//   point2d::ParticleFabric (robots/)  the motion: attractor, obstacle
//                                      barrier, execution energy, with speed
//                                      control at the root
// Firmware rules: no heap, fixed sizes, errors as values, buses and time
// passed in (can::Bus&, now_ns), so the same object runs on SocketCAN or, as
// in main.cpp, on the in-process virtual bus.
#include <array>
#include <cstdint>

#include "loom/core/core.hpp"
#include "loom/platform/can/bus.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sdo_sequence.hpp"
#include "loom/platform/canopen/sync.hpp"
#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/cia402/drive_state_machine.hpp"
#include "loom/platform/cia402/startup.hpp"
#include "loom/robots/point2d/particle_fabric.hpp"

namespace stage {

using loom::Scalar;
using loom::Vec;
inline constexpr int axes = 2;
inline constexpr std::uint64_t period_ns = 1'000'000;  // 1 kHz

/// The drives of the two axes: node 1 (x) and 2 (y), 1 count = 1 um.
inline loom::cia402::DriveConfig axis_drive(int axis) {
  loom::cia402::DriveConfig c;
  c.node_id = static_cast<std::uint8_t>(axis + 1);
  c.counts_per_rad = Scalar(1e6);
  c.fd = false;
  c.cycle_us = static_cast<std::uint32_t>(period_ns / 1000);
  return c;
}

enum class Phase : std::uint8_t { configuring, enabling, running, quick_stopping, done, failed };

/// The two-axis controller. start() once, then cycle(now_ns) every period.
class StageController {
 public:
  explicit StageController(loom::can::Bus& bus, const Vec<2>& target) : bus_(bus), target_(target) {
    loom::point2d::ParticleScene scene;
    scene.target = target;
    scene.obstacle_center = Vec<2>(Scalar(0.15), Scalar(0.1));  // the clamp [m]
    scene.obstacle_radius = Scalar(0.03);
    loom::point2d::ParticleFabricParams p;
    p.desired_speed = Scalar(0.2);  // m/s
    p.k = Scalar(2);                // m/s^2: the attractor's pull, a stage's acceleration
    p.alpha_psi = Scalar(20);       // 1/m: the pull fades within about 5 cm of the target
    p.alpha_m = Scalar(10);         // 1/m: the metric's radius, a stage's scale
    // The barrier's metric gain: the paper's 20 suits its particle (a 1 m obstacle, 2 m from the
    // target). Here the stage, coming back toward the clamp after a small overshoot, would be held
    // a few mm off the target by so heavy a metric (with 0.5 it is still 0.17 mm off after 10 s);
    // the barrier potential keeps the clamp at a distance all the same.
    p.k_b = Scalar(0.1);
    scene_ = scene;
    fabric_ = loom::point2d::make_particle_fabric(scene, p);
    speed_.radius_r = Scalar(0.05);
    speed_.alpha_beta = Scalar(60);
    speed_.desired_execution_energy = p.desired_speed;
    for (int a = 0; a < axes; ++a) {
      drive_[a] = axis_drive(a);
      sdo_.add_node(drive_[a].node_id);
      writes_[a] = SdoSequence(drive_[a].node_id, loom::cia402::make_startup_writes(drive_[a]),
                               loom::canopen::sdo_write_timeout_ns);
      machine_[a] = loom::cia402::DriveStateMachine(drive_[a].timeouts);
    }
  }

  Phase phase() const { return phase_; }
  const Vec<2>& measured() const { return measured_; }
  const Vec<2>& set_point() const { return q_desired_; }
  const loom::cia402::DriveStateMachine& machine(int axis) const { return machine_[axis]; }
  const loom::point2d::ParticleScene& scene() const { return scene_; }

  /// One period: read what arrived, advance the phase, send this period's frames.
  void cycle(std::uint64_t now_ns) {
    receive(now_ns);
    switch (phase_) {
      case Phase::configuring:
        configure(now_ns);
        break;
      case Phase::enabling:
      case Phase::quick_stopping:
        exchange(now_ns, measured_);  // hold where the axes are
        break;
      case Phase::running:
        move(now_ns);
        break;
      case Phase::done:
      case Phase::failed:
        break;
    }
  }

 private:
  using SdoSequence = loom::canopen::SdoSequence<loom::cia402::startup_write_capacity>;

  void receive(std::uint64_t now_ns) {
    std::array<loom::can::Frame, 16> frames;
    for (std::size_t n; (n = bus_.receive(frames)) != 0;) {
      for (std::size_t i = 0; i < n; ++i) {
        (void)sdo_.on_frame(frames[i], now_ns);  // SDO answers (other frames: not for it)
        for (int a = 0; a < axes; ++a) {
          if (loom::cia402::decode_feedback(drive_[a], frames[i], now_ns, feedback_[a]) !=
              loom::canopen::FrameStatus::ok)
            continue;
          if (feedback_[a].has_status_position) {
            machine_[a].on_statusword(feedback_[a].statusword, now_ns);
            measured_(a) = feedback_[a].position_rad;
          }
        }
      }
    }
  }

  void configure(std::uint64_t now_ns) {
    int done = 0;
    for (int a = 0; a < axes; ++a) {
      loom::can::Frame out;
      const auto status = writes_[a].step(sdo_, now_ns, out);
      if (status == loom::canopen::SdoSequenceStatus::send) bus_.send(out);
      if (writes_[a].status() == loom::canopen::SdoSequenceStatus::failed) phase_ = Phase::failed;
      if (status == loom::canopen::SdoSequenceStatus::done) ++done;
    }
    if (done == axes) {
      bus_.send(loom::canopen::encode_nmt(loom::canopen::NmtCommand::start_remote_node,
                                          loom::canopen::nmt_all_nodes));
      for (auto& m : machine_) m.request_enable(now_ns);
      phase_ = Phase::enabling;
    }
  }

  void move(std::uint64_t now_ns) {
    const Vec<2> target = target_;
    const loom::Status status = loom::euler_step(
        q_desired_, qd_desired_, Scalar(period_ns) * Scalar(1e-9), [&](const Vec<2>& q, const Vec<2>& qd) {
          loom::evaluate(fabric_, fabric_data_, q, qd);
          return loom::solve_with_speed_control(fabric_data_.channels, qd, (q - target).norm(), speed_).qdd;
        });
    const bool arrived = (q_desired_ - target_).norm() < Scalar(1e-4) && qd_desired_.norm() < Scalar(1e-3) &&
                         (measured_ - target_).norm() < Scalar(1e-4);
    if (!loom::is_usable(status) || arrived) {  // at the target, or the fabric gave no usable motion
      for (auto& m : machine_) m.request_quick_stop(now_ns);
      phase_ = Phase::quick_stopping;
    }
    exchange(now_ns, q_desired_);
  }

  /// The cyclic exchange: each drive's controlword and set-point, then SYNC
  /// (the drives act on it and answer with their feedback).
  void exchange(std::uint64_t now_ns, const Vec<2>& set_point) {
    int reached = 0;
    for (int a = 0; a < axes; ++a) {
      const std::uint16_t cw = machine_[a].controlword(now_ns);
      loom::can::Frame command;
      if (loom::cia402::encode_command(drive_[a], cw, set_point(a), command) != loom::cia402::ScaleStatus::ok)
        phase_ = Phase::failed;
      else
        bus_.send(command);
      if (loom::cia402::is_failure(machine_[a].status())) phase_ = Phase::failed;
      if (machine_[a].status() == loom::cia402::DriveMachineStatus::reached) ++reached;
    }
    bus_.send(loom::canopen::encode_sync());
    if (reached < axes || phase_ == Phase::failed) return;
    if (phase_ == Phase::enabling) {
      q_desired_ = measured_;  // the motion starts at rest where the axes are
      qd_desired_.setZero();
      phase_ = Phase::running;
    } else if (phase_ == Phase::quick_stopping) {
      phase_ = Phase::done;
    }
  }

  loom::can::Bus& bus_;
  Vec<2> target_;
  loom::point2d::ParticleScene scene_{};
  loom::point2d::ParticleFabric fabric_{};
  loom::point2d::ParticleFabric::Data fabric_data_{};
  loom::SpeedControlParams speed_{};
  std::array<loom::cia402::DriveConfig, axes> drive_{};
  std::array<loom::cia402::JointFeedback, axes> feedback_{};
  std::array<loom::cia402::DriveStateMachine, axes> machine_{};
  loom::canopen::SdoClient<axes> sdo_{};
  std::array<SdoSequence, axes> writes_{};
  Vec<2> measured_ = Vec<2>::Zero();
  Vec<2> q_desired_ = Vec<2>::Zero();
  Vec<2> qd_desired_ = Vec<2>::Zero();
  Phase phase_ = Phase::configuring;
};

}  // namespace stage
