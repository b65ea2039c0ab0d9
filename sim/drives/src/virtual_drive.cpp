#include "loom/sim/drives/virtual_drive.hpp"

#include <algorithm>
#include <cmath>

#include "loom/platform/canopen/emcy.hpp"
#include "loom/platform/canopen/sdo_sequence.hpp"
#include "loom/platform/canopen/sync.hpp"
#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/cia402/objects.hpp"

namespace loom::sim {
namespace {
namespace sw = cia402::statusword;
using canopen::FrameStatus;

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
/// at most `extrapolation_periods` (the SYNC watchdog stops the joint after 3).
/// Stopping the reference instead brakes the joint in one period (the stiff
/// loop) and the next set-point then comes as a double step.
constexpr Scalar extrapolation_periods = 3;
Scalar interpolation_fraction(std::uint64_t start_ns, std::uint64_t now_ns, std::uint64_t period_ns) {
  const Scalar s = now_ns > start_ns ? Scalar(now_ns - start_ns) / Scalar(period_ns) : Scalar(0);
  return std::min(s, 1 + extrapolation_periods);
}

std::int64_t saturate_i16(Scalar v) {
  return static_cast<std::int64_t>(std::clamp(std::round(v), Scalar(-32768.0), Scalar(32767.0)));
}
}  // namespace

void VirtualDrive::configure(const VirtualDriveConfig& config) {
  config_ = config;
  reset_communication();
}

std::uint64_t VirtualDrive::cycle_ns() const {
  Scalar s = interpolation_value_;
  for (int e = 0; e > interpolation_exponent_; --e) s /= 10;
  for (int e = 0; e < interpolation_exponent_; ++e) s *= 10;
  const auto ns = static_cast<std::uint64_t>(std::llround(s * 1e9));
  return ns > 0 ? ns : 1'000'000;
}

void VirtualDrive::reset_communication() {
  // Defaults before the master configures anything: the cia402 layer's mappings
  // (RPDO1 controlword + target, TPDO1 statusword + position, TPDO2 velocity + torque).
  const std::uint8_t node = config_.drive.node_id;
  for (unsigned i = 0; i < 4; ++i) {
    rpdo_[i] = Pdo{canopen::rpdo_cob_id(i + 1, node) | canopen::pdo_cob_id_invalid_bit, 1, {}};
    tpdo_[i] = Pdo{canopen::tpdo_cob_id(i + 1, node) | canopen::pdo_cob_id_invalid_bit, 1, {}};
  }
  const auto copy = [](const cia402::CyclicMapping& from, Mapping& to) {
    to = Mapping{};
    to.fd = from.fd;
    for (std::size_t i = 0; i < from.count; ++i) to.add(from.entries[i]);
  };
  copy(cia402::command_mapping(config_.drive), rpdo_[0].mapping);
  copy(cia402::feedback_mapping(config_.drive), tpdo_[0].mapping);
  copy(cia402::feedback2_mapping(config_.drive), tpdo_[1].mapping);
  rpdo_[0].cob_id &= ~canopen::pdo_cob_id_invalid_bit;
  tpdo_[0].cob_id &= ~canopen::pdo_cob_id_invalid_bit;
  if (tpdo_[1].mapping.count > 0) tpdo_[1].cob_id &= ~canopen::pdo_cob_id_invalid_bit;
  heartbeat_ms_ = 0;
  sync_counter_overflow_ = 0;
  last_sync_counter_ = latched_sync_counter_ = 0;
  mode_ = static_cast<std::int8_t>(config_.drive.mode);
}

void VirtualDrive::power_on(std::uint64_t now_ns, can::Bus& bus, Scalar q) {
  reset_communication();
  hold_position_ = last_q_ = q;
  state_ = cia402::DriveState::switch_on_disabled;
  nmt_ = canopen::NmtState::pre_operational;
  last_sync_ns_ = last_command_ns_ = last_heartbeat_ns_ = now_ns;
  // The restart leaves the fault state behind (switch on disabled): a watchdog
  // trip or following error from before it must not fault the next enable.
  watchdog_tripped_ = false;
  following_error_ = false;
  command_latched_ = false;
  bus.send(canopen::encode_heartbeat(config_.drive.node_id, canopen::NmtState::boot_up));
}

std::uint16_t VirtualDrive::statusword() const {
  std::uint16_t s = state_pattern(state_);
  if (state_ == cia402::DriveState::operation_enabled || state_ == cia402::DriveState::switched_on ||
      state_ == cia402::DriveState::ready_to_switch_on || state_ == cia402::DriveState::quick_stop_active)
    s |= sw::voltage_enabled;
  s |= sw::remote;
  if (state_ == cia402::DriveState::operation_enabled) {
    s |= sw::following_command;
    if (!internal_limit_) s |= sw::target_reached;
  }
  if (internal_limit_) s |= sw::internal_limit_active;
  if (following_error_) s |= std::uint16_t{1u << 13};  // CSP bit 13: following error
  return s;
}

void VirtualDrive::on_frame(const can::Frame& f, std::uint64_t now_ns, can::Bus& bus, Scalar q, Scalar qd) {
  if (canopen::check_basic(f, true) != FrameStatus::ok) return;
  const canopen::CobIdParts parts = canopen::classify_cob_id(f.id);
  const std::uint8_t node = config_.drive.node_id;
  if (parts.function == canopen::CobFunction::nmt) {
    canopen::NmtRequest req;
    if (canopen::decode_nmt(f, req) != FrameStatus::ok || !req.addresses(node)) return;
    switch (req.command) {
      case canopen::NmtCommand::start_remote_node:
        nmt_ = canopen::NmtState::operational;
        break;
      case canopen::NmtCommand::stop_remote_node:
        nmt_ = canopen::NmtState::stopped;
        break;
      case canopen::NmtCommand::enter_pre_operational:
        nmt_ = canopen::NmtState::pre_operational;
        break;
      case canopen::NmtCommand::reset_node:
      case canopen::NmtCommand::reset_communication:
        power_on(now_ns, bus, q);
        break;
    }
    return;
  }
  if (parts.function == canopen::CobFunction::sync) {
    canopen::SyncMessage sync;
    if (canopen::decode_sync(f, sync) != FrameStatus::ok) return;
    handle_sync(sync.counter, now_ns, bus, q, qd);
    return;
  }
  if (parts.function == canopen::CobFunction::sdo_request && parts.node == node) {
    if (nmt_ != canopen::NmtState::stopped) handle_sdo(f, now_ns, bus, q, qd);
    return;
  }
  if (nmt_ != canopen::NmtState::operational) return;
  for (unsigned i = 0; i < 4; ++i)
    if ((rpdo_[i].cob_id & canopen::pdo_cob_id_invalid_bit) == 0 && f.id == (rpdo_[i].cob_id & 0x7FF)) {
      handle_rpdo(i, f, now_ns);
      return;
    }
}

void VirtualDrive::handle_rpdo(unsigned n, const can::Frame& f, std::uint64_t now_ns) {
  const Pdo& p = rpdo_[n];
  std::array<std::uint64_t, 8> values{};
  if (canopen::decode_pdo(f, p.cob_id & 0x7FF, p.mapping, std::span<std::uint64_t>(values)) !=
      FrameStatus::ok)
    return;  // CiA 301 would send EMCY 0x8210 (PDO length); the master's frames are well formed here
  // The SYNC counter the set-point is for, if mapped (0: not given).
  const std::size_t counter_at =
      p.mapping.find(cia402::object::setpoint_sync_counter.index, cia402::object::setpoint_sync_counter.sub);
  const std::uint8_t counter = counter_at < p.mapping.count ? static_cast<std::uint8_t>(values[counter_at]) : 0;
  const cia402::SetpointOrder order =
      cia402::order_of_setpoint(counter, last_sync_counter_, sync_counter_overflow_);
  // Overtaken: a newer set-point is latched already (an identical repeat is no news, not stale).
  const bool overtaken = command_latched_ && latched_sync_counter_ != 0 && counter != latched_sync_counter_ &&
                         cia402::order_of_setpoint(counter, latched_sync_counter_, sync_counter_overflow_) ==
                             cia402::SetpointOrder::stale;
  if (order == cia402::SetpointOrder::stale || overtaken) {
    ++stale_setpoints_;  // late or out of order: bridged as a lost set-point (no watchdog credit)
    return;
  }
  for (std::size_t i = 0; i < p.mapping.count; ++i)
    write_mapped(canopen::pdo_entry_index(p.mapping.entries[i]), canopen::pdo_entry_sub(p.mapping.entries[i]),
                 values[i]);
  latched_sync_counter_ = counter;
  command_latched_ = true;
  last_command_ns_ = now_ns;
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
    case 0x6060:
      mode_ = static_cast<std::int8_t>(raw);
      return true;
    case cia402::object::setpoint_sync_counter.index:
      return true;  // (read in handle_rpdo: it decides whether the set-point is taken at all)
    default:
      return false;
  }
}

