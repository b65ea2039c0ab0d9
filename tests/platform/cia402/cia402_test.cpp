// CiA 402: statusword/controlword codes, the drive-side reference transitions,
// the master state machine against a scripted drive, CSP/CST scaling and PDOs.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/cia402/drive_state_machine.hpp"
#include "loom/platform/cia402/startup.hpp"
#include "loom/platform/cia402/statusword.hpp"

using namespace loom;
using namespace loom::cia402;
using can::make_frame;
using can::same_on_wire;

namespace {
constexpr std::uint64_t ms = 1'000'000;

/// A scripted drive: the CiA 402 reference transitions plus programmable misbehaviour.
struct ScriptedDrive {
  DriveState state = DriveState::not_ready_to_switch_on;
  std::uint64_t boot_done_ns = 5 * ms;  ///< not ready -> switch on disabled at this time
  std::uint64_t silent_until_ns = 0;    ///< sends no statusword before this time
  bool never_answers = false;
  std::uint64_t fault_at_ns = std::numeric_limits<std::uint64_t>::max();
  bool fault_reset_works = true;
  std::uint64_t quick_stop_to_disabled_ns = 0;  ///< 0: stay in quick stop active
  std::uint64_t quick_stop_since_ns = 0;
  std::uint16_t previous_cw = 0;
  bool ignore_commands = false;  ///< answers but never changes state

  bool statusword(std::uint64_t now, std::uint16_t& sw) {
    if (now >= boot_done_ns && state == DriveState::not_ready_to_switch_on)
      state = DriveState::switch_on_disabled;
    if (now >= fault_at_ns && state != DriveState::fault) {
      state = DriveState::fault;
      fault_at_ns = std::numeric_limits<std::uint64_t>::max();
    }
    if (state == DriveState::quick_stop_active && quick_stop_to_disabled_ns != 0 &&
        now - quick_stop_since_ns >= quick_stop_to_disabled_ns)
      state = DriveState::switch_on_disabled;
    if (never_answers || now < silent_until_ns) return false;
    sw = encode_statusword(state);
    return true;
  }
  void controlword(std::uint16_t cw, std::uint64_t now) {
    const Command c = decode_command(previous_cw, cw);
    previous_cw = cw;
    if (ignore_commands || never_answers || now < silent_until_ns) return;
    if (c == Command::fault_reset && !fault_reset_works) return;
    const DriveState next = next_state(state, c);
    if (next == DriveState::quick_stop_active && state != next) quick_stop_since_ns = now;
    state = next;
  }
};

/// Run the master against the drive at 1 kHz until `until_ns`; returns the last controlword.
std::uint16_t run(DriveStateMachine& m, ScriptedDrive& d, std::uint64_t& t, std::uint64_t until_ns) {
  std::uint16_t cw = 0;
  for (; t <= until_ns; t += ms) {
    std::uint16_t sw = 0;
    if (d.statusword(t, sw)) m.on_statusword(sw, t);
    cw = m.controlword(t);
    d.controlword(cw, t);
  }
  return cw;
}
}  // namespace

TEST_CASE("statusword decoding: every state pattern, don't-care bits, flags") {
  CHECK(decode_state(0x0000) == DriveState::not_ready_to_switch_on);
  CHECK(decode_state(0x0040) == DriveState::switch_on_disabled);
  CHECK(decode_state(0x0060) == DriveState::switch_on_disabled);  // bit 5 don't care here (CiA 402)
  CHECK(decode_state(0x0021) == DriveState::ready_to_switch_on);
  CHECK(decode_state(0x0023) == DriveState::switched_on);
  CHECK(decode_state(0x0027) == DriveState::operation_enabled);
  CHECK(decode_state(0x0007) == DriveState::quick_stop_active);
  CHECK(decode_state(0x000F) == DriveState::fault_reaction_active);
  CHECK(decode_state(0x0008) == DriveState::fault);
  CHECK(decode_state(0x0028) == DriveState::fault);
  CHECK(decode_state(0x0637) == DriveState::operation_enabled);  // typical: + voltage, remote, target reached
  CHECK(decode_state(0x0001) == DriveState::unknown);
  CHECK(decode_state(0x0067) == DriveState::unknown);
  const StatuswordInfo i = decode_statusword(0x1EB7);
  CHECK(i.state == DriveState::operation_enabled);
  CHECK(i.voltage_enabled);
  CHECK(i.warning);
  CHECK(i.remote);
  CHECK(i.target_reached);
  CHECK(i.internal_limit_active);
  CHECK(i.following_command);
  CHECK_FALSE(decode_statusword(0x0027).warning);
  for (DriveState s : {DriveState::not_ready_to_switch_on, DriveState::switch_on_disabled,
                       DriveState::ready_to_switch_on, DriveState::switched_on, DriveState::operation_enabled,
                       DriveState::quick_stop_active, DriveState::fault_reaction_active, DriveState::fault})
    CHECK(decode_state(encode_statusword(s, statusword::warning | statusword::target_reached)) == s);
}

