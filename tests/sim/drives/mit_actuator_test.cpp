// The virtual MIT-mode actuator (sim/drives) on its own and seven of them on the
// simulated arm (sim/arm), driven by a minimal MIT master in lockstep over the
// virtual bus. All times are simulated (nanoseconds of the lockstep clock).
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "loom/platform/can/virtual_bus.hpp"
#include "loom/platform/mit/mit.hpp"
#include "loom/sim/drives/virtual_mit_actuator.hpp"
#include "loom/sim/arm/simulated_arm.hpp"
#include "recording_bus.hpp"

using namespace loom;
using namespace loom::sim;
using namespace loom::sim::drives;
using namespace loom::sim::arm;

namespace {

using simtest::RecordingBus;  // records the actuator's replies

void check_same_frame(const can::Frame& got, const can::Frame& want) {
  CHECK(got.id == want.id);
  CHECK(got.extended == want.extended);
  CHECK(got.fd == want.fd);
  REQUIRE(got.len == want.len);
  for (int i = 0; i < got.len; ++i) CHECK(got.data[i] == want.data[i]);
}

constexpr std::uint8_t motor = 5;
const mit::ModelRanges& ak80_9 = mit::ranges(mit::Model::ak80_9);

VirtualMitActuator make_actuator(Scalar timeout_kd = 0) {
  VirtualMitConfig c;
  c.motor_id = motor;
  c.reply_can_id = 0;
  c.model = mit::Model::ak80_9;
  c.timeout_kd_Nms_per_rad = timeout_kd;
  return VirtualMitActuator(c);
}

can::Frame command_frame(const mit::Command& c) {
  can::Frame f;
  REQUIRE(mit::encode_command(motor, ak80_9, c, f) == mit::EncodeStatus::ok);
  return f;
}

}  // namespace