void VirtualDrive::apply_controlword(std::uint16_t cw, std::uint64_t now_ns, Scalar q) {
  const cia402::Command cmd = cia402::decode_command(controlword_, cw);
  controlword_ = cw;
  const cia402::DriveState before = state_;
  if (state_ == cia402::DriveState::fault && cmd == cia402::Command::fault_reset) {
    fault_injected_ = false;
    watchdog_tripped_ = false;
    following_error_ = false;
  }
  state_ = cia402::next_state(state_, cmd);
  if (state_ == cia402::DriveState::operation_enabled && before != state_) {
    // Enabling: the reference starts where the joint is (no jump).
    reference_from_ = reference_to_ = q;
    reference_velocity_ = 0;
    reference_start_ns_ = now_ns;
    saturated_since_ns_ = ~0ull;
    integral_Nm_ = 0;
  }
  if (state_ != cia402::DriveState::operation_enabled && before == cia402::DriveState::operation_enabled)
    hold_position_ = q;
}

void VirtualDrive::handle_sync(std::uint8_t counter, std::uint64_t now_ns, can::Bus& bus, Scalar q, Scalar qd) {
  ++syncs_;
  last_sync_ns_ = now_ns;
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
  const bool for_later = command_latched_ && counter != 0 && latched_sync_counter_ != 0 &&
                         latched_sync_counter_ != counter;
  if (nmt_ != canopen::NmtState::operational) return;
  if (!frozen_ && now_ns >= injection_.freeze_at_ns) {  // the encoder value stops changing from here
    frozen_ = true;
    frozen_q_ = q;
    frozen_qd_ = qd;
  }
  // Only what the drive reports freezes; its own loop, hold and quick stop keep
  // the true position (holding at the frozen value would drag the joint back).
  const Scalar reported_q = frozen_ ? frozen_q_ : q;
  const Scalar reported_qd = frozen_ ? frozen_qd_ : qd;
  // 1. Synchronous RPDO data takes effect now (unless it is for a later SYNC).
  if (command_latched_ && !for_later) {
    apply_controlword(latched_controlword_, now_ns, q);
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
  } else if (state_ == cia402::DriveState::operation_enabled && mode_ == 8 && reference_velocity_ != 0) {
    // A SYNC without a set-point for it (its RPDO was lost, is late, was dropped as stale, or
    // only the next SYNC's has come): go on at
    // the last reference velocity for this period, as CSP drives extrapolate a
    // missing set-point. Holding instead would make the next set-point a double
    // step, followed at up to the velocity limit plus the loop's overshoot.
    // The RPDO watchdog (command_timeout) ends this after a few periods.
    const Scalar period = Scalar(cycle_ns()) * Scalar(1e-9);
    reference_from_ = reference_from_ + interpolation_fraction(reference_start_ns_, now_ns, cycle_ns()) *
                                            (reference_to_ - reference_from_);
    reference_to_ = reference_from_ + reference_velocity_ * period;
    reference_start_ns_ = now_ns;
  }
  // 2. Feedback sampled at SYNC, sent in the TPDOs.
  for (const Pdo& p : tpdo_) {
    if ((p.cob_id & canopen::pdo_cob_id_invalid_bit) != 0 || p.mapping.count == 0) continue;
    std::array<std::uint64_t, 8> values{};
    for (std::size_t i = 0; i < p.mapping.count; ++i) {
      std::uint64_t v = 0;
      std::uint8_t size = 0;
      std::uint32_t abort = 0;
      read_object(canopen::pdo_entry_index(p.mapping.entries[i]),
                  canopen::pdo_entry_sub(p.mapping.entries[i]), reported_q, reported_qd, v, size, abort);
      values[i] = v;
    }
    can::Frame out;
    if (canopen::encode_pdo(p.cob_id & 0x7FF, p.mapping,
                            std::span<const std::uint64_t>(values.data(), p.mapping.count),
                            out) == FrameStatus::ok) {
      out.brs = out.fd;  // FD PDOs use the data-phase bit rate, as the bus plan assumes
      bus.send(out);
    }
  }
}