TEST_CASE("controlword golden values for every command and their drive-side decoding") {
  CHECK(encode_command(Command::shutdown) == 0x0006);
  CHECK(encode_command(Command::switch_on) == 0x0007);
  CHECK(encode_command(Command::enable_operation) == 0x000F);
  CHECK(encode_command(Command::disable_voltage) == 0x0000);
  CHECK(encode_command(Command::quick_stop) == 0x0002);
  CHECK(encode_command(Command::fault_reset) == 0x0080);
  CHECK(controlword::disable_operation == 0x0007);
  CHECK(decode_command(0, 0x0006) == Command::shutdown);
  CHECK(decode_command(0, 0x000E) == Command::shutdown);  // bit 3 don't care
  CHECK(decode_command(0, 0x0007) == Command::switch_on);
  CHECK(decode_command(0, 0x000F) == Command::enable_operation);
  CHECK(decode_command(0, 0x0000) == Command::disable_voltage);
  CHECK(decode_command(0, 0x000D) == Command::disable_voltage);  // bit 1 low
  CHECK(decode_command(0, 0x0002) == Command::quick_stop);
  CHECK(decode_command(0, 0x000B) == Command::quick_stop);
  CHECK(decode_command(0x0000, 0x0080) == Command::fault_reset);  // rising edge
  CHECK(decode_command(0x0080, 0x0080) == Command::none);         // held high: no edge
}

TEST_CASE("drive-side transitions follow the CiA 402 state machine") {
  CHECK(next_state(DriveState::switch_on_disabled, Command::shutdown) == DriveState::ready_to_switch_on);
  CHECK(next_state(DriveState::switch_on_disabled, Command::enable_operation) ==
        DriveState::switch_on_disabled);
  CHECK(next_state(DriveState::ready_to_switch_on, Command::switch_on) == DriveState::switched_on);
  CHECK(next_state(DriveState::switched_on, Command::enable_operation) == DriveState::operation_enabled);
  CHECK(next_state(DriveState::operation_enabled, Command::switch_on) == DriveState::switched_on);
  CHECK(next_state(DriveState::operation_enabled, Command::shutdown) == DriveState::ready_to_switch_on);
  CHECK(next_state(DriveState::operation_enabled, Command::quick_stop) == DriveState::quick_stop_active);
  CHECK(next_state(DriveState::operation_enabled, Command::disable_voltage) ==
        DriveState::switch_on_disabled);
  CHECK(next_state(DriveState::quick_stop_active, Command::disable_voltage) ==
        DriveState::switch_on_disabled);
  CHECK(next_state(DriveState::fault, Command::fault_reset) == DriveState::switch_on_disabled);
  CHECK(next_state(DriveState::fault, Command::enable_operation) == DriveState::fault);
}

TEST_CASE("state machine: normal enable walks shutdown, switch on, enable operation and holds enabled") {
  DriveStateMachine m;
  ScriptedDrive d;
  d.boot_done_ns = 0;
  std::uint64_t t = 0;
  REQUIRE(m.request_enable(t));
  std::array<std::uint16_t, 4> seen{};
  for (int i = 0; i < 4; ++i) {
    std::uint16_t sw = 0;
    d.statusword(t, sw);
    m.on_statusword(sw, t);
    seen[i] = m.controlword(t);
    d.controlword(seen[i], t);
    t += ms;
  }
  CHECK(seen == std::array<std::uint16_t, 4>{0x0006, 0x0007, 0x000F, 0x000F});
  CHECK(m.status() == DriveMachineStatus::reached);
  CHECK(m.drive_state() == DriveState::operation_enabled);
  CHECK(run(m, d, t, 100 * ms) == 0x000F);
  CHECK(m.status() == DriveMachineStatus::reached);
}

