#pragma once
// A virtual "MIT mode" actuator for one simulated joint: the alternative to the
// virtual CiA 402 drive for robots built from quasi-direct-drive actuators (Ben
// Katz's mini-cheetah motor controller, CubeMars AK series). It answers the
// frames of platform/mit exactly as that firmware does. Host-only simulator code;
// it does not allocate.
//
// Behaviour, from Katz's firmware (github.com/bgkatz/motorcontrol, Core/Src):
//  - The CAN receive interrupt (stm32f4xx_it.c, CAN1_RX0_IRQHandler) answers
//    EVERY frame addressed to the motor ID, special frames included, with a reply
//    packed from the state at reception (position, velocity, torque = i_q Kt GR),
//    before the frame is acted on. Here: the joint state handed to on_frame() and
//    the torque of the last substep.
//  - FF..FC enters motor mode, FF..FD leaves it (back to the menu: gate driver off,
//    zero torque), FF..FE sets the position zero (only honoured outside motor mode,
//    fsm.c update_fsm: ZERO_CMD is handled in MENU_MODE only).
//  - Any other 8-byte frame is a command (p_des, v_des, kp, kd, t_ff) that takes
//    effect at once; in motor mode the torque is the impedance law
//    tau = kp (p_des - q) + kd (v_des - qd) + t_ff (foc.c torque_control),
//    limited here to the model's torque range.
//  - Command watchdog (fsm.c run_fsm, MOTOR_MODE): a counter of 40 kHz loop cycles
//    (hw_config.h DT = 25 us) is cleared by each command; once it exceeds
//    CAN_TIMEOUT (default 1000 cycles, main.c) = 25 ms, zero_commands() clears kp,
//    kd, t_ff, p_des and v_des: ZERO TORQUE, the joint coasts. It is not latching:
//    the next command is obeyed again. Modelled as: timed out while
//    now - last command > command_timeout_ns (25 ms), checked at every substep.
//    Option timeout_kd_Nms_per_rad > 0 replaces the zero torque by pure damping
//    -kd qd (what moteus calls its "zero velocity" timeout mode) for experiments.
//  - The watchdog is armed by the first command after entering motor mode (before
//    it the commands are zero anyway, as zero_commands() ran on the mode change).
//  - Frames of another length, RTR, extended or FD frames to the motor ID are
//    ignored (no reply). The 6-byte reply of Katz's firmware is sent on
//    reply_can_id (CAN_MASTER, 0 by default); no vendor bytes.
// Simulator additions: an injected fault drops the actuator out of motor mode (as a
// gate-driver fault stops commutation; the 6-byte reply has no error field, the
// master sees the torque field go to 0); frozen feedback freezes the replies.
#include <cstdint>

#include "loom/core/scalar.hpp"
#include "loom/platform/can/bus.hpp"
#include "loom/platform/mit/mit.hpp"
#include "loom/sim/drives/virtual_drive.hpp"

namespace loom::sim::drives {

/// Katz's CAN_TIMEOUT default (1000 loop cycles) times the loop period DT = 25 us.
inline constexpr std::uint64_t mit_command_timeout_ns = 1000ull * 25'000ull;

struct VirtualMitConfig {
  std::uint8_t motor_id = 1;       ///< CAN ID of the commands (CAN_ID)
  std::uint32_t reply_can_id = 0;  ///< CAN ID of the replies (CAN_MASTER)
  mit::Model model = mit::Model::ak80_9;
  std::uint64_t command_timeout_ns = mit_command_timeout_ns;  ///< 0: no watchdog (CAN_TIMEOUT 0)
  Scalar timeout_kd_Nms_per_rad = 0;  ///< 0: zero torque on timeout (the firmware); > 0: damping
  Scalar torque_limit_Nm = 0;         ///< 0: the model's torque range
};

class VirtualMitActuator {
 public:
  VirtualMitActuator() = default;
  explicit VirtualMitActuator(const VirtualMitConfig& config) { configure(config); }
  void configure(const VirtualMitConfig& config);

  /// Power-on: menu mode (not driving), commands zero. Katz's firmware sends nothing at boot.
  void power_on(std::uint64_t now_ns, Scalar q);
  /// Handle one received frame. Returns true if it was addressed to this motor and
  /// answered (a command or a special frame). `q`, `qd`: the joint's true state.
  bool on_frame(const can::Frame& f, std::uint64_t now_ns, can::Bus& bus, Scalar q, Scalar qd);
  /// Timers: injected faults. Call once per cycle.
  void update(std::uint64_t now_ns, Scalar q);
  /// Joint torque at simulated time now_ns (impedance law, watchdog, limit).
  Scalar torque(Scalar q, Scalar qd, std::uint64_t now_ns);

  /// True if in motor mode and the last command is older than the timeout at now_ns.
  bool timed_out(std::uint64_t now_ns) const;
  DriveFaultInjection& faults() { return injection_; }
  bool motor_mode() const { return motor_mode_; }
  const mit::Command& command() const { return command_; }
  std::uint64_t last_command_ns() const { return last_command_ns_; }
  std::uint32_t commands() const { return commands_; }
  std::uint32_t replies() const { return replies_; }
  /// How often the watchdog fired (transitions to timed out seen by torque()).
  std::uint32_t watchdog_trips() const { return watchdog_trips_; }
  /// Substep time at which the watchdog last fired (~0 if never).
  std::uint64_t watchdog_fired_ns() const { return watchdog_fired_ns_; }
  Scalar zero_offset_rad() const { return zero_rad_; }
  Scalar last_torque_Nm() const { return last_torque_; }
  std::uint8_t motor_id() const { return config_.motor_id; }
  const VirtualMitConfig& config() const { return config_; }
  const mit::ModelRanges& ranges() const { return mit::ranges(config_.model); }

 private:
  void reply(std::uint64_t now_ns, can::Bus& bus, Scalar q, Scalar qd);

  VirtualMitConfig config_{};
  DriveFaultInjection injection_{};
  bool motor_mode_ = false;
  bool armed_ = false;  ///< a command arrived since entering motor mode
  bool was_timed_out_ = false;
  bool fault_injected_ = false;
  bool frozen_ = false;
  Scalar frozen_q_ = 0, frozen_qd_ = 0;
  mit::Command command_{};
  Scalar zero_rad_ = 0;  ///< output position of the encoder zero (set-zero frame)
  std::uint64_t last_command_ns_ = 0;
  std::uint64_t watchdog_fired_ns_ = ~0ull;
  std::uint32_t commands_ = 0, replies_ = 0, watchdog_trips_ = 0;
  Scalar last_torque_ = 0;
};

}  // namespace loom::sim::drives