TEST_CASE("MIT golden frames: replies byte for byte as the platform/mit codec encodes them") {
  VirtualMitActuator a = make_actuator();
  RecordingBus bus;
  a.power_on(0, 0);
  // Enter motor mode at rest at q = 0: the reply is sent for the special frame too.
  REQUIRE(a.on_frame(mit::encode_special(motor, mit::SpecialCommand::enter_motor_mode), 0, bus, 0, 0));
  CHECK(a.motor_mode());
  REQUIRE(bus.sent.size() == 1);
  // Hand-computed for AK80-9 (P +-12.5, V +-50, T +-18): p = round(12.5 * 65535 / 25) = 0x8000,
  // v = round(50 * 4095 / 100) = 0x800, t = round(18 * 4095 / 36) = 0x800 -> 05 80 00 80 08 00 on ID 0.
  const std::array<std::uint8_t, 6> golden{0x05, 0x80, 0x00, 0x80, 0x08, 0x00};
  CHECK(bus.sent[0].id == 0);
  REQUIRE(bus.sent[0].len == 6);
  for (int i = 0; i < 6; ++i) CHECK(bus.sent[0].data[i] == golden[i]);

  // A command at a moving state: the reply carries the state at reception and the
  // torque of the last substep; the command takes effect for the next torque().
  const mit::Command cmd{0.5, 1.0, 40.0, 2.5, 3.0};  // 8 + 3 + 3 = 14 Nm: inside +-18
  const Scalar q = 0.3, qd = -0.2;
  REQUIRE(a.on_frame(command_frame(cmd), 1'000'000, bus, q, qd));
  REQUIRE(bus.sent.size() == 2);
  can::Frame want;
  REQUIRE(mit::encode_reply(0, motor, ak80_9, mit::Reply{motor, q, qd, 0, 0, {}}, want) ==
          mit::EncodeStatus::ok);
  check_same_frame(bus.sent[1], want);
  // The actuator holds exactly what the codec decodes from the wire (12/16-bit quantised).
  mit::CommandKind kind{};
  mit::Command wire;
  REQUIRE(mit::decode_command(command_frame(cmd), motor, ak80_9, kind, wire) == mit::FrameStatus::ok);
  CHECK(a.command().position_rad == wire.position_rad);
  CHECK(a.command().kp == wire.kp);
  CHECK(a.command().kd == wire.kd);
  CHECK(a.command().torque_Nm == wire.torque_Nm);
  const Scalar tau = a.torque(q, qd, 1'000'000);
  const Scalar expected =
      wire.kp * (wire.position_rad - q) + wire.kd * (wire.velocity_rad_s - qd) + wire.torque_Nm;
  CHECK(tau == doctest::Approx(expected).epsilon(1e-12));
  CHECK(std::abs(tau) < 18.0);
  // Next reply: the applied torque is in the current field.
  REQUIRE(a.on_frame(command_frame(cmd), 2'000'000, bus, 0.31, -0.1));
  REQUIRE(mit::encode_reply(0, motor, ak80_9, mit::Reply{motor, 0.31, -0.1, tau, 0, {}}, want) ==
          mit::EncodeStatus::ok);
  check_same_frame(bus.sent[2], want);
  mit::Reply back;
  REQUIRE(mit::decode_reply(bus.sent[2], 0, motor, ak80_9, back) == mit::FrameStatus::ok);
  CHECK(back.torque_Nm == doctest::Approx(tau).epsilon(0.01));  // 12 bits over 36 Nm: 8.8 mNm steps

  // Saturation: a stiff command far from the joint is limited to the model's +-18 Nm.
  a.on_frame(command_frame({5.0, 0, 500.0, 0, 0}), 3'000'000, bus, 0, 0);
  CHECK(a.torque(0, 0, 3'000'000) == doctest::Approx(18.0));

  // Not for this motor, wrong length, FD, RTR: ignored, no reply.
  const std::size_t before = bus.sent.size();
  can::Frame other = command_frame(cmd);
  other.id = motor + 1;
  CHECK_FALSE(a.on_frame(other, 4'000'000, bus, 0, 0));
  can::Frame shorter = command_frame(cmd);
  shorter.len = 7;
  CHECK_FALSE(a.on_frame(shorter, 4'000'000, bus, 0, 0));
  can::Frame fd = command_frame(cmd);
  fd.fd = true;
  CHECK_FALSE(a.on_frame(fd, 4'000'000, bus, 0, 0));
  CHECK(bus.sent.size() == before);

  // Exit motor mode: zero torque; set zero is honoured outside motor mode only.
  REQUIRE(a.on_frame(mit::encode_special(motor, mit::SpecialCommand::exit_motor_mode), 5'000'000, bus, 0, 0));
  CHECK_FALSE(a.motor_mode());
  CHECK(a.torque(0.2, 0, 5'000'000) == 0);
  REQUIRE(a.on_frame(mit::encode_special(motor, mit::SpecialCommand::set_zero), 6'000'000, bus, 0.25, 0));
  CHECK(a.zero_offset_rad() == 0.25);
  REQUIRE(
      a.on_frame(mit::encode_special(motor, mit::SpecialCommand::enter_motor_mode), 7'000'000, bus, 0.25, 0));
  REQUIRE(mit::encode_reply(0, motor, ak80_9, mit::Reply{motor, 0.0, 0.0, 0.0, 0, {}}, want) ==
          mit::EncodeStatus::ok);
  check_same_frame(bus.sent.back(), want);  // position now relative to the new zero
  REQUIRE(a.on_frame(mit::encode_special(motor, mit::SpecialCommand::set_zero), 8'000'000, bus, 0.5, 0));
  CHECK(a.zero_offset_rad() == 0.25);  // ignored in motor mode
}

