#include "loom/sim/drives/virtual_mit_actuator.hpp"

#include <algorithm>
#include <cmath>

namespace loom::sim::drives {

void VirtualMitActuator::configure(const VirtualMitConfig& config) {
  config_ = config;
  motor_mode_ = armed_ = was_timed_out_ = false;
  command_ = mit::Command{};
}

void VirtualMitActuator::power_on(std::uint64_t, Scalar) {
  motor_mode_ = armed_ = was_timed_out_ = false;
  command_ = mit::Command{};
  last_torque_ = 0;
}

void VirtualMitActuator::reply(std::uint64_t now_ns, can::Bus& bus, Scalar q, Scalar qd) {
  if (!frozen_ && now_ns >= injection_.freeze_at_ns) {  // the encoder value stops changing from here
    frozen_ = true;
    frozen_q_ = q;
    frozen_qd_ = qd;
  }
  if (frozen_) {
    q = frozen_q_;
    qd = frozen_qd_;
  }
  mit::Reply r;
  r.motor_id = config_.motor_id;
  r.position_rad = q - zero_rad_;
  r.velocity_rad_s = qd;
  r.torque_Nm = last_torque_;
  can::Frame out;
  if (mit::encode_reply(config_.reply_can_id, config_.motor_id, ranges(), r, out) ==
      mit::EncodeStatus::non_finite)
    return;  // a diverged simulation: nothing sensible to put on the wire
  bus.send(out);
  ++replies_;
}

bool VirtualMitActuator::on_frame(const can::Frame& f, std::uint64_t now_ns, can::Bus& bus, Scalar q,
                                  Scalar qd) {
  mit::CommandKind kind{};
  mit::Command c;
  if (mit::decode_command(f, config_.motor_id, ranges(), kind, c) != mit::FrameStatus::ok) return false;
  // The firmware packs and sends the reply first, then acts on the frame.
  reply(now_ns, bus, q, qd);
  switch (kind) {
    case mit::CommandKind::enter_motor_mode:
      if (!motor_mode_) {
        motor_mode_ = true;
        armed_ = was_timed_out_ = false;
        command_ = mit::Command{};
      }
      break;
    case mit::CommandKind::exit_motor_mode:
      motor_mode_ = false;
      command_ = mit::Command{};
      break;
    case mit::CommandKind::set_zero:
      if (!motor_mode_) zero_rad_ = q;
      break;
    case mit::CommandKind::command:
      command_ = c;
      last_command_ns_ = now_ns;
      armed_ = true;
      ++commands_;
      break;
  }
  return true;
}

void VirtualMitActuator::update(std::uint64_t now_ns, Scalar) {
  if (!fault_injected_ && now_ns >= injection_.fault_at_ns) {
    fault_injected_ = true;
    injection_.fault_at_ns = ~0ull;
    motor_mode_ = false;  // commutation stops until the master enters motor mode again
    command_ = mit::Command{};
  }
}

bool VirtualMitActuator::timed_out(std::uint64_t now_ns) const {
  return motor_mode_ && armed_ && config_.command_timeout_ns > 0 && now_ns > last_command_ns_ &&
         now_ns - last_command_ns_ > config_.command_timeout_ns;
}

Scalar VirtualMitActuator::torque(Scalar q, Scalar qd, std::uint64_t now_ns) {
  Scalar tau = 0;
  const bool timeout = timed_out(now_ns);
  if (timeout && !was_timed_out_) {
    ++watchdog_trips_;
    watchdog_fired_ns_ = now_ns;
  }
  was_timed_out_ = timeout;
  if (!motor_mode_) {
    tau = 0;  // menu mode: gate driver disabled
  } else if (timeout) {
    tau = -config_.timeout_kd_Nms_per_rad * qd;  // 0 by default: zero_commands(), the joint coasts
  } else {
    // Impedance law of the firmware (foc.c torque_control), in output coordinates.
    const mit::Command& c = command_;
    tau = c.kp * (c.position_rad - (q - zero_rad_)) + c.kd * (c.velocity_rad_s - qd) + c.torque_Nm;
  }
  const Scalar limit = config_.torque_limit_Nm > 0 ? config_.torque_limit_Nm
                                                   : std::min(-ranges().torque.min, ranges().torque.max);
  last_torque_ = std::clamp(tau, -limit, limit);
  return last_torque_;
}

}  // namespace loom::sim::drives
