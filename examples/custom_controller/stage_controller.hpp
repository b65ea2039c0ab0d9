#pragma once
// A controller of one's own from loom's parts: an XY stage, two linear axes
// on two CiA 402 drives (cyclic synchronous position) on one CAN bus, moved
// by a geometric fabric around a clamp on the table. loom::Scalar positions
// are metres here: cia402's "rad" is the axis unit, counts_per_rad its scale.
//
// Parts used (each one replaceable on its own):
//   can::BusSet                      the buses the controller owns (one here)
//   cia402::DriveGroup               the drives: NMT reset and boot-up, the SDO
//                                    start-up writes, NMT start, the CiA 402
//                                    enable, the cyclic RPDO/TPDO exchange and
//                                    SYNC, the quick stop at the end
//   point2d::ParticleFabric (robots/) the motion: attractor, obstacle barrier,
//                                    execution energy, with speed control at
//                                    the root
// Firmware rules: no heap, fixed sizes, errors as values, buses and time
// passed in (can::Bus*, now_ns), so the same object runs on SocketCAN or, as
// in main.cpp, on the in-process virtual bus.
#include <array>
#include <cstdint>

#include "loom/core/core.hpp"
#include "loom/platform/can/bus_set.hpp"
#include "loom/platform/cia402/drive_group.hpp"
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

enum class Phase : std::uint8_t { bringing_up, running, quick_stopping, done, failed };

/// The two-axis controller. Constructed on its bus, then cycle(now_ns) every period.
class StageController {
 public:
  StageController(loom::can::Bus& bus, const Vec<2>& target) : target_(target) {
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

    loom::can::Bus* ports[] = {&bus};
    bool ok = buses_.assign(ports);
    group_.attach(buses_);
    for (int a = 0; a < axes; ++a) ok = group_.add({axis_drive(a), 0, a}) && ok;
    if (ok)
      group_.start();
    else
      phase_ = Phase::failed;  // a drive the group cannot take (its capacity, a node ID twice)
  }

  Phase phase() const { return phase_; }
  Vec<2> measured() const { return Vec<2>(q_[0], q_[1]); }
  const Vec<2>& set_point() const { return q_desired_; }
  const loom::cia402::BringUpFailure& failure() const { return group_.failure(); }
  const loom::point2d::ParticleScene& scene() const { return scene_; }

  /// One period: read what arrived, advance, send this period's frames and SYNC.
  void cycle(std::uint64_t now_ns) {
    group_.begin_period();
    buses_.receive([&](std::size_t b, const loom::can::Frame& f) { return group_.on_frame(b, f, now_ns); });
    group_.estimate(now_ns, q_, qd_, phase_ == Phase::running);
    switch (phase_) {
      case Phase::bringing_up:
        bring_up(now_ns);
        break;
      case Phase::running:
        move(now_ns);
        break;
      case Phase::quick_stopping:
        if (group_.settled()) phase_ = Phase::done;
        break;
      case Phase::done:
      case Phase::failed:
        break;
    }
    std::array<Scalar, axes> target{q_desired_(0), q_desired_(1)};
    if (group_.transmit(now_ns, target, sent_) != 0) phase_ = Phase::failed;  // a set-point out of range
    group_.sync();
  }

 private:
  void bring_up(std::uint64_t now_ns) {
    q_desired_ = measured();  // hold where the axes are until they are enabled
    switch (group_.step_bring_up(now_ns)) {
      case loom::cia402::BringUpStatus::enabled:
        group_.hand_over();
        qd_desired_.setZero();  // the motion starts at rest where the axes are
        phase_ = Phase::running;
        break;
      case loom::cia402::BringUpStatus::failed:
        group_.abandon_start(now_ns);
        phase_ = Phase::failed;
        break;
      case loom::cia402::BringUpStatus::idle:
      case loom::cia402::BringUpStatus::in_progress:
        break;
    }
  }

  void move(std::uint64_t now_ns) {
    const Vec<2> target = target_;
    const loom::Status status = loom::euler_step(
        q_desired_, qd_desired_, Scalar(period_ns) * Scalar(1e-9), [&](const Vec<2>& q, const Vec<2>& qd) {
          // evaluate()'s status is also the channels' status, which the solve checks first.
          (void)loom::evaluate(fabric_, fabric_data_, q, qd);
          return loom::solve_with_speed_control(fabric_data_.channels, qd, (q - target).norm(), speed_).qdd;
        });
    const bool arrived = (q_desired_ - target_).norm() < Scalar(1e-4) && qd_desired_.norm() < Scalar(1e-3) &&
                         (measured() - target_).norm() < Scalar(1e-4);
    if (!loom::is_usable(status) || arrived) {  // at the target, or the fabric gave no usable motion
      group_.request_quick_stop(now_ns);
      phase_ = Phase::quick_stopping;
    }
  }

  Vec<2> target_;
  loom::point2d::ParticleScene scene_{};
  loom::point2d::ParticleFabric fabric_{};
  loom::point2d::ParticleFabric::Data fabric_data_{};
  loom::SpeedControlParams speed_{};
  loom::can::BusSet<1> buses_{};
  loom::cia402::DriveGroup<axes, 1> group_{};
  std::array<Scalar, axes> q_{}, qd_{}, sent_{};
  Vec<2> q_desired_ = Vec<2>::Zero();
  Vec<2> qd_desired_ = Vec<2>::Zero();
  Phase phase_ = Phase::bringing_up;
};

}  // namespace stage