TEST_CASE(
    "MIT watchdog: zero torque once the last command is more than 25 ms old, not before; not latching") {
  VirtualMitActuator a = make_actuator();
  RecordingBus bus;
  a.power_on(0, 0);
  a.on_frame(mit::encode_special(motor, mit::SpecialCommand::enter_motor_mode), 0, bus, 0, 0);
  const std::uint64_t t_cmd = 3'000'000;
  a.on_frame(command_frame({0, 0, 0, 0, 5.0}), t_cmd, bus, 0, 0);
  const Scalar commanded = a.command().torque_Nm;  // 5 Nm as quantised on the wire
  CHECK(commanded == doctest::Approx(5.0).epsilon(0.002));
  // Every 100 us substep from the command to 30 ms after it.
  std::uint64_t first_zero = 0;
  for (std::uint64_t dt = 0; dt <= 30'000'000; dt += 100'000) {
    const Scalar tau = a.torque(0, 0.1, t_cmd + dt);
    if (dt <= 25'000'000) {
      CHECK(tau == commanded);
      CHECK_FALSE(a.timed_out(t_cmd + dt));
    } else {
      CHECK(tau == 0);
      if (first_zero == 0) first_zero = dt;
    }
  }
  CHECK(first_zero == 25'100'000);
  CHECK(a.watchdog_trips() == 1);
  CHECK(a.watchdog_fired_ns() == t_cmd + 25'100'000);
  CHECK(mit_command_timeout_ns == 25'000'000);
  // The next command is obeyed again (the firmware clears its counter on each command).
  a.on_frame(command_frame({0, 0, 0, 0, 5.0}), t_cmd + 40'000'000, bus, 0, 0);
  CHECK(a.torque(0, 0, t_cmd + 40'000'000) == commanded);
  CHECK(a.watchdog_trips() == 1);

  // Option: damping instead of zero torque.
  VirtualMitActuator d = make_actuator(2.0);
  d.power_on(0, 0);
  d.on_frame(mit::encode_special(motor, mit::SpecialCommand::enter_motor_mode), 0, bus, 0, 0);
  d.on_frame(command_frame({0, 0, 0, 0, 5.0}), 0, bus, 0, 0);
  CHECK(d.torque(0, 0.5, 25'000'000) == commanded);
  CHECK(d.torque(0, 0.5, 25'000'001) == doctest::Approx(-1.0));
}

namespace {

using TestBus = can::VirtualBus<2, 64, 256>;

// A minimal MIT master: one command (or special frame) per joint per cycle, replies decoded.
class MitLockstep {
 public:
  explicit MitLockstep(const SimulatedArmConfig& config) : config_(config) {
    can::VirtualBusConfig bc;
    bc.timed = false;
    for (auto& b : buses_) b = std::make_unique<TestBus>(bc);
    std::array<can::Bus*, 2> endpoints{&buses_[0]->node(1), &buses_[1]->node(1)};
    arm_ = std::make_unique<SimulatedArm>(config, endpoints);
    arm_->power_on();
  }
  SimulatedArm& arm() { return *arm_; }
  const mit::ModelRanges& ranges(int j) const { return mit::ranges(config_.buses.joints[j].mit_model); }
  can::Bus& master(int j) { return buses_[config_.buses.joints[j].bus]->node(0); }

  bool special(mit::SpecialCommand s) {
    for (int j = 0; j < 7; ++j) master(j).send(mit::encode_special(config_.buses.joints[j].mit_motor_id, s));
    return exchange();
  }
  bool command(const std::array<mit::Command, 7>& c) {
    for (int j = 0; j < 7; ++j) {
      can::Frame f;
      if (mit::encode_command(config_.buses.joints[j].mit_motor_id, ranges(j), c[j], f) == mit::EncodeStatus::non_finite)
        return false;  // no frame built
      master(j).send(f);
    }
    return exchange();
  }
  /// Only a SYNC on both buses: simulated time passes, nobody is commanded.
  bool sync_only() {
    for (auto& b : buses_) b->node(0).send(can::make_frame(0x080, {}));
    return exchange();
  }
  bool exchange() {
    for (auto& b : buses_) b->run_until_idle();
    const bool advanced = arm_->step_cycle();
    for (auto& b : buses_) b->run_until_idle();
    std::array<can::Frame, 64> f;
    for (auto& b : buses_)
      for (std::size_t n; (n = b->node(0).receive(f)) > 0;)
        for (std::size_t k = 0; k < n; ++k)
          for (int j = 0; j < 7; ++j) {
            mit::Reply r;
            if (mit::decode_reply(f[k], config_.buses.joints[j].mit_reply_can_id,
                                  config_.buses.joints[j].mit_motor_id, ranges(j),
                                  r) == mit::FrameStatus::ok) {
              reply[j] = r;
              ++replies;
            }
          }
    return advanced;
  }
  std::array<mit::Reply, 7> reply{};
  int replies = 0;

