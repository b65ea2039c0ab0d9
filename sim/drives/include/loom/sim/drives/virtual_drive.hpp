#pragma once
// A virtual CiA 402 servo drive for one simulated joint: it answers on a CAN bus
// as a real drive would (CiA 301 NMT, heartbeat, expedited SDO server, PDOs with
// configurable mappings, SYNC-driven cyclic exchange, EMCY) and turns the
// master's set-points into joint torque (CSP with a drive-side position loop,
// or CST). Host-only simulator code; it does not allocate after construction.
//
// Timing of the cyclic exchange (CiA 301 synchronous PDOs, transmission type 1):
// an RPDO received between two SYNCs is latched and takes effect at the next
// SYNC; at each SYNC the drive samples its feedback and sends its TPDOs. A
// missing set-point (lost RPDO) or a lost SYNC is bridged as CSP drives do: the
// reference goes on at its last velocity (for at most 3 periods, then the
// watchdogs below act).
//
// Set-points that carry the SYNC counter (RPDO mapped with 0x2F00, SYNC counter
// overflow 0x1019 written: cia402 DriveConfig::sync_counter_overflow): a
// set-point is for one SYNC. One for a SYNC already gone (late) is dropped on
// arrival, and so is one that arrives after the set-point for the coming SYNC
// (overtaken on the way); a SYNC applies only the set-point carrying its own
// counter. A dropped set-point is bridged as a lost one (counted:
// stale_setpoints()). Without the counter the drive latches the last RPDO
// received, whichever it is.
//
// Units (platform/cia402 DriveConfig): position counts = rad * counts_per_rad
// (encoder resolution, the feedback is quantised to whole counts), velocity
// counts/s, torque in 0.1 % of the rated torque 0x6076.
//
// Faults raise EMCY (CiA 301 7.2.7) and latch the CiA 402 fault state:
//   0x8611 following error (CiA 402: |q_ref - q| > window in CSP)
//   0x2310 over-torque: the loop output saturated at the torque limit for longer
//          than over_torque_time (a continuous over-current, CiA 301 class 0x23)
//   0x8700 SYNC lost (CiA 402 "sync controller") while operation enabled
//   0x8250 RPDO timeout (CiA 301): no command for command_timeout while enabled
//   0xFF00 a fault injected by the test / loom-sim --fault
// A lost SYNC or command first quick-stops the joint (holds it), then faults.
#include <array>
#include <cstdint>

#include "loom/core/scalar.hpp"
#include "loom/platform/can/bus.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/pdo.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/cia402/drive_config.hpp"
#include "loom/platform/cia402/statusword.hpp"

namespace loom::sim {

namespace emcy_code {
inline constexpr std::uint16_t following_error = 0x8611;
inline constexpr std::uint16_t over_torque = 0x2310;
inline constexpr std::uint16_t sync_lost = 0x8700;
inline constexpr std::uint16_t rpdo_timeout = 0x8250;
inline constexpr std::uint16_t injected = 0xFF00;
}  // namespace emcy_code

struct VirtualDriveConfig {
  cia402::DriveConfig drive{};
  Scalar torque_limit_Nm = 87;          ///< output saturation (0x6072 = 1000 per mille of rated)
  Scalar velocity_limit_rad_s = 2.175;  ///< CSP set-point velocity clamp (internal limit bit 11)
  Scalar kp_Nm_per_rad = 1000;          ///< CSP position loop, run every substep
  Scalar kd_Nms_per_rad = 20;
  Scalar ki_Nm_per_rad_s = 0;  ///< integral action: removes the static (gravity) error
  Scalar following_error_window_rad = Scalar(0.1);
  std::uint64_t over_torque_time_ns = 200'000'000;
  std::uint64_t sync_timeout_ns = 0;     ///< 0: 3 cycles
  std::uint64_t command_timeout_ns = 0;  ///< 0: 3 cycles
};

/// What the simulator may do to one drive (loom-sim --fault, tests).
struct DriveFaultInjection {
  std::uint64_t fault_at_ns = ~0ull;   ///< raise EMCY 0xFF00 and fault at this time
  std::uint64_t freeze_at_ns = ~0ull;  ///< feedback stops changing from this time
};

class VirtualDrive {
 public:
  VirtualDrive() = default;
  explicit VirtualDrive(const VirtualDriveConfig& config) { configure(config); }
  void configure(const VirtualDriveConfig& config);

  /// Power-on: boot-up message, pre-operational, default mappings.
  void power_on(std::uint64_t now_ns, can::Bus& bus, Scalar q);
  /// Handle one received frame (anything on the bus; frames for others are ignored).
  /// `q`, `qd`, `tau` are the joint's true state, sampled for TPDOs at SYNC.
  void on_frame(const can::Frame& f, std::uint64_t now_ns, can::Bus& bus, Scalar q, Scalar qd);
  /// Timers: heartbeat production, SYNC/command watchdogs, injected faults. Call once per cycle.
  void update(std::uint64_t now_ns, can::Bus& bus, Scalar q);
  /// Joint torque for the current substep (position loop in CSP, set-point in CST,
  /// hold when quick-stopped or disabled: the holding brake is modelled as a position hold).
  Scalar torque(Scalar q, Scalar qd, std::uint64_t now_ns);