bool VirtualDrive::read_object(std::uint16_t index, std::uint8_t sub, Scalar q, Scalar qd,
                               std::uint64_t& value, std::uint8_t& size, std::uint32_t& abort) const {
  abort = 0;
  const auto ok = [&](std::uint64_t v, std::uint8_t n) {
    value = n >= 8 ? v : (v & ((std::uint64_t{1} << (8 * n)) - 1));
    size = n;
    return true;
  };
  if (index >= 0x1400 && index <= 0x1403 && (sub == 1 || sub == 2)) {
    const Pdo& p = rpdo_[index - 0x1400];
    return sub == 1 ? ok(p.cob_id, 4) : ok(p.transmission, 1);
  }
  if (index >= 0x1800 && index <= 0x1803 && (sub == 1 || sub == 2)) {
    const Pdo& p = tpdo_[index - 0x1800];
    return sub == 1 ? ok(p.cob_id, 4) : ok(p.transmission, 1);
  }
  if ((index >= 0x1600 && index <= 0x1603) || (index >= 0x1A00 && index <= 0x1A03)) {
    const Pdo& p = index < 0x1A00 ? rpdo_[index - 0x1600] : tpdo_[index - 0x1A00];
    if (sub == 0) return ok(p.mapping.count, 1);
    if (sub <= p.mapping.count) return ok(p.mapping.entries[sub - 1], 4);
    abort = canopen::sdo_abort::sub_index_does_not_exist;
    return false;
  }
  if (sub != 0 && index != 0x60C2) {
    abort = canopen::sdo_abort::sub_index_does_not_exist;
    return false;
  }
  switch (index) {
    case 0x1000:
      return ok(0x00020192, 4);  // device type: CiA 402 servo drive
    case 0x1001:
      return ok(state_ == cia402::DriveState::fault ? 1 : 0, 1);
    case 0x1017:
      return ok(heartbeat_ms_, 2);
    case 0x1019:
      return ok(sync_counter_overflow_, 1);
    case cia402::object::setpoint_sync_counter.index:
      return ok(latched_sync_counter_, 1);
    case 0x603F:
      return ok(last_emcy_, 2);
    case 0x6040:
      return ok(controlword_, 2);
    case 0x6041:
      return ok(statusword(), 2);
    case 0x6060:
    case 0x6061:
      return ok(static_cast<std::uint8_t>(mode_), 1);
    case 0x6064:
      return ok(static_cast<std::uint64_t>(saturate_i32(q * counts_per_rad())), 4);
    case 0x606C:
      return ok(static_cast<std::uint64_t>(saturate_i32(qd * counts_per_rad())), 4);
    case 0x6077:
      return ok(static_cast<std::uint64_t>(saturate_i16(1000 * last_torque_ / config_.drive.rated_torque_Nm)),
                2);
    case 0x6071:
      return ok(static_cast<std::uint16_t>(target_torque_), 2);
    case 0x607A:
      return ok(static_cast<std::uint32_t>(target_position_), 4);
    case 0x6076:
      return ok(static_cast<std::uint64_t>(std::llround(config_.drive.rated_torque_Nm * 1000)), 4);
    case 0x6065:
      return ok(
          static_cast<std::uint64_t>(saturate_i32(config_.following_error_window_rad * counts_per_rad())), 4);
    case 0x6072:
      return ok(static_cast<std::uint64_t>(
                    saturate_i16(1000 * config_.torque_limit_Nm / config_.drive.rated_torque_Nm)),
                2);
    case 0x60C2:
      if (sub == 1) return ok(interpolation_value_, 1);
      if (sub == 2) return ok(static_cast<std::uint8_t>(interpolation_exponent_), 1);
      abort = canopen::sdo_abort::sub_index_does_not_exist;
      return false;
    default:
      abort = canopen::sdo_abort::object_does_not_exist;
      return false;
  }
}