 private:
  SimulatedArmConfig config_;
  std::array<std::unique_ptr<TestBus>, 2> buses_;
  std::unique_ptr<SimulatedArm> arm_;
};

SimulatedArmConfig mit_config() {
  SimulatedArmConfig c;
  c.buses = controller::make_panda_config(2, false, busplan::Protocol::mit);
  // Joints 1-4 carry the arm: AK10-9 (+-65 Nm); the wrist AK80-9 (+-18 Nm).
  for (int j = 0; j < 4; ++j) c.buses.joints[j].mit_model = mit::Model::ak10_9;
  return c;
}

}  // namespace

TEST_CASE("MIT lockstep: time advances once every actuator of a bus got its frame, or on SYNC") {
  MitLockstep h(mit_config());
  const std::uint64_t t0 = h.arm().time_ns();
  // Only joints 1-3 of bus 0 (joints 1-4) addressed: no advance.
  for (int j = 0; j < 3; ++j)
    h.master(j).send(
        mit::encode_special(static_cast<std::uint8_t>(j + 1), mit::SpecialCommand::enter_motor_mode));
  CHECK_FALSE(h.exchange());
  CHECK(h.arm().time_ns() == t0);
  CHECK(h.replies == 3);
  CHECK(h.special(mit::SpecialCommand::enter_motor_mode));
  CHECK(h.arm().time_ns() == t0 + 1'000'000);
  CHECK(h.replies == 10);
  CHECK(h.sync_only());
  CHECK(h.arm().time_ns() == t0 + 2'000'000);
  CHECK(h.replies == 10);  // SYNC is not addressed to any motor
}

TEST_CASE("MIT lockstep: a master with gravity feed-forward drives the seven actuators to a target") {
  SimulatedArmConfig config = mit_config();
  MitLockstep h(config);
  dynamics::Model model = dynamics::make_model(config.model);
  dynamics::Data data;
  h.special(mit::SpecialCommand::enter_motor_mode);
  for (int j = 0; j < 7; ++j) CHECK(h.arm().mit_actuator(j).motor_mode());
  dynamics::JointVector start;
  for (int j = 0; j < 7; ++j) start[j] = h.reply[j].position_rad;
  CHECK((start - h.arm().state().q).cwiseAbs().maxCoeff() < 4e-4);  // 16 bits over 25 rad
  const dynamics::JointVector delta = (dynamics::JointVector() << 0.3, 0.2, -0.3, 0.25, 0.4, -0.3, 0.5).finished();
  const dynamics::JointVector target = start + delta;
  const std::array<Scalar, 7> kp{400, 400, 400, 400, 60, 60, 30}, kd{5, 5, 5, 5, 1, 1, 0.5};
  double worst = 0;
  for (int k = 0; k < 3000; ++k) {  // 1.5 s smooth step, then 1.5 s holding
    const double s = std::min(1.0, k / 1500.0);
    const double blend = 3 * s * s - 2 * s * s * s, rate = 6 * s * (1 - s) / 1.5;
    dynamics::JointVector q_meas, zero = dynamics::JointVector::Zero();
    for (int j = 0; j < 7; ++j) q_meas[j] = h.reply[j].position_rad;
    rnea(model, data, q_meas, zero, zero);  // gravity at the measured posture
    std::array<mit::Command, 7> c;
    for (int j = 0; j < 7; ++j)
      c[j] = {start[j] + blend * delta[j], rate * delta[j], kp[j], kd[j], data.tau[j]};
    REQUIRE(h.command(c));
    const dynamics::JointVector ref = start + blend * delta;
    worst = std::max(worst, (h.arm().state().q - ref).cwiseAbs().maxCoeff());
  }
  const double final_error = (h.arm().state().q - target).cwiseAbs().maxCoeff();
  MESSAGE("MIT master: max tracking error " << worst << " rad, final " << final_error << " rad");
  CHECK(worst < 0.01);
  CHECK(final_error < 0.002);  // the wire's position step is 25 rad / 65535 = 0.38 mrad
  for (int j = 0; j < 7; ++j) CHECK(h.arm().mit_actuator(j).watchdog_trips() == 0);
}