TEST_CASE(
    "state machine: a drive that boots late is enabled once it answers, within the first-feedback timeout") {
  DriveTimeouts to;
  to.first_feedback_ns = 2000 * ms;
  DriveStateMachine m(to);
  ScriptedDrive d;
  d.silent_until_ns = 1500 * ms;  // silent for 1.5 s
  d.boot_done_ns = 1700 * ms;     // then 200 ms in not ready to switch on
  std::uint64_t t = 0;
  m.request_enable(t);
  CHECK(run(m, d, t, 1499 * ms) == 0x0000);  // nothing commanded to a silent drive
  CHECK(m.status() == DriveMachineStatus::in_progress);
  CHECK_FALSE(m.has_feedback());
  run(m, d, t, 1699 * ms);
  CHECK(m.drive_state() == DriveState::not_ready_to_switch_on);
  CHECK(m.status() == DriveMachineStatus::in_progress);
  CHECK(run(m, d, t, 1710 * ms) == 0x000F);
  CHECK(m.status() == DriveMachineStatus::reached);
}

TEST_CASE(
    "state machine: a drive that never answers times out with a clear status and gets disable voltage") {
  DriveTimeouts to;
  to.first_feedback_ns = 100 * ms;
  DriveStateMachine m(to);
  ScriptedDrive d;
  d.never_answers = true;
  std::uint64_t t = 0;
  m.request_enable(t);
  run(m, d, t, 100 * ms);
  CHECK(m.status() == DriveMachineStatus::in_progress);
  CHECK(run(m, d, t, 101 * ms) == 0x0000);
  CHECK(m.status() == DriveMachineStatus::no_feedback);
  CHECK(std::string_view(to_string(m.status())) == "no feedback from drive");
  CHECK_FALSE(m.request_enable(t));  // latched until cleared
  m.clear();
  CHECK(m.status() == DriveMachineStatus::idle);
}

TEST_CASE("state machine: a drive that answers but never changes state times out per transition") {
  DriveTimeouts to;
  to.transition_ns = 50 * ms;
  DriveStateMachine m(to);
  ScriptedDrive d;
  d.boot_done_ns = 0;
  d.ignore_commands = true;
  std::uint64_t t = 0;
  m.request_enable(t);
  CHECK(run(m, d, t, 50 * ms) == 0x0006);
  CHECK(m.status() == DriveMachineStatus::in_progress);
  CHECK(run(m, d, t, 51 * ms) == 0x0000);
  CHECK(m.status() == DriveMachineStatus::timed_out);
}

TEST_CASE("state machine: a drive that stops answering while enabled is flagged no-feedback") {
  DriveTimeouts to;
  to.feedback_ns = 20 * ms;
  DriveStateMachine m(to);
  ScriptedDrive d;
  d.boot_done_ns = 0;
  std::uint64_t t = 0;
  m.request_enable(t);
  run(m, d, t, 10 * ms);
  REQUIRE(m.status() == DriveMachineStatus::reached);
  d.never_answers = true;
  run(m, d, t, 30 * ms);
  CHECK(m.status() == DriveMachineStatus::reached);
  CHECK(run(m, d, t, 31 * ms) == 0x0000);
  CHECK(m.status() == DriveMachineStatus::no_feedback);
}

TEST_CASE("state machine: a fault while enabled is latched and not reset without clear()") {
  DriveStateMachine m;
  ScriptedDrive d;
  d.boot_done_ns = 0;
  d.fault_at_ns = 20 * ms;
  std::uint64_t t = 0;
  m.request_enable(t);
  run(m, d, t, 19 * ms);
  REQUIRE(m.status() == DriveMachineStatus::reached);
  CHECK(run(m, d, t, 40 * ms) == 0x0000);
  CHECK(m.status() == DriveMachineStatus::fault);
  CHECK(m.faults() == 1);
  CHECK(d.state == DriveState::fault);  // no automatic fault reset
  CHECK_FALSE(m.request_enable(t));
  // The supervisor decides: clear and enable again resets the fault (rising edge of bit 7).
  m.clear();
  REQUIRE(m.request_enable(t));
  std::uint16_t sw = 0;
  d.statusword(t, sw);
  m.on_statusword(sw, t);
  CHECK(m.controlword(t) == 0x0080);
  d.controlword(0x0080, t);
  t += ms;
  run(m, d, t, 60 * ms);
  CHECK(m.status() == DriveMachineStatus::reached);
  CHECK(m.fault_resets() == 1);
}