std::uint32_t VirtualDrive::write_object(std::uint16_t index, std::uint8_t sub, std::uint32_t value) {
  namespace ab = canopen::sdo_abort;
  const bool pdo_comm = (index >= 0x1400 && index <= 0x1403) || (index >= 0x1800 && index <= 0x1803);
  if (pdo_comm) {
    Pdo& p = index < 0x1800 ? rpdo_[index - 0x1400] : tpdo_[index - 0x1800];
    if (sub == 1) {
      p.cob_id = value;
      return 0;
    }
    if (sub == 2) {
      p.transmission = static_cast<std::uint8_t>(value);
      return 0;
    }
    return ab::sub_index_does_not_exist;
  }
  const bool pdo_map = (index >= 0x1600 && index <= 0x1603) || (index >= 0x1A00 && index <= 0x1A03);
  if (pdo_map) {
    Pdo& p = index < 0x1A00 ? rpdo_[index - 0x1600] : tpdo_[index - 0x1A00];
    // CiA 301 7.4.8.8: the mapping may only change while the PDO is invalid (bit 31).
    if ((p.cob_id & canopen::pdo_cob_id_invalid_bit) == 0) return ab::unsupported_access;
    if (sub == 0) {
      if (value > 8) return ab::value_too_high;
      unsigned bits = 0;
      for (std::uint32_t i = 0; i < value; ++i) bits += canopen::pdo_entry_bits(p.mapping.entries[i]);
      if (bits > p.mapping.max_bits()) return ab::pdo_length_exceeded;
      p.mapping.count = value;  // entries 1..value were staged before (CiA 301 mapping procedure)
      return 0;
    }
    if (sub > 8) return ab::sub_index_does_not_exist;
    if (p.mapping.count != 0) return ab::unsupported_access;  // count must be 0 while editing
    // Entries are staged directly in the table; sub 0 then publishes how many are valid.
    p.mapping.entries[sub - 1] = value;
    const std::uint16_t mapped = canopen::pdo_entry_index(value);
    const bool mappable = mapped == 0x6040 || mapped == 0x6041 || mapped == 0x6064 || mapped == 0x606C ||
                          mapped == 0x6077 || mapped == 0x607A || mapped == 0x6071 || mapped == 0x6060 ||
                          mapped == 0x6061 || mapped == 0x603F ||
                          mapped == cia402::object::setpoint_sync_counter.index;
    return mappable ? 0 : ab::object_cannot_be_mapped;
  }
  if (sub != 0 && index != 0x60C2) return ab::sub_index_does_not_exist;
  switch (index) {
    case 0x1017:
      heartbeat_ms_ = static_cast<std::uint16_t>(value);
      return 0;
    case 0x1019:
      // CiA 301: 0 (SYNC without counter) or 2..240.
      if (value == 1 || value > canopen::sync_counter_overflow_max) return ab::invalid_value;
      sync_counter_overflow_ = static_cast<std::uint8_t>(value);
      return 0;
    case cia402::object::setpoint_sync_counter.index:
      return ab::unsupported_access;  // only meaningful beside a set-point, in an RPDO
    case 0x6040:
      controlword_ = static_cast<std::uint16_t>(value);
      return 0;
    case 0x6060: {
      const auto m = static_cast<std::int8_t>(value);
      if (m != 8 && m != 10) return ab::invalid_value;  // CSP and CST only
      mode_ = m;
      return 0;
    }
    case 0x607A:
      target_position_ = static_cast<std::int32_t>(value);
      return 0;
    case 0x6071:
      target_torque_ = static_cast<std::int16_t>(value);
      return 0;
    case 0x60C2:
      if (sub == 1) {
        interpolation_value_ = static_cast<std::uint8_t>(value);
        return 0;
      }
      if (sub == 2) {
        interpolation_exponent_ = static_cast<std::int8_t>(value);
        return 0;
      }
      return ab::sub_index_does_not_exist;
    case 0x1000:
    case 0x1001:
    case 0x6041:
    case 0x6061:
    case 0x6064:
    case 0x606C:
    case 0x6077:
    case 0x6076:
      return ab::write_of_read_only;
    default:
      return ab::object_does_not_exist;
  }
}