TEST_CASE(
    "MIT lockstep: when the master stops commanding, every joint goes torque-free 25 ms after its last "
    "command") {
  SimulatedArmConfig config = mit_config();
  MitLockstep h(config);
  dynamics::Model model = dynamics::make_model(config.model);
  dynamics::Data data;
  h.special(mit::SpecialCommand::enter_motor_mode);
  const dynamics::JointVector hold = h.arm().state().q;
  std::uint64_t last_command_ns = 0;
  for (int k = 0; k < 50; ++k) {
    rnea(model, data, hold, dynamics::JointVector::Zero(), dynamics::JointVector::Zero());
    std::array<mit::Command, 7> c;
    for (int j = 0; j < 7; ++j) c[j] = {hold[j], 0, 200, 2, data.tau[j]};
    last_command_ns = h.arm().time_ns();
    h.command(c);
  }
  const dynamics::JointVector q_stop = h.arm().state().q;
  // Silent master: SYNC only. Each cycle is 10 substeps of 100 us; applied_torque() is the last one.
  for (int k = 0; k < 100; ++k) {
    h.sync_only();
    const std::uint64_t last_substep = h.arm().time_ns() - 100'000;
    const bool expired = last_substep - last_command_ns > 25'000'000;
    for (int j = 0; j < 7; ++j) {
      if (expired)
        CHECK(h.arm().applied_torque()[j] == 0);
      else
        CHECK(h.arm().applied_torque()[j] != 0);
    }
  }
  for (int j = 0; j < 7; ++j) {
    CHECK(h.arm().mit_actuator(j).watchdog_trips() == 1);
    CHECK(h.arm().mit_actuator(j).watchdog_fired_ns() == last_command_ns + 25'100'000);
  }
  // Torque-free under gravity: the arm falls.
  CHECK((h.arm().state().q - q_stop).cwiseAbs().maxCoeff() > 0.005);
}

TEST_CASE(
    "MIT fault injection: an injected fault leaves motor mode (zero torque); frozen feedback freezes the "
    "replies") {
  SimulatedArmConfig config = mit_config();
  MitLockstep h(config);
  h.arm().fault_injection(2).fault_at_ns = 10'000'000;
  h.arm().fault_injection(4).freeze_at_ns = 5'000'000;
  h.special(mit::SpecialCommand::enter_motor_mode);
  const dynamics::JointVector hold = h.arm().state().q;
  Scalar frozen = 0;
  for (int k = 0; k < 40; ++k) {
    std::array<mit::Command, 7> c;
    for (int j = 0; j < 7; ++j) c[j] = {hold[j], 0, 200, 2, 0};
    c[4].position_rad = hold[4] + 0.1;  // joint 5 moves: its true position changes, its reply must not
    const std::uint64_t t = h.arm().time_ns();
    h.command(c);
    if (t == 5'000'000) frozen = h.reply[4].position_rad;
    if (t > 5'000'000) CHECK(h.reply[4].position_rad == frozen);
    if (t > 10'000'000) {
      CHECK_FALSE(h.arm().mit_actuator(2).motor_mode());
      CHECK(h.arm().applied_torque()[2] == 0);
      CHECK(std::abs(h.reply[2].torque_Nm) < 0.02);  // 0 Nm on the wire: 130 Nm / 4095 steps
    }
  }
  CHECK(std::abs(h.arm().state().q[4] - frozen) > 0.01);
  for (int j : {0, 1, 3, 4, 5, 6}) CHECK(h.arm().mit_actuator(j).motor_mode());
  // Entering motor mode again recovers the joint.
  h.special(mit::SpecialCommand::enter_motor_mode);
  CHECK(h.arm().mit_actuator(2).motor_mode());
}