  DriveFaultInjection& faults() { return injection_; }
  /// Change the output torque limit (tests, fault scenarios: a weak joint).
  void set_torque_limit(Scalar limit_Nm) { config_.torque_limit_Nm = limit_Nm; }
  cia402::DriveState state() const { return state_; }
  canopen::NmtState nmt_state() const { return nmt_; }
  std::uint16_t statusword() const;
  std::uint16_t last_emcy() const { return last_emcy_; }
  std::uint32_t emcy_count() const { return emcy_count_; }
  std::int8_t mode() const { return mode_; }
  std::uint8_t node_id() const { return config_.drive.node_id; }
  std::uint32_t syncs() const { return syncs_; }
  /// Set-points dropped as late or out of order (only where they carry the SYNC counter).
  std::uint32_t stale_setpoints() const { return stale_setpoints_; }
  const VirtualDriveConfig& config() const { return config_; }
  Scalar last_torque_Nm() const { return last_torque_; }

 private:
  using Mapping = canopen::PdoMapping<8>;
  struct Pdo {
    std::uint32_t cob_id = 0;  ///< with bit 31 = invalid
    std::uint8_t transmission = 1;
    Mapping mapping{};
  };
  void reset_communication();
  void handle_sdo(const can::Frame& f, std::uint64_t now_ns, can::Bus& bus, Scalar q, Scalar qd);
  /// `counter`: the SYNC's counter byte (0: a SYNC without counter).
  void handle_sync(std::uint8_t counter, std::uint64_t now_ns, can::Bus& bus, Scalar q, Scalar qd);
  void handle_rpdo(unsigned n, const can::Frame& f, std::uint64_t now_ns);
  void apply_controlword(std::uint16_t cw, std::uint64_t now_ns, Scalar q);
  void raise_fault(std::uint16_t code, std::uint64_t now_ns, can::Bus& bus);
  bool read_object(std::uint16_t index, std::uint8_t sub, Scalar q, Scalar qd, std::uint64_t& value,
                   std::uint8_t& size, std::uint32_t& abort) const;
  std::uint32_t write_object(std::uint16_t index, std::uint8_t sub, std::uint32_t value);
  bool write_mapped(std::uint16_t index, std::uint8_t sub, std::uint64_t raw);
  std::uint64_t cycle_ns() const;
  Scalar counts_per_rad() const { return config_.drive.counts_per_rad; }

  VirtualDriveConfig config_{};
  DriveFaultInjection injection_{};
  canopen::NmtState nmt_ = canopen::NmtState::boot_up;
  cia402::DriveState state_ = cia402::DriveState::switch_on_disabled;
  std::array<Pdo, 4> rpdo_{};
  std::array<Pdo, 4> tpdo_{};
  std::uint16_t heartbeat_ms_ = 0;
  std::uint8_t interpolation_value_ = 1;
  std::int8_t interpolation_exponent_ = -3;
  std::int8_t mode_ = 8;

  // Set-points: latched from RPDOs, applied at SYNC.
  std::uint16_t controlword_ = 0, latched_controlword_ = 0;
  std::int32_t target_position_ = 0, latched_target_position_ = 0;
  std::int16_t target_torque_ = 0, latched_target_torque_ = 0;
  bool command_latched_ = false;
  // The SYNC counter: 0x1019 as written, the last SYNC's counter, the latched set-point's.
  std::uint8_t sync_counter_overflow_ = 0;
  std::uint8_t last_sync_counter_ = 0;
  std::uint8_t latched_sync_counter_ = 0;
  std::uint32_t stale_setpoints_ = 0;

  // Position loop: linear interpolation of the target over one interpolation period.
  Scalar reference_from_ = 0, reference_to_ = 0, reference_velocity_ = 0;
  std::uint64_t reference_start_ns_ = 0;
  Scalar hold_position_ = 0;
  bool internal_limit_ = false;
  bool following_error_ = false;
  Scalar last_torque_ = 0;
  Scalar integral_Nm_ = 0;
  std::uint64_t last_torque_ns_ = 0;
  std::uint64_t saturated_since_ns_ = ~0ull;

  // Watchdogs and timers.
  std::uint64_t last_sync_ns_ = 0, last_command_ns_ = 0, last_heartbeat_ns_ = 0;
  bool watchdog_tripped_ = false;
  std::uint64_t watchdog_at_ns_ = 0;
  std::uint16_t watchdog_code_ = 0;
  std::uint16_t last_emcy_ = 0;
  std::uint32_t emcy_count_ = 0;
  std::uint32_t syncs_ = 0;
  bool fault_injected_ = false;
  bool frozen_ = false;
  Scalar frozen_q_ = 0, frozen_qd_ = 0;
  Scalar last_q_ = 0;
};

}  // namespace loom::sim