void VirtualDrive::handle_sdo(const can::Frame& f, std::uint64_t, can::Bus& bus, Scalar q, Scalar qd) {
  const std::uint8_t node = config_.drive.node_id;
  canopen::SdoRequest req;
  const FrameStatus s = canopen::decode_sdo_request(f, node, req);
  if (s != FrameStatus::ok) {
    if (s == FrameStatus::unsupported || s == FrameStatus::unknown_command)
      bus.send(canopen::encode_sdo_abort(
          node, {static_cast<std::uint16_t>(f.data[1] | f.data[2] << 8), f.data[3]},
          canopen::sdo_abort::command_specifier_invalid, canopen::SdoDirection::server_to_client));
    return;
  }
  if (req.kind == canopen::SdoRequestKind::abort) return;
  if (req.kind == canopen::SdoRequestKind::upload) {
    std::uint64_t v = 0;
    std::uint8_t size = 0;
    std::uint32_t abort = 0;
    if (read_object(req.address.index, req.address.sub, q, qd, v, size, abort))
      bus.send(canopen::encode_sdo_upload_response(node, req.address, static_cast<std::uint32_t>(v), size));
    else
      bus.send(canopen::encode_sdo_abort(node, req.address, abort, canopen::SdoDirection::server_to_client));
    return;
  }
  const std::uint32_t abort = write_object(req.address.index, req.address.sub, req.value);
  if (abort == 0)
    bus.send(canopen::encode_sdo_download_response(node, req.address));
  else
    bus.send(canopen::encode_sdo_abort(node, req.address, abort, canopen::SdoDirection::server_to_client));
}

