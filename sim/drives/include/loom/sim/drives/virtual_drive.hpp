#pragma once
// A virtual CiA 402 servo drive for one simulated joint: it answers on a CAN bus
// as a real drive would (CiA 301 NMT, heartbeat, expedited SDO server, PDOs with
// configurable mappings and transmission types, SYNC-driven cyclic exchange, EMCY)
// and turns the master's set-points into joint torque (CSP with a drive-side
// position loop, or CST). Host-only simulator code; it does not allocate after
// construction. Its object dictionary is documented, object by object, in
// sim/drives/loom_virtual_drive.eds (CiA 306), which a test reads back from the drive.
//
// Timing of the cyclic exchange (CiA 301 synchronous PDOs): an RPDO of
// transmission type 0..240 received between two SYNCs is latched and takes
// effect at the next SYNC (types 254/255: at once); at each SYNC the drive
// samples its feedback and sends the TPDOs whose type says so (1..240: every
// n-th SYNC; 0: when the data changed; 254/255: every event time 0x1800:05).
// A missing set-point (lost RPDO) or a lost SYNC is bridged as CSP drives do:
// the reference goes on at its last velocity for at most 3 interpolation periods.
//
// Watchdogs, from the object dictionary the master writes (none by default):
//   SYNC: no SYNC for more than 3 x the communication cycle period 0x1006 (us);
//   RPDO: no RPDO n for more than its event time 0x1400+n-1:05 (ms), CiA 301
//   deadline monitoring, from its first reception on.
// While the drive is enabled (operation enabled) a trip is a communication
// error answered with the abort connection option 0x6007: 0 EMCY only,
// 1 fault (default), 2 disable voltage, 3 quick stop.
//
// Set-points that carry the SYNC counter (RPDO mapped with 0x2F00, SYNC counter
// overflow 0x1019 written: cia402 DriveConfig::sync_counter_overflow, both by the
// master's start-up writes; the default RPDO1 mapping is controlword + target): a
// set-point is for one SYNC. One for a SYNC already gone (late) is dropped on
// arrival, and so is one that arrives after the set-point for the coming SYNC
// (overtaken on the way); a SYNC applies only the set-point carrying its own
// counter. A dropped set-point is bridged as a lost one (counted:
// stale_setpoints()). Without the counter the drive latches the last RPDO
// received, whichever it is.
//
// Units (platform/cia402 DriveConfig): position counts = rad * counts_per_rad
// (the Panda plan: 2^20 counts per joint revolution, 0x608F; the feedback is
// quantised to whole counts), velocity counts/s, torque 0x6071/0x6077/0x6072 in
// 0.1 % of the rated torque 0x6076 (mNm).
//
// EMCY (CiA 301 7.2.7), the error register 0x1001 in byte 2 (bit 0 generic,
// 1 current, 4 communication, 5 device profile, 7 manufacturer):
//   0x8611 following error (CiA 402: |q_ref - q| > 0x6065 in CSP)      fault, 0x21
//   0x2310 over-torque: the loop output saturated at the torque limit for longer
//          than over_torque_time (a continuous over-current, CiA 301 class 0x23)  fault, 0x03
//   0x8700 SYNC lost (CiA 402 "sync controller")                   0x6007, 0x11
//   0x8250 RPDO timeout (CiA 301 deadline)                          0x6007, 0x11
//   0x8210 RPDO shorter than its mapping (not processed)            0x11 until a good one
//   0x8220 RPDO longer than its mapping (the mapped bytes are used) 0x11 until a good one
//   0x8240 SYNC whose length does not match 0x1019                  0x11 until a good one
//   0xFF00 a fault injected by the test / loom-sim --fault          fault, 0x81
//   0x0000 error reset: sent when an error is gone (fault reset, a good frame),
//          with what remains in the error register
// A fault passes through "fault reaction active" (the joint held) for one
// interpolation period before "fault". No EMCY is sent while NMT-stopped (CiA 301:
// only NMT and heartbeat there); 0x1001 and 0x603F still show the error.
#include <array>
#include <cstdint>
#include <span>

#include "loom/core/scalar.hpp"
#include "loom/platform/can/bus.hpp"
#include "loom/platform/canopen/emcy.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/pdo.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/cia402/drive_config.hpp"
#include "loom/platform/cia402/statusword.hpp"

