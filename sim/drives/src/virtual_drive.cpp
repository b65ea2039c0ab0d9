#include "loom/sim/drives/virtual_drive.hpp"

#include <algorithm>
#include <cmath>

#include "loom/platform/canopen/emcy.hpp"
#include "loom/platform/canopen/sdo_sequence.hpp"
#include "loom/platform/canopen/sync.hpp"
#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/cia402/objects.hpp"

namespace loom::sim::drives {
namespace {
namespace sw = cia402::statusword;
namespace ab = canopen::sdo_abort;
using canopen::FrameStatus;

// CiA 301 data type indices (Table 44).
constexpr std::uint16_t i8 = 0x02, i16 = 0x03, i32 = 0x04, u8 = 0x05, u16 = 0x06, u32 = 0x07;
constexpr ObjectAccess ro = ObjectAccess::ro, rw = ObjectAccess::rw, cst = ObjectAccess::constant;

constexpr std::size_t object_count = 143;
constexpr std::array<ObjectEntry, object_count> make_object_dictionary() {
  std::array<ObjectEntry, object_count> t{};
  std::size_t n = 0;
  const auto add = [&](std::uint16_t index, std::uint8_t sub, std::uint16_t type, ObjectAccess access,
                       bool pdo = false) { t[n++] = ObjectEntry{index, sub, type, access, pdo}; };
  add(0x1000, 0, u32, cst);  // device type
  add(0x1001, 0, u8, ro);    // error register
  add(0x1005, 0, u32, rw);   // COB-ID SYNC
  add(0x1006, 0, u32, rw);   // communication cycle period, us
  add(0x1014, 0, u32, rw);   // COB-ID EMCY
  add(0x1017, 0, u16, rw);   // producer heartbeat time, ms
  add(0x1018, 0, u8, cst);   // identity: highest sub-index 4
  for (std::uint8_t s = 1; s <= 4; ++s) add(0x1018, s, u32, ro);
  add(0x1019, 0, u8, rw);  // synchronous counter overflow value
  for (std::uint16_t k = 0; k < 4; ++k) {  // RPDO communication: 0 (=5), COB-ID, type, event timer
    add(static_cast<std::uint16_t>(0x1400 + k), 0, u8, cst);
    add(static_cast<std::uint16_t>(0x1400 + k), 1, u32, rw);
    add(static_cast<std::uint16_t>(0x1400 + k), 2, u8, rw);
    add(static_cast<std::uint16_t>(0x1400 + k), 5, u16, rw);
  }
  for (std::uint16_t k = 0; k < 4; ++k)
    for (std::uint8_t s = 0; s <= 8; ++s) add(static_cast<std::uint16_t>(0x1600 + k), s, s == 0 ? u8 : u32, rw);
  for (std::uint16_t k = 0; k < 4; ++k) {  // TPDO communication: + inhibit time
    add(static_cast<std::uint16_t>(0x1800 + k), 0, u8, cst);
    add(static_cast<std::uint16_t>(0x1800 + k), 1, u32, rw);
    add(static_cast<std::uint16_t>(0x1800 + k), 2, u8, rw);
    add(static_cast<std::uint16_t>(0x1800 + k), 3, u16, rw);
    add(static_cast<std::uint16_t>(0x1800 + k), 5, u16, rw);
  }
  for (std::uint16_t k = 0; k < 4; ++k)
    for (std::uint8_t s = 0; s <= 8; ++s) add(static_cast<std::uint16_t>(0x1A00 + k), s, s == 0 ? u8 : u32, rw);
  // Manufacturer-specific: the counter of the SYNC that is to apply the set-point of the same
  // RPDO (cia402::object::setpoint_sync_counter); mapped into RPDO1, not written by SDO.
  add(0x2F00, 0, u8, rw, true);
  add(0x6007, 0, i16, rw);        // abort connection option code
  add(0x603F, 0, u16, ro, true);  // error code
  add(0x6040, 0, u16, rw, true);  // controlword
  add(0x6041, 0, u16, ro, true);  // statusword
  add(0x605A, 0, i16, rw);        // quick stop option code
  add(0x6060, 0, i8, rw, true);   // modes of operation
  add(0x6061, 0, i8, ro, true);   // modes of operation display
  add(0x6064, 0, i32, ro, true);  // position actual value, counts
  add(0x6065, 0, u32, rw);        // following error window, counts
  add(0x606C, 0, i32, ro, true);  // velocity actual value, counts/s
  add(0x6071, 0, i16, rw, true);  // target torque, 0.1 % of 0x6076
  add(0x6072, 0, u16, rw);        // max torque, 0.1 % of 0x6076
  add(0x6076, 0, u32, ro);        // motor rated torque, mNm
  add(0x6077, 0, i16, ro, true);  // torque actual value, 0.1 % of 0x6076
  add(0x607A, 0, i32, rw, true);  // target position, counts
  add(0x608F, 0, u8, cst);        // position encoder resolution: increments / revolutions
  add(0x608F, 1, u32, ro);
  add(0x608F, 2, u32, ro);
  add(0x60C2, 0, u8, cst);  // interpolation time period: value * 10^exponent s
  add(0x60C2, 1, u8, rw);
  add(0x60C2, 2, i8, rw);
  add(0x6502, 0, u32, ro);  // supported drive modes
  return n == object_count ? t : std::array<ObjectEntry, object_count>{};
}
constexpr std::array<ObjectEntry, object_count> object_table = make_object_dictionary();
static_assert(object_table[object_count - 1].index == 0x6502, "object_count matches the table");

const ObjectEntry* find_object(std::uint16_t index, std::uint8_t sub) {
  for (const ObjectEntry& e : object_table)
    if (e.index == index && e.sub == sub) return &e;
  return nullptr;
}
bool index_exists(std::uint16_t index) {
  for (const ObjectEntry& e : object_table)
    if (e.index == index) return true;
  return false;
}

constexpr std::uint32_t supported_modes = (1u << 7) | (1u << 9);  // CSP (8) and CST (10), CiA 402 0x6502
constexpr std::uint32_t cob_id_frame_bit = 1u << 29;               // 29-bit identifier: not supported
constexpr std::uint32_t sync_generate_bit = 1u << 30;              // 0x1005: this node produces SYNC
/// Stop detected (quick stop options 1-4 leave quick stop active for switch on disabled then).
constexpr Scalar standstill_rad_s = Scalar(0.01);
/// No SYNC for more than this many communication cycle periods (0x1006) is a lost SYNC.
constexpr std::uint32_t sync_watchdog_periods = 3;

bool valid_transmission_type(std::uint32_t t) {
  return t <= 240 || t == 254 || t == 255;
}
bool synchronous(std::uint8_t t) {
  return t <= 240;
}

// Communication errors that do not fault the drive: one bit each in comm_errors_.
std::uint16_t comm_error_bit(std::uint16_t code) {
  switch (code) {
    case emcy_code::pdo_length_short:
      return 1u << 0;
    case emcy_code::pdo_length_exceeded:
      return 1u << 1;
    case emcy_code::sync_length:
      return 1u << 2;
    case emcy_code::rpdo_timeout:
      return 1u << 3;
    case emcy_code::sync_lost:
      return 1u << 4;
    default:
      return 0;
  }
}
/// 0x1001 bits of a fault (bit 0, generic, is added whenever any is set).
std::uint8_t fault_register_bits(std::uint16_t code) {
  if (code == emcy_code::over_torque) return error_register::current;
  if (code == emcy_code::following_error) return error_register::device_profile;
  if (code >= 0x8100 && code < 0x8300) return error_register::communication;  // 0x81xx/0x82xx communication
  if (code == emcy_code::sync_lost) return error_register::communication;
  return error_register::manufacturer;
}

std::uint16_t state_pattern(cia402::DriveState s) {
  using cia402::DriveState;
  switch (s) {
    case DriveState::not_ready_to_switch_on:
      return sw::pattern_not_ready;
    case DriveState::switch_on_disabled:
      return sw::pattern_switch_on_disabled;
    case DriveState::ready_to_switch_on:
      return sw::pattern_ready;
    case DriveState::switched_on:
      return sw::pattern_switched_on;
    case DriveState::operation_enabled:
      return sw::pattern_operation_enabled;
    case DriveState::quick_stop_active:
      return sw::pattern_quick_stop_active;
    case DriveState::fault_reaction_active:
      return sw::pattern_fault_reaction_active;
    case DriveState::fault:
      return sw::pattern_fault;
    case DriveState::unknown:
      return sw::pattern_not_ready;
  }
  return 0;
}

std::int64_t saturate_i32(Scalar v) {
  return static_cast<std::int64_t>(std::clamp(std::round(v), Scalar(-2147483648.0), Scalar(2147483647.0)));
}
/// Where the CSP reference is at `now`: linear from `from` to `to` over one
/// interpolation period, then -- no SYNC came to start the next one (lost or
/// late) -- on at the same velocity, as drives' interpolators extrapolate, for
/// at most `extrapolation_periods`. Stopping the reference instead brakes the
/// joint in one period (the stiff loop) and the next set-point then comes as a double step.
constexpr Scalar extrapolation_periods = 3;
Scalar interpolation_fraction(std::uint64_t start_ns, std::uint64_t now_ns, std::uint64_t period_ns) {
  const Scalar s = now_ns > start_ns ? Scalar(now_ns - start_ns) / Scalar(period_ns) : Scalar(0);
  return std::min(s, 1 + extrapolation_periods);
}

std::int64_t saturate_i16(Scalar v) {
  return static_cast<std::int64_t>(std::clamp(std::round(v), Scalar(-32768.0), Scalar(32767.0)));
}
}  // namespace

std::span<const ObjectEntry> VirtualDrive::object_dictionary() {
  return object_table;
}

void VirtualDrive::configure(const VirtualDriveConfig& config) {
  config_ = config;
  reset_communication();
  reset_application();
}

std::uint64_t VirtualDrive::cycle_ns() const {
  Scalar s = interpolation_value_;
  for (int e = 0; e > interpolation_exponent_; --e) s /= 10;
  for (int e = 0; e < interpolation_exponent_; ++e) s *= 10;
  const auto ns = static_cast<std::uint64_t>(std::llround(s * 1e9));
  return ns > 0 ? ns : 1'000'000;
}

void VirtualDrive::reset_communication() {
  // CiA 301: the communication objects 0x1000-0x1FFF back to their defaults: the
  // cia402 layer's mappings (RPDO1 controlword + target, TPDO1 statusword + position,
  // TPDO2 velocity + torque), synchronous, no event timers, no heartbeat, no cycle period.
  const std::uint8_t node = config_.drive.node_id;
  for (unsigned i = 0; i < 4; ++i) {
    rpdo_[i] = Pdo{};
    tpdo_[i] = Pdo{};
    rpdo_[i].cob_id = canopen::rpdo_cob_id(i + 1, node) | canopen::pdo_cob_id_invalid_bit;
    tpdo_[i].cob_id = canopen::tpdo_cob_id(i + 1, node) | canopen::pdo_cob_id_invalid_bit;
  }
  const auto copy = [](const cia402::CyclicMapping& from, Mapping& to) {
    to = Mapping{};
    to.fd = from.fd;
    // A CyclicMapping's entries fit a Mapping (8 entries, the same bit limits): add() cannot fail.
    for (std::size_t i = 0; i < from.count; ++i) (void)to.add(from.entries[i]);
  };
  // RPDO1 without the set-point SYNC counter 0x2F00, as 0x1019 is 0: a master that wants it maps
  // it (cia402::make_startup_writes does where DriveConfig::sync_counter_overflow is set).
  cia402::DriveConfig plain = config_.drive;
  plain.sync_counter_overflow = 0;
  copy(cia402::command_mapping(plain), rpdo_[0].mapping);
  copy(cia402::feedback_mapping(config_.drive), tpdo_[0].mapping);
  copy(cia402::feedback2_mapping(config_.drive), tpdo_[1].mapping);
  for (unsigned i = 1; i < 4; ++i) {  // the unused PDOs: classic or FD as the first ones
    rpdo_[i].mapping.fd = config_.drive.fd;
    if (i > 1) tpdo_[i].mapping.fd = config_.drive.fd;
  }
  rpdo_[0].cob_id &= ~canopen::pdo_cob_id_invalid_bit;
  tpdo_[0].cob_id &= ~canopen::pdo_cob_id_invalid_bit;
  if (tpdo_[1].mapping.count > 0) tpdo_[1].cob_id &= ~canopen::pdo_cob_id_invalid_bit;
  heartbeat_ms_ = 0;
  sync_cob_id_ = canopen::cob::sync;
  cycle_period_us_ = 0;
  emcy_cob_id_ = canopen::emcy_cob_id(node);
  sync_counter_overflow_ = 0;
  last_sync_counter_ = latched_sync_counter_ = 0;
  comm_errors_ = 0;
}

void VirtualDrive::reset_application() {
  // The application objects (0x6000-): only power-on and NMT reset node set them back.
  mode_ = static_cast<std::int8_t>(config_.drive.mode);
  interpolation_value_ = 1;
  interpolation_exponent_ = -3;
  quick_stop_option_ = 2;        // CiA 402 default: quick stop ramp, then switch on disabled
  abort_connection_option_ = 1;  // CiA 402 default: fault
  following_error_window_rad_ = config_.following_error_window_rad;
  state_ = cia402::DriveState::switch_on_disabled;
  controlword_ = latched_controlword_ = 0;
  target_torque_ = latched_target_torque_ = 0;
  command_latched_ = false;
  watchdog_tripped_ = false;
  following_error_ = false;
  internal_limit_ = false;
  fault_register_ = 0;
  last_emcy_ = 0;
  fault_injected_ = false;
}

void VirtualDrive::power_on(std::uint64_t now_ns, can::Bus& bus, Scalar q) {
  reset_communication();
  reset_application();
  hold_position_ = last_q_ = q;
  target_position_ = latched_target_position_ = static_cast<std::int32_t>(saturate_i32(q * counts_per_rad()));
  nmt_ = canopen::NmtState::pre_operational;
  last_sync_ns_ = last_heartbeat_ns_ = now_ns;
  bus.send(canopen::encode_heartbeat(config_.drive.node_id, canopen::NmtState::boot_up));
}

std::uint8_t VirtualDrive::error_register() const {
  std::uint8_t r = fault_register_;
  if (comm_errors_ != 0) r |= error_register::communication;
  if (r != 0) r |= error_register::generic;
  return r;
}

std::uint16_t VirtualDrive::statusword() const {
  using cia402::DriveState;
  std::uint16_t s = state_pattern(state_);
  if (state_ == DriveState::operation_enabled || state_ == DriveState::switched_on ||
      state_ == DriveState::ready_to_switch_on || state_ == DriveState::quick_stop_active ||
      state_ == DriveState::fault_reaction_active)
    s |= sw::voltage_enabled;
  s |= sw::remote;
  if (comm_errors_ != 0) s |= sw::warning;
  // CSP / CST: bit 12 "drive follows the command value"; bit 10 is reserved in both modes.
  if (state_ == DriveState::operation_enabled) s |= sw::following_command;
  if (internal_limit_) s |= sw::internal_limit_active;
  if (following_error_ && mode_ == 8) s |= std::uint16_t{1u << 13};  // CSP bit 13: following error
  return s;
}

void VirtualDrive::on_frame(const can::Frame& f, std::uint64_t now_ns, can::Bus& bus, Scalar q, Scalar qd) {
  if (canopen::check_basic(f, true) != FrameStatus::ok) return;
  const std::uint8_t node = config_.drive.node_id;
  if (f.id == canopen::cob::nmt) {
    canopen::NmtRequest req;
    if (canopen::decode_nmt(f, req) != FrameStatus::ok || !req.addresses(node)) return;
    switch (req.command) {
      case canopen::NmtCommand::start_remote_node:
        nmt_ = canopen::NmtState::operational;
        for (Pdo& p : tpdo_) p.syncs_since_sent = 0;
        break;
      case canopen::NmtCommand::stop_remote_node:
        nmt_ = canopen::NmtState::stopped;
        break;
      case canopen::NmtCommand::enter_pre_operational:
        nmt_ = canopen::NmtState::pre_operational;
        break;
      case canopen::NmtCommand::reset_node:
        power_on(now_ns, bus, q);
        break;
      case canopen::NmtCommand::reset_communication:
        // The communication objects only: the drive's state, mode of operation and the other
        // application objects stay (CiA 301 7.3.2.2.1); a drive that was enabled sees no more
        // PDOs until it is started again, which its RPDO deadline monitoring (0x1400:05) answers.
        reset_communication();
        nmt_ = canopen::NmtState::pre_operational;
        last_sync_ns_ = last_heartbeat_ns_ = now_ns;
        command_latched_ = false;
        bus.send(canopen::encode_heartbeat(node, canopen::NmtState::boot_up));
        break;
    }
    return;
  }
  if (nmt_ == canopen::NmtState::stopped || nmt_ == canopen::NmtState::boot_up) return;  // NMT only
  if (f.id == (sync_cob_id_ & 0x7FF)) {
    handle_sync(f, now_ns, bus, q, qd);
    return;
  }
  if (f.id == canopen::sdo_request_cob_id(node)) {
    handle_sdo(f, now_ns, bus, q, qd);
    return;
  }
  if (nmt_ != canopen::NmtState::operational) return;
  for (unsigned i = 0; i < 4; ++i)
    if ((rpdo_[i].cob_id & canopen::pdo_cob_id_invalid_bit) == 0 && f.id == (rpdo_[i].cob_id & 0x7FF)) {
      handle_rpdo(i, f, now_ns, bus, q);
      return;
    }
}

void VirtualDrive::handle_rpdo(unsigned n, const can::Frame& f, std::uint64_t now_ns, can::Bus& bus, Scalar q) {
  Pdo& p = rpdo_[n];
  if (p.mapping.count == 0) return;
  const std::uint8_t expected = p.mapping.frame_length();
  if (f.len < expected) {
    // CiA 301 7.2.2.2: fewer bytes than mapped -- not processed, EMCY 0x8210.
    set_comm_error(emcy_code::pdo_length_short, true, bus);
    return;
  }
  can::Frame used = f;
  used.len = expected;  // more bytes than mapped: the mapped ones are used, EMCY 0x8220
  std::array<std::uint64_t, 8> values{};
  if (canopen::decode_pdo(used, p.cob_id & 0x7FF, p.mapping, std::span<std::uint64_t>(values)) !=
      FrameStatus::ok)
    return;
  set_comm_error(emcy_code::pdo_length_short, false, bus);
  set_comm_error(emcy_code::pdo_length_exceeded, f.len > expected, bus);
  // The SYNC counter the set-point is for, if mapped (0: not given).
  const std::size_t counter_at =
      p.mapping.find(cia402::object::setpoint_sync_counter.index, cia402::object::setpoint_sync_counter.sub);
  const std::uint8_t counter = counter_at < p.mapping.count ? static_cast<std::uint8_t>(values[counter_at]) : 0;
  const cia402::SetpointOrder order = cia402::order_of_setpoint(counter, last_sync_counter_, sync_counter_overflow_);
  // Overtaken: a newer set-point is latched already (an identical repeat is no news, not stale).
  const bool overtaken = command_latched_ && latched_sync_counter_ != 0 && counter != latched_sync_counter_ &&
                         cia402::order_of_setpoint(counter, latched_sync_counter_, sync_counter_overflow_) ==
                             cia402::SetpointOrder::stale;
  if (order == cia402::SetpointOrder::stale || overtaken) {
    ++stale_setpoints_;  // late or out of order: bridged as a lost set-point (no deadline credit)
    return;
  }
  set_comm_error(emcy_code::rpdo_timeout, false, bus);
  for (std::size_t i = 0; i < p.mapping.count; ++i)
    write_mapped(canopen::pdo_entry_index(p.mapping.entries[i]), canopen::pdo_entry_sub(p.mapping.entries[i]),
                 values[i]);
  latched_sync_counter_ = counter;
  command_latched_ = true;
  p.received = true;
  p.last_ns = now_ns;
  if (!synchronous(p.transmission)) {  // 254/255: takes effect at once
    apply_latched(now_ns, q);
    if (fault_reset_pending_) send_emcy(emcy_code::error_reset, bus);
    fault_reset_pending_ = false;
  }
}

bool VirtualDrive::write_mapped(std::uint16_t index, std::uint8_t sub, std::uint64_t raw) {
  if (sub != 0) return false;
  switch (index) {
    case 0x6040:
      latched_controlword_ = static_cast<std::uint16_t>(raw);
      return true;
    case 0x607A:
      latched_target_position_ = static_cast<std::int32_t>(canopen::pdo_sign_extend(raw, 32));
      return true;
    case 0x6071:
      latched_target_torque_ = static_cast<std::int16_t>(canopen::pdo_sign_extend(raw, 16));
      return true;
    case 0x6060: {
      const auto m = static_cast<std::int8_t>(raw);
      if (m == 8 || m == 10) mode_ = m;  // anything else is not a mode this drive has: ignored
      return true;
    }
    case cia402::object::setpoint_sync_counter.index:
      return true;  // (read in handle_rpdo: it decides whether the set-point is taken at all)
    default:
      return false;
  }
}

void VirtualDrive::apply_controlword(std::uint16_t cw, std::uint64_t now_ns, Scalar q) {
  using cia402::DriveState;
  const cia402::Command cmd = cia402::decode_command(controlword_, cw);
  controlword_ = cw;
  const DriveState before = state_;
  if (state_ == DriveState::fault && cmd == cia402::Command::fault_reset) {
    fault_injected_ = false;
    watchdog_tripped_ = false;
    following_error_ = false;
    fault_register_ = 0;
    last_emcy_ = 0;  // 0x603F; the EMCY 0x0000 goes out from the caller, which has the bus
  }
  // Quick stop active -> operation enabled (16) only where the option code keeps the drive there.
  if (!(state_ == DriveState::quick_stop_active && cmd == cia402::Command::enable_operation &&
        (quick_stop_option_ < 5 || quick_stop_option_ > 8)))
    state_ = cia402::next_state(state_, cmd);
  if (state_ == DriveState::quick_stop_active && before != state_) {
    hold_position_ = q;
    state_since_ns_ = now_ns;
    if (quick_stop_option_ == 0) state_ = DriveState::switch_on_disabled;  // disable drive function
  }
  if (state_ == DriveState::operation_enabled && before != state_) {
    // Enabling: the reference starts where the joint is (no jump), the watchdogs afresh.
    reference_from_ = reference_to_ = q;
    reference_velocity_ = 0;
    reference_start_ns_ = now_ns;
    saturated_since_ns_ = ~0ull;
    integral_Nm_ = 0;
    watchdog_tripped_ = false;
    last_sync_ns_ = now_ns;
    for (Pdo& p : rpdo_) p.last_ns = now_ns;
  }
  if (state_ != DriveState::operation_enabled && before == DriveState::operation_enabled)
    hold_position_ = q;
}

void VirtualDrive::apply_latched(std::uint64_t now_ns, Scalar q) {
  const bool was_fault = state_ == cia402::DriveState::fault;
  apply_controlword(latched_controlword_, now_ns, q);
  fault_reset_pending_ = was_fault && state_ != cia402::DriveState::fault;
  command_latched_ = false;
  target_torque_ = latched_target_torque_;
  if (state_ == cia402::DriveState::operation_enabled && latched_target_position_ != target_position_) {
    // CSP: a new target each period, interpolated linearly; velocity clamped (internal limit).
    const Scalar period = Scalar(cycle_ns()) * Scalar(1e-9);
    const Scalar target = Scalar(latched_target_position_) / counts_per_rad();
    const Scalar max_step = config_.velocity_limit_rad_s * period;
    // From where the reference is now (reference_to_ unless a SYNC was late or lost).
    const Scalar from = reference_from_ + interpolation_fraction(reference_start_ns_, now_ns, cycle_ns()) *
                                              (reference_to_ - reference_from_);
    Scalar step = target - from;
    internal_limit_ = std::abs(step) > max_step;
    step = std::clamp(step, -max_step, max_step);
    reference_from_ = from;
    reference_to_ = from + step;
    reference_velocity_ = step / period;
    reference_start_ns_ = now_ns;
  } else if (state_ == cia402::DriveState::operation_enabled) {
    reference_from_ = reference_to_;
    reference_velocity_ = 0;
    internal_limit_ = false;
  }
  target_position_ = latched_target_position_;
}

void VirtualDrive::handle_sync(const can::Frame& f, std::uint64_t now_ns, can::Bus& bus, Scalar q, Scalar qd) {
  // CiA 301 7.2.5: a SYNC without data when 0x1019 is 0, with the counter byte otherwise.
  const bool length_ok = sync_counter_overflow_ == 0 ? f.len == 0 : f.len == 1;
  set_comm_error(emcy_code::sync_length, !length_ok, bus);
  ++syncs_;
  last_sync_ns_ = now_ns;
  set_comm_error(emcy_code::sync_lost, false, bus);
  // The SYNC's counter byte (0: a SYNC without counter). Taken also where 0x1019 was left 0 (then
  // the length error above is signalled): the set-point just gone is still known to be stale.
  const std::uint8_t counter = f.len == 1 ? f.data[0] : 0;
  if (counter != 0 && command_latched_ && latched_sync_counter_ != 0 && latched_sync_counter_ != counter) {
    // A set-point carrying another SYNC's counter: kept for a SYNC still to come (this one came
    // late, after the set-point of the next), dropped for one that went (bridged as lost).
    if (cia402::order_of_setpoint(latched_sync_counter_, counter, sync_counter_overflow_) ==
        cia402::SetpointOrder::stale) {
      command_latched_ = false;
      ++stale_setpoints_;
    }
  }
  // The last SYNC's counter moves on only forwards (a late SYNC does not move it back).
  if (counter != 0 &&
      (last_sync_counter_ == 0 || cia402::order_of_setpoint(counter, last_sync_counter_, sync_counter_overflow_) ==
                                      cia402::SetpointOrder::upcoming))
    last_sync_counter_ = counter;
  const bool for_later =
      command_latched_ && counter != 0 && latched_sync_counter_ != 0 && latched_sync_counter_ != counter;
  if (nmt_ != canopen::NmtState::operational) return;
  if (!frozen_ && now_ns >= injection_.freeze_at_ns) {  // the encoder value stops changing from here
    frozen_ = true;
    frozen_q_ = q;
    frozen_qd_ = qd;
  }
  // Only what the drive reports freezes; its own loop, hold and quick stop keep
  // the true position (holding at the frozen value would drag the joint back).
  const Scalar jump = now_ns >= injection_.jump_at_ns ? injection_.jump_rad : Scalar(0);
  const Scalar reported_q = (frozen_ ? frozen_q_ : q) + jump;
  const Scalar reported_qd = frozen_ ? frozen_qd_ : qd;
  // 1. Synchronous RPDO data takes effect now (unless it is for a later SYNC).
  if (command_latched_ && !for_later) {
    apply_latched(now_ns, q);
    if (fault_reset_pending_) send_emcy(emcy_code::error_reset, bus);
    fault_reset_pending_ = false;
  } else if (state_ == cia402::DriveState::operation_enabled && mode_ == 8 && reference_velocity_ != 0) {
    // A SYNC without a set-point for it (its RPDO was lost, is late, was dropped as stale, or
    // only the next SYNC's has come): go on at
    // the last reference velocity for this period, as CSP drives extrapolate a
    // missing set-point. Holding instead would make the next set-point a double
    // step, followed at up to the velocity limit plus the loop's overshoot.
    // The RPDO deadline (0x1400:05) ends this after its time.
    const Scalar period = Scalar(cycle_ns()) * Scalar(1e-9);
    reference_from_ = reference_from_ + interpolation_fraction(reference_start_ns_, now_ns, cycle_ns()) *
                                            (reference_to_ - reference_from_);
    reference_to_ = reference_from_ + reference_velocity_ * period;
    reference_start_ns_ = now_ns;
  }
  // 2. Feedback sampled at SYNC, sent in the synchronous TPDOs.
  for (Pdo& p : tpdo_) {
    if ((p.cob_id & canopen::pdo_cob_id_invalid_bit) != 0 || p.mapping.count == 0 || !synchronous(p.transmission))
      continue;
    if (p.transmission == 0) {  // acyclic synchronous: at the SYNC, when the data changed
      send_tpdo(p, bus, reported_q, reported_qd, true);
      continue;
    }
    if (++p.syncs_since_sent < p.transmission) continue;
    p.syncs_since_sent = 0;
    send_tpdo(p, bus, reported_q, reported_qd, false);
  }
}

void VirtualDrive::send_tpdo(Pdo& p, can::Bus& bus, Scalar q, Scalar qd, bool only_on_change) {
  std::array<std::uint64_t, 8> values{};
  for (std::size_t i = 0; i < p.mapping.count; ++i) {
    std::uint64_t v = 0;
    std::uint8_t size = 0;
    std::uint32_t abort = 0;
    read_object(canopen::pdo_entry_index(p.mapping.entries[i]), canopen::pdo_entry_sub(p.mapping.entries[i]), q,
                qd, v, size, abort);
    values[i] = v;
  }
  if (only_on_change && values == p.last_values) return;
  p.last_values = values;
  can::Frame out;
  if (canopen::encode_pdo(p.cob_id & 0x7FF, p.mapping, std::span<const std::uint64_t>(values.data(), p.mapping.count),
                          out) == FrameStatus::ok) {
    out.brs = out.fd;  // FD PDOs use the data-phase bit rate, as the bus plan assumes
    bus.send(out);
  }
}

bool VirtualDrive::read_object(std::uint16_t index, std::uint8_t sub, Scalar q, Scalar qd,
                               std::uint64_t& value, std::uint8_t& size, std::uint32_t& abort) const {
  abort = 0;
  const ObjectEntry* e = find_object(index, sub);
  if (e == nullptr) {
    abort = index_exists(index) ? ab::sub_index_does_not_exist : ab::object_does_not_exist;
    return false;
  }
  const auto ok = [&](std::uint64_t v) {
    size = e->size();
    value = size >= 8 ? v : (v & ((std::uint64_t{1} << (8 * size)) - 1));
    return true;
  };
  if (index >= 0x1400 && index <= 0x1403) {
    const Pdo& p = rpdo_[index - 0x1400];
    return ok(sub == 0 ? 5 : sub == 1 ? p.cob_id : sub == 2 ? p.transmission : p.event_timer_ms);
  }
  if (index >= 0x1800 && index <= 0x1803) {
    const Pdo& p = tpdo_[index - 0x1800];
    return ok(sub == 0 ? 5 : sub == 1 ? p.cob_id : sub == 2 ? p.transmission : sub == 3 ? p.inhibit_100us
                                                                                          : p.event_timer_ms);
  }
  if ((index >= 0x1600 && index <= 0x1603) || (index >= 0x1A00 && index <= 0x1A03)) {
    const Pdo& p = index < 0x1A00 ? rpdo_[index - 0x1600] : tpdo_[index - 0x1A00];
    return ok(sub == 0 ? p.mapping.count : p.mapping.entries[sub - 1]);
  }
  const std::uint8_t node = config_.drive.node_id;
  switch (index) {
    case 0x1000:
      return ok(virtual_drive_device_type);
    case 0x1001:
      return ok(error_register());
    case 0x1005:
      return ok(sync_cob_id_);
    case 0x1006:
      return ok(cycle_period_us_);
    case 0x1014:
      return ok(emcy_cob_id_);
    case 0x1017:
      return ok(heartbeat_ms_);
    case 0x1018:
      switch (sub) {
        case 0:
          return ok(4);
        case 1:
          return ok(virtual_drive_vendor_id);
        case 2:
          return ok(virtual_drive_product_code);
        case 3:
          return ok(virtual_drive_revision);
        default:
          return ok(config_.serial_number != 0 ? config_.serial_number : node);
      }
    case 0x1019:
      return ok(sync_counter_overflow_);
    case cia402::object::setpoint_sync_counter.index:
      return ok(latched_sync_counter_);
    case 0x6007:
      return ok(static_cast<std::uint16_t>(abort_connection_option_));
    case 0x603F:
      return ok(last_emcy_);
    case 0x6040:
      return ok(controlword_);
    case 0x6041:
      return ok(statusword());
    case 0x605A:
      return ok(static_cast<std::uint16_t>(quick_stop_option_));
    case 0x6060:
    case 0x6061:
      return ok(static_cast<std::uint8_t>(mode_));
    case 0x6064:
      return ok(static_cast<std::uint64_t>(saturate_i32(q * counts_per_rad())));
    case 0x6065:
      return ok(static_cast<std::uint64_t>(saturate_i32(following_error_window_rad_ * counts_per_rad())));
    case 0x606C:
      return ok(static_cast<std::uint64_t>(saturate_i32(qd * counts_per_rad())));
    case 0x6071:
      return ok(static_cast<std::uint16_t>(target_torque_));
    case 0x6072:
      return ok(static_cast<std::uint64_t>(saturate_i16(1000 * config_.torque_limit_Nm / config_.drive.rated_torque_Nm)));
    case 0x6076:
      return ok(static_cast<std::uint64_t>(std::llround(config_.drive.rated_torque_Nm * 1000)));
    case 0x6077:
      return ok(static_cast<std::uint64_t>(saturate_i16(1000 * last_torque_ / config_.drive.rated_torque_Nm)));
    case 0x607A:
      return ok(static_cast<std::uint32_t>(target_position_));
    case 0x608F:  // increments per revolution of the joint
      return ok(sub == 0 ? 2 : sub == 1 ? static_cast<std::uint64_t>(std::llround(counts_per_rad() * Scalar(6.283185307179586))) : 1);
    case 0x60C2:
      return ok(sub == 0 ? 2 : sub == 1 ? interpolation_value_ : static_cast<std::uint8_t>(interpolation_exponent_));
    case 0x6502:
      return ok(supported_modes);
    default:
      abort = ab::object_does_not_exist;
      return false;
  }
}

std::uint32_t VirtualDrive::write_object(std::uint16_t index, std::uint8_t sub, std::uint32_t value) {
  constexpr std::uint32_t invalid = canopen::pdo_cob_id_invalid_bit;
  const bool pdo_comm = (index >= 0x1400 && index <= 0x1403) || (index >= 0x1800 && index <= 0x1803);
  if (pdo_comm) {
    const bool receive = index < 0x1800;
    Pdo& p = receive ? rpdo_[index - 0x1400] : tpdo_[index - 0x1800];
    switch (sub) {
      case 1: {
        // CiA 301 7.5.2.35: no 29-bit identifiers here; the CAN-ID may not change while the PDO is valid.
        if ((value & cob_id_frame_bit) != 0) return ab::invalid_value;
        const bool was_valid = (p.cob_id & invalid) == 0, valid = (value & invalid) == 0;
        if (was_valid && valid && (value & 0x7FF) != (p.cob_id & 0x7FF)) return ab::invalid_value;
        p.cob_id = value;
        if (valid && !was_valid) {
          p.received = false;
          p.syncs_since_sent = 0;
        }
        return 0;
      }
      case 2:
        if (!valid_transmission_type(value)) return ab::invalid_value;
        p.transmission = static_cast<std::uint8_t>(value);
        return 0;
      case 3:
        p.inhibit_100us = static_cast<std::uint16_t>(value);
        return 0;
      case 5:
        p.event_timer_ms = static_cast<std::uint16_t>(value);
        return 0;
      default:
        return ab::write_of_read_only;
    }
  }
  const bool pdo_map = (index >= 0x1600 && index <= 0x1603) || (index >= 0x1A00 && index <= 0x1A03);
  if (pdo_map) {
    const bool receive = index < 0x1A00;
    Pdo& p = receive ? rpdo_[index - 0x1600] : tpdo_[index - 0x1A00];
    // CiA 301 7.4.8.8: the mapping may only change while the PDO is invalid (bit 31).
    if ((p.cob_id & invalid) == 0) return ab::unsupported_access;
    if (sub == 0) {
      if (value > 8) return ab::value_too_high;
      unsigned bits = 0;
      for (std::uint32_t i = 0; i < value; ++i) bits += canopen::pdo_entry_bits(p.mapping.entries[i]);
      if (bits > p.mapping.max_bits()) return ab::pdo_length_exceeded;
      p.mapping.count = value;  // entries 1..value were staged before (CiA 301 mapping procedure)
      return 0;
    }
    if (p.mapping.count != 0) return ab::unsupported_access;  // count must be 0 while editing
    // The mapped object must exist, be mappable in this direction, and be mapped whole.
    const ObjectEntry* mapped = find_object(canopen::pdo_entry_index(value), canopen::pdo_entry_sub(value));
    if (mapped == nullptr || !mapped->pdo_mappable || (receive && mapped->access != ObjectAccess::rw) ||
        canopen::pdo_entry_bits(value) != 8 * mapped->size())
      return ab::object_cannot_be_mapped;
    // Entries are staged directly in the table; sub 0 then publishes how many are valid.
    p.mapping.entries[sub - 1] = value;
    return 0;
  }
  switch (index) {
    case 0x1005:  // a SYNC consumer only: bit 30 (generate) and 29-bit identifiers are refused
      if ((value & (sync_generate_bit | cob_id_frame_bit)) != 0 || (value & 0x1FFFF800u) != 0)
        return ab::invalid_value;
      sync_cob_id_ = value;
      return 0;
    case 0x1006:
      cycle_period_us_ = value;
      return 0;
    case 0x1014: {
      if ((value & cob_id_frame_bit) != 0) return ab::invalid_value;
      const bool was_valid = (emcy_cob_id_ & invalid) == 0, valid = (value & invalid) == 0;
      if (was_valid && valid && (value & 0x7FF) != (emcy_cob_id_ & 0x7FF)) return ab::invalid_value;
      emcy_cob_id_ = value;
      return 0;
    }
    case 0x1017:
      heartbeat_ms_ = static_cast<std::uint16_t>(value);
      return 0;
    case 0x1019:
      // CiA 301 7.5.2.22: changed only while the cycle period 0x1006 is 0; 1 and 241..255 reserved.
      if (cycle_period_us_ != 0) return ab::cannot_store_device_state;
      if (value == 1 || value > canopen::sync_counter_overflow_max) return ab::invalid_value;
      sync_counter_overflow_ = static_cast<std::uint8_t>(value);
      return 0;
    case cia402::object::setpoint_sync_counter.index:
      return ab::unsupported_access;  // only meaningful beside a set-point, in an RPDO
    case 0x6007: {
      const auto v = static_cast<std::int16_t>(value);
      if (v < 0 || v > 3) return ab::invalid_value;
      abort_connection_option_ = v;
      return 0;
    }
    case 0x6040:
      controlword_ = static_cast<std::uint16_t>(value);
      return 0;
    case 0x605A: {
      const auto v = static_cast<std::int16_t>(value);
      if (v < 0 || v > 8) return ab::invalid_value;
      quick_stop_option_ = v;
      return 0;
    }
    case 0x6060: {
      const auto m = static_cast<std::int8_t>(value);
      if (m != 8 && m != 10) return ab::invalid_value;  // CSP and CST only (0x6502)
      mode_ = m;
      return 0;
    }
    case 0x6065:
      following_error_window_rad_ = Scalar(value) / counts_per_rad();
      return 0;
    case 0x6071:
      target_torque_ = static_cast<std::int16_t>(value);
      return 0;
    case 0x6072:
      config_.torque_limit_Nm = Scalar(value) * config_.drive.rated_torque_Nm / 1000;
      return 0;
    case 0x607A:
      target_position_ = static_cast<std::int32_t>(value);
      return 0;
    case 0x60C2:
      if (sub == 1) {
        interpolation_value_ = static_cast<std::uint8_t>(value);
        return 0;
      }
      interpolation_exponent_ = static_cast<std::int8_t>(value);
      return 0;
    default:
      return ab::write_of_read_only;
  }
}

void VirtualDrive::handle_sdo(const can::Frame& f, std::uint64_t, can::Bus& bus, Scalar q, Scalar qd) {
  const std::uint8_t node = config_.drive.node_id;
  canopen::SdoRequest req;
  const FrameStatus s = canopen::decode_sdo_request(f, node, req);
  if (s != FrameStatus::ok) {
    if (s == FrameStatus::unsupported || s == FrameStatus::unknown_command)
      bus.send(canopen::encode_sdo_abort(node, {static_cast<std::uint16_t>(f.data[1] | f.data[2] << 8), f.data[3]},
                                         ab::command_specifier_invalid, canopen::SdoDirection::server_to_client));
    return;
  }
  if (req.kind == canopen::SdoRequestKind::abort) return;
  const auto abort = [&](std::uint32_t code) {
    bus.send(canopen::encode_sdo_abort(node, req.address, code, canopen::SdoDirection::server_to_client));
  };
  if (req.kind == canopen::SdoRequestKind::upload) {
    std::uint64_t v = 0;
    std::uint8_t size = 0;
    std::uint32_t code = 0;
    if (read_object(req.address.index, req.address.sub, q, qd, v, size, code))
      bus.send(canopen::encode_sdo_upload_response(node, req.address, static_cast<std::uint32_t>(v), size));
    else
      abort(code);
    return;
  }
  const ObjectEntry* e = find_object(req.address.index, req.address.sub);
  if (e == nullptr) {
    abort(index_exists(req.address.index) ? ab::sub_index_does_not_exist : ab::object_does_not_exist);
    return;
  }
  if (e->access != ObjectAccess::rw) {
    abort(ab::write_of_read_only);
    return;
  }
  // CiA 301 Table 22: the data must have the object's length. Without a size indication
  // (0x22) the four data bytes are the value, so they must fit the object.
  const std::uint8_t size = e->size();
  if (req.size == 0 && size < 4 && (req.value >> (8 * size)) != 0) {
    abort(ab::length_mismatch);
    return;
  }
  if (req.size != 0 && req.size != size) {
    abort(req.size > size ? ab::length_too_high : ab::length_too_low);
    return;
  }
  const std::uint32_t code = write_object(req.address.index, req.address.sub, req.value);
  if (code == 0)
    bus.send(canopen::encode_sdo_download_response(node, req.address));
  else
    abort(code);
}

void VirtualDrive::send_emcy(std::uint16_t code, can::Bus& bus) {
  if (code != emcy_code::error_reset) last_emcy_ = code;
  // CiA 301 7.3.2.2: only NMT and heartbeat while stopped; 0x1014 bit 31: no EMCY at all.
  if (nmt_ == canopen::NmtState::stopped || nmt_ == canopen::NmtState::boot_up ||
      (emcy_cob_id_ & canopen::pdo_cob_id_invalid_bit) != 0)
    return;
  canopen::EmcyMessage m;
  m.node = config_.drive.node_id;
  m.error_code = code;
  m.error_register = error_register();
  can::Frame f = canopen::encode_emcy(m);
  f.id = emcy_cob_id_ & 0x7FF;
  bus.send(f);
  ++emcy_count_;
}

void VirtualDrive::set_comm_error(std::uint16_t code, bool active, can::Bus& bus) {
  const std::uint16_t bit = comm_error_bit(code);
  if (active == ((comm_errors_ & bit) != 0)) return;
  if (active) {
    comm_errors_ |= bit;
    send_emcy(code, bus);
  } else {
    comm_errors_ &= static_cast<std::uint16_t>(~bit);
    send_emcy(emcy_code::error_reset, bus);  // with what remains in the error register
  }
}

void VirtualDrive::raise_fault(std::uint16_t code, std::uint64_t now_ns, can::Bus& bus) {
  using cia402::DriveState;
  if (state_ == DriveState::fault || state_ == DriveState::fault_reaction_active) return;
  if (state_ == DriveState::operation_enabled || state_ == DriveState::quick_stop_active) hold_position_ = last_q_;
  // CiA 402: the fault reaction (here: hold the joint) runs in "fault reaction active", then "fault".
  state_ = DriveState::fault_reaction_active;
  state_since_ns_ = now_ns;
  fault_register_ = fault_register_bits(code);
  send_emcy(code, bus);
}

void VirtualDrive::communication_error(std::uint16_t code, std::uint64_t now_ns, can::Bus& bus, Scalar q) {
  using cia402::DriveState;
  watchdog_tripped_ = true;
  switch (abort_connection_option_) {  // 0x6007
    case 1:
      raise_fault(code, now_ns, bus);
      return;
    case 2:
      set_comm_error(code, true, bus);
      hold_position_ = q;
      state_ = DriveState::switch_on_disabled;
      return;
    case 3:
      set_comm_error(code, true, bus);
      if (state_ == DriveState::operation_enabled) {
        hold_position_ = q;
        state_ = DriveState::quick_stop_active;
        state_since_ns_ = now_ns;
      }
      return;
    default:
      set_comm_error(code, true, bus);
      return;
  }
}

void VirtualDrive::update(std::uint64_t now_ns, can::Bus& bus, Scalar q) {
  using cia402::DriveState;
  last_q_ = q;
  if (nmt_ == canopen::NmtState::boot_up) return;
  if (heartbeat_ms_ > 0 && now_ns - last_heartbeat_ns_ >= std::uint64_t{heartbeat_ms_} * 1'000'000) {
    last_heartbeat_ns_ = now_ns;
    bus.send(canopen::encode_heartbeat(config_.drive.node_id, nmt_));
  }
  if (nmt_ == canopen::NmtState::operational)  // event-driven TPDOs (types 254/255) on their event timer
    for (Pdo& p : tpdo_)
      if ((p.cob_id & canopen::pdo_cob_id_invalid_bit) == 0 && p.mapping.count > 0 && !synchronous(p.transmission) &&
          p.event_timer_ms > 0 && now_ns - p.last_ns >= std::uint64_t{p.event_timer_ms} * 1'000'000) {
        p.last_ns = now_ns;
        send_tpdo(p, bus, frozen_ ? frozen_q_ : q, frozen_ ? frozen_qd_ : last_qd_, false);
      }
  if (!fault_injected_ && now_ns >= injection_.fault_at_ns) {
    fault_injected_ = true;
    injection_.fault_at_ns = ~0ull;
    raise_fault(emcy_code::injected, now_ns, bus);
  }
  if (state_ == DriveState::fault_reaction_active && now_ns - state_since_ns_ >= cycle_ns()) state_ = DriveState::fault;
  if (state_ == DriveState::quick_stop_active && quick_stop_option_ >= 1 && quick_stop_option_ <= 4 &&
      now_ns - state_since_ns_ >= cycle_ns() && std::abs(last_qd_) < standstill_rad_s)
    state_ = DriveState::switch_on_disabled;  // stopped: options 1-4 leave quick stop active
  const bool active = state_ == DriveState::operation_enabled || state_ == DriveState::quick_stop_active;
  if (!active) return;
  if (!watchdog_tripped_) {
    std::uint16_t code = 0;
    if (cycle_period_us_ != 0 &&
        now_ns - last_sync_ns_ > std::uint64_t{sync_watchdog_periods} * cycle_period_us_ * 1000)
      code = emcy_code::sync_lost;
    for (const Pdo& p : rpdo_)
      if (code == 0 && (p.cob_id & canopen::pdo_cob_id_invalid_bit) == 0 && p.received && p.event_timer_ms > 0 &&
          now_ns - p.last_ns > std::uint64_t{p.event_timer_ms} * 1'000'000)
        code = emcy_code::rpdo_timeout;
    if (code != 0) communication_error(code, now_ns, bus, q);
  }
  if (state_ == DriveState::operation_enabled && mode_ == 8) {
    const Scalar error = reference_to_ - q;
    following_error_ = std::abs(error) > following_error_window_rad_;
    if (following_error_) raise_fault(emcy_code::following_error, now_ns, bus);
  }
  if (state_ == DriveState::operation_enabled && saturated_since_ns_ != ~0ull &&
      now_ns - saturated_since_ns_ > config_.over_torque_time_ns)
    raise_fault(emcy_code::over_torque, now_ns, bus);
}

Scalar VirtualDrive::torque(Scalar q, Scalar qd, std::uint64_t now_ns) {
  last_qd_ = qd;
  const Scalar limit = config_.torque_limit_Nm;
  Scalar tau = 0;
  bool may_saturate = false;
  if (state_ == cia402::DriveState::operation_enabled && mode_ == 10) {
    tau = Scalar(target_torque_) * config_.drive.rated_torque_Nm / 1000;  // CST: 0.1 % of rated
  } else if (state_ == cia402::DriveState::operation_enabled) {
    // CSP: the interpolated reference (extrapolated past a lost SYNC) and its velocity as feed-forward.
    const Scalar s = interpolation_fraction(reference_start_ns_, now_ns, cycle_ns());
    const Scalar ref = reference_from_ + s * (reference_to_ - reference_from_);
    const Scalar ref_velocity = s < 1 + extrapolation_periods ? reference_velocity_ : 0;
    const Scalar dt = Scalar(now_ns - last_torque_ns_) * Scalar(1e-9);
    if (dt > 0 && dt < Scalar(0.01)) integral_Nm_ += config_.ki_Nm_per_rad_s * (ref - q) * dt;
    integral_Nm_ = std::clamp(integral_Nm_, -limit, limit);  // anti-windup
    tau = config_.kp_Nm_per_rad * (ref - q) + config_.kd_Nms_per_rad * (ref_velocity - qd) + integral_Nm_;
    may_saturate = true;
  } else {
    // Disabled, quick stop, fault reaction or fault: the holding brake / quick-stop hold, modelled as a stiff hold.
    tau = config_.kp_Nm_per_rad * (hold_position_ - q) - config_.kd_Nms_per_rad * qd;
  }
  const Scalar clamped = std::clamp(tau, -limit, limit);
  if (may_saturate && clamped != tau) {
    if (saturated_since_ns_ == ~0ull) saturated_since_ns_ = now_ns;
  } else if (may_saturate) {
    saturated_since_ns_ = ~0ull;
  }
  last_torque_ = clamped;
  last_torque_ns_ = now_ns;
  return clamped;
}

}  // namespace loom::sim::drives