void VirtualDrive::raise_fault(std::uint16_t code, std::uint64_t, can::Bus& bus) {
  if (state_ == cia402::DriveState::fault) return;
  if (state_ == cia402::DriveState::operation_enabled || state_ == cia402::DriveState::quick_stop_active)
    hold_position_ = last_q_;
  state_ = cia402::DriveState::fault;
  last_emcy_ = code;
  ++emcy_count_;
  canopen::EmcyMessage m;
  m.node = config_.drive.node_id;
  m.error_code = code;
  m.error_register = code == emcy_code::over_torque ? 0x03 : code >= 0x8000 && code < 0x9000 ? 0x11 : 0x81;
  bus.send(canopen::encode_emcy(m));
}

void VirtualDrive::update(std::uint64_t now_ns, can::Bus& bus, Scalar q) {
  last_q_ = q;
  if (nmt_ == canopen::NmtState::boot_up) return;
  if (heartbeat_ms_ > 0 && now_ns - last_heartbeat_ns_ >= std::uint64_t{heartbeat_ms_} * 1'000'000) {
    last_heartbeat_ns_ = now_ns;
    bus.send(canopen::encode_heartbeat(config_.drive.node_id, nmt_));
  }
  if (!fault_injected_ && now_ns >= injection_.fault_at_ns) {
    fault_injected_ = true;
    injection_.fault_at_ns = ~0ull;
    raise_fault(emcy_code::injected, now_ns, bus);
  }
  const bool active =
      state_ == cia402::DriveState::operation_enabled || state_ == cia402::DriveState::quick_stop_active;
  if (!active) return;
  const std::uint64_t sync_timeout = config_.sync_timeout_ns ? config_.sync_timeout_ns : 3 * cycle_ns();
  const std::uint64_t command_timeout =
      config_.command_timeout_ns ? config_.command_timeout_ns : 3 * cycle_ns();
  if (!watchdog_tripped_) {
    std::uint16_t code = 0;
    if (now_ns - last_sync_ns_ > sync_timeout)
      code = emcy_code::sync_lost;
    else if (now_ns - last_command_ns_ > command_timeout)
      code = emcy_code::rpdo_timeout;
    if (code != 0) {
      // Watchdog: quick stop now (hold the joint), fault once it had time to stop.
      watchdog_tripped_ = true;
      watchdog_code_ = code;
      watchdog_at_ns_ = now_ns;
      hold_position_ = q;
      state_ = cia402::DriveState::quick_stop_active;
    }
  } else if (now_ns - watchdog_at_ns_ >= cycle_ns()) {
    raise_fault(watchdog_code_, now_ns, bus);
  }
  if (state_ == cia402::DriveState::operation_enabled && mode_ == 8) {
    const Scalar error = reference_to_ - q;
    following_error_ = std::abs(error) > config_.following_error_window_rad;
    if (following_error_) raise_fault(emcy_code::following_error, now_ns, bus);
  }
  if (saturated_since_ns_ != ~0ull && now_ns - saturated_since_ns_ > config_.over_torque_time_ns)
    raise_fault(emcy_code::over_torque, now_ns, bus);
}

Scalar VirtualDrive::torque(Scalar q, Scalar qd, std::uint64_t now_ns) {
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
    // Disabled, quick stop or fault: the holding brake / quick-stop hold, modelled as a stiff hold.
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

}  // namespace loom::sim