TEST_CASE("state machine: a start-up fault that will not clear gives fault_reset_failed after the attempts") {
  DriveTimeouts to;
  to.transition_ns = 10 * ms;
  to.fault_reset_attempts = 2;
  DriveStateMachine m(to);
  ScriptedDrive d;
  d.state = DriveState::fault;
  d.boot_done_ns = 0;
  d.fault_reset_works = false;
  std::uint64_t t = 0;
  m.request_enable(t);
  int edges = 0;
  std::uint16_t prev = 0;
  for (; t <= 100 * ms; t += ms) {
    std::uint16_t sw = 0;
    d.statusword(t, sw);
    m.on_statusword(sw, t);
    const std::uint16_t cw = m.controlword(t);
    if (decode_command(prev, cw) == Command::fault_reset) ++edges;
    prev = cw;
    d.controlword(cw, t);
  }
  CHECK(edges == 2);
  CHECK(m.status() == DriveMachineStatus::fault_reset_failed);
}

TEST_CASE(
    "state machine: quick stop from enabled reaches quick stop active, also when the drive ends disabled") {
  for (std::uint64_t to_disabled : {std::uint64_t{0}, 30 * ms}) {
    DriveStateMachine m;
    ScriptedDrive d;
    d.boot_done_ns = 0;
    d.quick_stop_to_disabled_ns = to_disabled;
    std::uint64_t t = 0;
    m.request_enable(t);
    run(m, d, t, 10 * ms);
    REQUIRE(m.status() == DriveMachineStatus::reached);
    REQUIRE(m.request_quick_stop(t));
    CHECK(run(m, d, t, 12 * ms) == 0x0002);
    CHECK(m.drive_state() == DriveState::quick_stop_active);
    CHECK(m.status() == DriveMachineStatus::reached);
    run(m, d, t, 100 * ms);
    CHECK(m.status() == DriveMachineStatus::reached);
    CHECK(m.drive_state() == (to_disabled ? DriveState::switch_on_disabled : DriveState::quick_stop_active));
    // Re-enabling from quick stop goes through switch on disabled.
    REQUIRE(m.request_enable(t));
    run(m, d, t, 120 * ms);
    CHECK(m.status() == DriveMachineStatus::reached);
    CHECK(m.drive_state() == DriveState::operation_enabled);
  }
}

TEST_CASE("state machine: shutdown and disable voltage reach their states") {
  DriveStateMachine m;
  ScriptedDrive d;
  d.boot_done_ns = 0;
  std::uint64_t t = 0;
  m.request_enable(t);
  run(m, d, t, 10 * ms);
  m.request_shutdown(t);
  CHECK(run(m, d, t, 15 * ms) == 0x0006);
  CHECK(m.drive_state() == DriveState::ready_to_switch_on);
  CHECK(m.status() == DriveMachineStatus::reached);
  m.request_disable(t);
  CHECK(run(m, d, t, 20 * ms) == 0x0000);
  CHECK(m.drive_state() == DriveState::switch_on_disabled);
  CHECK(m.status() == DriveMachineStatus::reached);
}

TEST_CASE("CSP command golden frame and unit scaling round trip within one count") {
  DriveConfig c;
  c.node_id = 3;
  c.counts_per_rad = 10000;
  can::Frame f;
  REQUIRE(encode_command(c, controlword::enable_operation, Scalar(-1.5), f) == ScaleStatus::ok);
  // -15000 = 0xFFFFC568, controlword 0x000F, RPDO1 0x203
  CHECK(same_on_wire(f, make_frame(0x203, {0x0F, 0x00, 0x68, 0xC5, 0xFF, 0xFF})));
  DriveCommand dc;
  REQUIRE(decode_command(c, f, dc) == canopen::FrameStatus::ok);
  CHECK(dc.controlword == 0x000F);
  CHECK(dc.target_position_counts == -15000);
  CHECK(encode_command(c, 0x0F, std::numeric_limits<Scalar>::quiet_NaN(), f) == ScaleStatus::non_finite);
  CHECK(f.len == 0);
  CHECK(encode_command(c, 0x0F, Scalar(1e9), f) == ScaleStatus::clamped);
  CHECK(f.len == 6);
  DriveConfig broken = c;
  broken.counts_per_rad = 0;
  can::Frame none;
  CHECK(encode_command(broken, 0x0F, Scalar(1), none) == ScaleStatus::invalid_config);
  CHECK(none.len == 0);
  CHECK(f.data[2] == 0xFF);
  CHECK(f.data[5] == 0x7F);
}

TEST_CASE("CST command golden frame: torque in 0.1 % of rated torque") {
  DriveConfig c;
  c.node_id = 1;
  c.mode = OperationMode::cyclic_synchronous_torque;
  c.rated_torque_Nm = 87;
  can::Frame f;
  REQUIRE(encode_command(c, 0x000F, Scalar(43.5), f) == ScaleStatus::ok);  // 50 % = 500 = 0x01F4
  CHECK(same_on_wire(f, make_frame(0x201, {0x0F, 0x00, 0xF4, 0x01})));
  std::int16_t pm = 0;
  CHECK(torque_to_per_mille(c, Scalar(-87 * 40), pm) == ScaleStatus::clamped);
  CHECK(pm == -32768);
}