namespace loom::sim::drives {

namespace emcy_code {
inline constexpr std::uint16_t error_reset = 0x0000;
inline constexpr std::uint16_t following_error = 0x8611;
inline constexpr std::uint16_t over_torque = 0x2310;
inline constexpr std::uint16_t sync_lost = 0x8700;
inline constexpr std::uint16_t rpdo_timeout = 0x8250;
inline constexpr std::uint16_t pdo_length_short = 0x8210;
inline constexpr std::uint16_t pdo_length_exceeded = 0x8220;
inline constexpr std::uint16_t sync_length = 0x8240;
inline constexpr std::uint16_t injected = 0xFF00;
}  // namespace emcy_code

namespace error_register = canopen::error_register;  ///< 0x1001 bits (platform/canopen emcy.hpp)

/// The identity 0x1018 of the simulated drive (and 0x1000 device type). The vendor ID is not
/// one assigned by CiA: it is the ASCII of "LOOM", chosen so that it names no real vendor.
/// The Panda's bus plan expects this device (controller::panda_drive_identity, platform/controller).
inline constexpr std::uint32_t virtual_drive_device_type = 0x00020192;  ///< CiA 402, servo drive
inline constexpr std::uint32_t virtual_drive_vendor_id = 0x4C4F4F4D;
inline constexpr std::uint32_t virtual_drive_product_code = 0x00000402;
inline constexpr std::uint32_t virtual_drive_revision = 0x00010000;  ///< major 1, minor 0

/// One entry of the drive's object dictionary: what an SDO client may do with it.
enum class ObjectAccess : std::uint8_t { ro, rw, constant };
struct ObjectEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint16_t data_type = 0;  ///< CiA 301 data type index: 0x02 INTEGER8 .. 0x07 UNSIGNED32
  ObjectAccess access = ObjectAccess::ro;
  bool pdo_mappable = false;
  constexpr std::uint8_t size() const {
    return data_type == 0x02 || data_type == 0x05 ? 1 : data_type == 0x03 || data_type == 0x06 ? 2 : 4;
  }
};

struct VirtualDriveConfig {
  cia402::DriveConfig drive{};
  Scalar torque_limit_Nm = 87;          ///< output saturation (0x6072 = 1000 per mille of rated)
  Scalar velocity_limit_rad_s = 2.175;  ///< CSP set-point velocity clamp (internal limit bit 11)
  Scalar kp_Nm_per_rad = 1000;          ///< CSP position loop, run every substep
  Scalar kd_Nms_per_rad = 20;
  Scalar ki_Nm_per_rad_s = 0;  ///< integral action: removes the static (gravity) error
  Scalar following_error_window_rad = Scalar(0.1);  ///< 0x6065 at power-on
  std::uint64_t over_torque_time_ns = 200'000'000;
  std::uint32_t serial_number = 0;  ///< 0x1018:04; 0: the node ID
};

/// What the simulator may do to one drive (loom-sim --fault, tests).
struct DriveFaultInjection {
  std::uint64_t fault_at_ns = ~0ull;   ///< raise EMCY 0xFF00 and fault at this time
  std::uint64_t freeze_at_ns = ~0ull;  ///< feedback stops changing from this time
  std::uint64_t jump_at_ns = ~0ull;    ///< from this time the reported position is jump_rad off (an encoder jump)
  Scalar jump_rad = 0;
};

class VirtualDrive {
 public:
  VirtualDrive() = default;
  explicit VirtualDrive(const VirtualDriveConfig& config) { configure(config); }
  void configure(const VirtualDriveConfig& config);

  /// Power-on (and NMT reset node): every object back to its default, boot-up
  /// message, pre-operational.
  void power_on(std::uint64_t now_ns, can::Bus& bus, Scalar q);
  /// Handle one received frame (anything on the bus; frames for others are ignored).
  /// `q`, `qd`, `tau` are the joint's true state, sampled for TPDOs at SYNC.
  void on_frame(const can::Frame& f, std::uint64_t now_ns, can::Bus& bus, Scalar q, Scalar qd);
  /// Timers: heartbeat production, SYNC/RPDO watchdogs, event-driven TPDOs, the fault
  /// reaction, injected faults. Call once per cycle.
  void update(std::uint64_t now_ns, can::Bus& bus, Scalar q);
  /// Joint torque for the current substep (position loop in CSP, set-point in CST,
  /// hold when quick-stopped or disabled: the holding brake is modelled as a position hold).
  Scalar torque(Scalar q, Scalar qd, std::uint64_t now_ns);

  /// Every object of the dictionary, in index order (sim/drives/loom_virtual_drive.eds).
  static std::span<const ObjectEntry> object_dictionary();