TEST_CASE("feedback PDOs decode to SI units, classic (two TPDOs) and FD (one TPDO)") {
  for (bool fd : {false, true}) {
    DriveConfig c;
    c.node_id = 2;
    c.fd = fd;
    c.counts_per_rad = 1000;
    c.rated_torque_Nm = 12;
    std::array<can::Frame, 2> frames{};
    const unsigned n = encode_feedback(c, 0x0637, -2500, 1500, -250, frames);
    CHECK(n == (fd ? 1u : 2u));
    if (!fd) {
      CHECK(same_on_wire(frames[0], make_frame(0x182, {0x37, 0x06, 0x3C, 0xF6, 0xFF, 0xFF})));
      CHECK(same_on_wire(frames[1], make_frame(0x282, {0xDC, 0x05, 0x00, 0x00, 0x06, 0xFF})));
    } else {
      CHECK(frames[0].fd);
      CHECK(frames[0].len == 12);
    }
    JointFeedback fb;
    for (unsigned i = 0; i < n; ++i)
      REQUIRE(decode_feedback(c, frames[i], 7 * ms, fb) == canopen::FrameStatus::ok);
    CHECK(fb.statusword == 0x0637);
    CHECK(fb.position_rad == doctest::Approx(-2.5).epsilon(1e-12));
    CHECK(fb.velocity_rad_s == doctest::Approx(1.5).epsilon(1e-12));
    CHECK(fb.torque_Nm == doctest::Approx(-3.0).epsilon(1e-12));
    CHECK(fb.has_status_position);
    CHECK(fb.has_velocity_torque);
    CHECK(fb.received_ns == 7 * ms);
    CHECK(decode_feedback(c, make_frame(0x183, {0, 0, 0, 0, 0, 0}), 0, fb) ==
          canopen::FrameStatus::unexpected_id);
  }
  DriveConfig c;
  JointFeedback fb;
  CHECK(decode_feedback(c, make_frame(0x181, {0, 0, 0, 0}), 0, fb) == canopen::FrameStatus::wrong_length);
}

TEST_CASE(
    "start-up writes configure the heartbeat first, then the PDOs, the RPDO deadline, mode 8, the 1 ms "
    "interpolation period, the quick stop option and the cycle period") {
  DriveConfig c;
  c.node_id = 5;
  const StartupWrites w = make_startup_writes(c);
  CHECK_FALSE(w.overflowed);
  REQUIRE(w.count == 28);
  CHECK(w.writes[0].address == object::producer_heartbeat_time);
  CHECK(w.writes[0].value == 20);
  CHECK(w.writes[1].address == canopen::ObjectAddress{0x1400, 1});
  CHECK(w.writes[1].value == 0x80000205);
  CHECK(w.writes[7].address == object::rpdo1_event_timer);  // before the COB-ID is valid again
  CHECK(w.writes[7].value == 3);                            // three 1 ms periods
  CHECK(w.writes[7].size == 2);
  CHECK(w.writes[8].address == canopen::ObjectAddress{0x1400, 1});
  CHECK(w.writes[8].value == 0x205);
  const auto& mode = w.writes[23];
  CHECK(mode.address == object::modes_of_operation);
  CHECK(mode.value == 8);
  CHECK(mode.size == 1);
  CHECK(w.writes[24].value == 1);     // 1 * 10^-3 s
  CHECK(w.writes[25].value == 0xFD);  // -3 as i8
  CHECK(w.writes[26].address == object::quick_stop_option_code);
  CHECK(w.writes[26].value == 6);
  CHECK(w.writes[27].address == object::communication_cycle_period);
  CHECK(w.writes[27].value == 1000);
  CHECK(w.writes[27].size == 4);
  // With a SYNC counter, 0x1019 goes before 0x1006 (it may change only while 0x1006 is 0).
  c.sync_counter_overflow = 16;
  const StartupWrites v = make_startup_writes(c);
  REQUIRE(v.count == 29);
  CHECK(v.writes[27].address == object::sync_counter_overflow);
  CHECK(v.writes[27].value == 16);
  CHECK(v.writes[28].address == object::communication_cycle_period);
  CHECK(rpdo_deadline_ms(10'000) == 30);
  CHECK(rpdo_deadline_ms(250) == 1);
}