  DriveFaultInjection& faults() { return injection_; }
  /// Change the output torque limit (tests, fault scenarios: a weak joint).
  void set_torque_limit(Scalar limit_Nm) { config_.torque_limit_Nm = limit_Nm; }
  cia402::DriveState state() const { return state_; }
  canopen::NmtState nmt_state() const { return nmt_; }
  std::uint16_t statusword() const;
  /// The error code of the last error (0x603F); 0 after a fault reset.
  std::uint16_t last_emcy() const { return last_emcy_; }
  /// EMCY messages sent (error resets included).
  std::uint32_t emcy_count() const { return emcy_count_; }
  std::uint8_t error_register() const;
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
    std::uint16_t inhibit_100us = 0;  ///< TPDO 0x1800:03 (kept, not applied)
    std::uint16_t event_timer_ms = 0;
    Mapping mapping{};
    // Run time.
    std::uint8_t syncs_since_sent = 0;  ///< TPDO types 1..240
    std::uint64_t last_ns = 0;          ///< TPDO: last sent; RPDO: last received
    bool received = false;              ///< RPDO: deadline monitoring runs from the first one
    std::array<std::uint64_t, 8> last_values{};  ///< TPDO type 0: sent only on change
  };
  void reset_communication();
  void reset_application();
  void handle_sdo(const can::Frame& f, std::uint64_t now_ns, can::Bus& bus, Scalar q, Scalar qd);
  void handle_sync(const can::Frame& f, std::uint64_t now_ns, can::Bus& bus, Scalar q, Scalar qd);
  void handle_rpdo(unsigned n, const can::Frame& f, std::uint64_t now_ns, can::Bus& bus, Scalar q);
  void apply_latched(std::uint64_t now_ns, Scalar q);
  void send_tpdo(Pdo& p, can::Bus& bus, Scalar q, Scalar qd, bool only_on_change);
  void apply_controlword(std::uint16_t cw, std::uint64_t now_ns, Scalar q);
  void raise_fault(std::uint16_t code, std::uint64_t now_ns, can::Bus& bus);
  void communication_error(std::uint16_t code, std::uint64_t now_ns, can::Bus& bus, Scalar q);
  /// Set or clear one of the errors that do not fault the drive (bit 4 of 0x1001).
  void set_comm_error(std::uint16_t code, bool active, can::Bus& bus);
  void send_emcy(std::uint16_t code, can::Bus& bus);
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

  // Communication objects (0x1000-0x1FFF): back to their defaults on reset communication.
  std::array<Pdo, 4> rpdo_{};
  std::array<Pdo, 4> tpdo_{};
  std::uint16_t heartbeat_ms_ = 0;
  std::uint32_t sync_cob_id_ = 0x80;       ///< 0x1005
  std::uint32_t cycle_period_us_ = 0;      ///< 0x1006
  std::uint32_t emcy_cob_id_ = 0;          ///< 0x1014
  std::uint8_t sync_counter_overflow_ = 0;  ///< 0x1019

  // Application objects (0x6000-): only power-on / reset node sets them back.
  std::uint8_t interpolation_value_ = 1;
  std::int8_t interpolation_exponent_ = -3;
  std::int8_t mode_ = 8;
  std::int16_t quick_stop_option_ = 2;          ///< 0x605A
  std::int16_t abort_connection_option_ = 1;    ///< 0x6007
  Scalar following_error_window_rad_ = 0;       ///< 0x6065

  // Set-points: latched from RPDOs, applied at SYNC.
  std::uint16_t controlword_ = 0, latched_controlword_ = 0;
  std::int32_t target_position_ = 0, latched_target_position_ = 0;
  std::int16_t target_torque_ = 0, latched_target_torque_ = 0;
  bool command_latched_ = false;
  // The SYNC counter: the last SYNC's, the latched set-point's (0x2F00; 0: not given).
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

  // Watchdogs, errors and timers.
  std::uint64_t last_sync_ns_ = 0, last_heartbeat_ns_ = 0;
  bool fault_reset_pending_ = false;  ///< a fault reset just took effect: EMCY 0x0000 to send
  bool watchdog_tripped_ = false;   ///< one communication error reaction per enable
  std::uint64_t state_since_ns_ = 0;  ///< entry into fault reaction active / quick stop active
  std::uint16_t last_emcy_ = 0;
  std::uint8_t fault_register_ = 0;   ///< 0x1001 bits of the latched fault
  std::uint16_t comm_errors_ = 0;     ///< active communication errors: bit per kind (see .cpp)
  std::uint32_t emcy_count_ = 0;
  std::uint32_t syncs_ = 0;
  bool fault_injected_ = false;
  bool frozen_ = false;
  Scalar frozen_q_ = 0, frozen_qd_ = 0;
  Scalar last_q_ = 0, last_qd_ = 0;
};

}  // namespace loom::sim::drives
