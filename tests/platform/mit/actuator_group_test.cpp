// The MIT-mode actuator group alone: a master built from it brings two actuators
// (written with the motor-side codec: answer every frame with the state, enter
// motor mode, take commands) on a virtual bus into motor mode and commands them;
// a silent one is retried and named; the receive filter; the hold after stop.
#include "loom/platform/mit/actuator_group.hpp"

#include <doctest/doctest.h>

#include <array>
#include <cstdint>
#include <limits>

#include "loom/platform/can/virtual_bus.hpp"

using namespace loom;
using namespace loom::mit;

namespace {
constexpr std::uint64_t period_ns = 1'000'000;

/// A motor that answers as Katz's firmware does: every frame to its ID gets a reply with its
/// state before the frame is acted on; in motor mode its position follows p_des exactly.
struct MiniMotor {
  std::uint8_t id = 1;
  Model model = Model::ak80_9;
  bool silent = false;
  bool motor_mode = false;
  Scalar q = Scalar(0.25);
  Command last{};
  int commands = 0;
  void handle(const can::Frame& f, can::Bus& bus) {
    {
      CommandKind kind{};
      Command c;
      if (silent || decode_command(f, id, ranges(model), kind, c) != FrameStatus::ok) return;
      Reply r;
      r.motor_id = id;
      r.position_rad = q;
      can::Frame out;
      (void)encode_reply(0, id, ranges(model), r, out);
      (void)bus.send(out);
      if (kind == CommandKind::enter_motor_mode) motor_mode = true;
      if (kind == CommandKind::command && motor_mode) {
        last = c;
        q = c.position_rad;
        ++commands;
      }
    }
  }
};

struct Rig {
  static can::VirtualBusConfig classic() {
    can::VirtualBusConfig c;
    c.fd = false;  // MIT-mode actuators are classic CAN
    return c;
  }
  can::VirtualBus<2> bus{classic()};
  can::BusSet<1> buses;
  ActuatorGroup<2, 1> group;
  std::array<MiniMotor, 2> motors{};
  std::array<Scalar, 2> q{}, qd{}, target{}, velocity{}, torque{}, sent{};
  std::uint64_t now = 0;
  Rig() {
    const std::array<can::Bus*, 1> ports{&bus.node(0)};
    REQUIRE(buses.assign(ports));
    group.attach(buses, ActuatorGroupOptions{5 * period_ns, 2, 3});
    motors[1].id = 2;
    motors[1].q = Scalar(-0.5);
    REQUIRE(group.add(ActuatorMember{1, 0, Model::ak80_9, 0, 0, 50, 1}));
    REQUIRE(group.add(ActuatorMember{2, 0, Model::ak80_9, 0, 1, 50, 1}));
  }
  EnableStatus cycle() {
    group.begin_period();
    buses.receive([this](std::size_t b, const can::Frame& f) { return group.on_frame(b, f, now); });
    group.estimate(q, qd, false);
    const EnableStatus s = group.step_bring_up(now);
    (void)group.transmit(target, velocity, torque, sent);
    bus.run_until_idle(now + period_ns);
    std::array<can::Frame, 16> rx{};
    const std::size_t n = bus.node(1).receive(rx);
    for (std::size_t i = 0; i < n; ++i)
      for (MiniMotor& m : motors) m.handle(rx[i], bus.node(1));
    now += period_ns;
    bus.advance_to(now);
    return s;
  }
};
}  // namespace

TEST_CASE("an actuator group enters motor mode on each actuator, then commands it every period") {
  static Rig rig;
  rig.group.start();
  EnableStatus s = EnableStatus::in_progress;
  int k = 0;
  for (; k < 50 && s != EnableStatus::enabled; ++k) {
    rig.target = rig.q;  // hold where they are
    s = rig.cycle();
    REQUIRE(s != EnableStatus::failed);
  }
  REQUIRE(s == EnableStatus::enabled);
  // Enter, its reply, then settle_replies (3) commands answered in a row.
  CHECK(k <= 6);
  CHECK(rig.motors[0].motor_mode);
  CHECK(rig.motors[1].motor_mode);
  CHECK(rig.q[0] == doctest::Approx(0.25).epsilon(1e-3));
  CHECK(rig.q[1] == doctest::Approx(-0.5).epsilon(1e-3));
  CHECK(rig.group.retries() == 0);
  rig.group.hand_over();
  rig.target = {Scalar(0.3), Scalar(-0.4)};
  rig.torque = {Scalar(1.5), Scalar(-2)};
  (void)rig.cycle();
  // The command as the motor decoded it: the target (16-bit position over +-12.5 rad: 0.4 mrad
  // steps), the gains, the feed-forward (12-bit torque over +-18 Nm: 9 mNm steps).
  CHECK(rig.motors[0].last.position_rad == doctest::Approx(0.3).epsilon(2e-3));
  CHECK(rig.motors[0].last.kp == doctest::Approx(50).epsilon(3e-3));  // 12 bits over 0..500: 0.12 steps
  CHECK(rig.motors[1].last.torque_Nm == doctest::Approx(-2).epsilon(1e-2));
  CHECK(rig.sent[1] == Scalar(-0.4));
  // The stop: from now on each holds the last position sent, whatever the targets say.
  rig.group.request_stop();
  rig.target = {Scalar(1), Scalar(1)};
  (void)rig.cycle();
  CHECK(rig.motors[0].last.position_rad == doctest::Approx(0.3).epsilon(2e-3));
  CHECK(rig.motors[0].last.velocity_rad_s == doctest::Approx(0).epsilon(0.05));
  CHECK(rig.group.settled());
}

TEST_CASE("a silent actuator is sent enter motor mode 1 + max_retries times, then named") {
  static Rig rig;
  rig.motors[1].silent = true;
  rig.group.start();
  EnableStatus s = EnableStatus::in_progress;
  for (int k = 0; k < 100 && s != EnableStatus::failed; ++k) s = rig.cycle();
  REQUIRE(s == EnableStatus::failed);
  const ActuatorFailure& f = rig.group.failure();
  CHECK(f.error == ActuatorError::no_reply);
  CHECK(f.member == 1);
  CHECK(f.joint == 1);
  CHECK(f.motor_id == 2);
  CHECK(f.attempts == 3);  // 1 + max_retries (2)
  CHECK(rig.group.retries() == 2);
  CHECK(rig.motors[0].motor_mode);  // the other one answered and is held
}

TEST_CASE("the receive filter: another motor's reply, a wrong ID, an FD frame and a repeat are told apart") {
  static can::VirtualBus<2> bus;
  can::BusSet<2> buses;
  const std::array<can::Bus*, 2> ports{&bus.node(0), &bus.node(1)};
  REQUIRE(buses.assign(ports));
  ActuatorGroup<2, 2> group;
  group.attach(buses);
  REQUIRE(group.add(ActuatorMember{3, 0, Model::ak10_9, 0, 5, 100, 2}));
  CHECK_FALSE(group.add(ActuatorMember{3, 0, Model::ak10_9, 0, 6, 100, 2}));  // motor 3 is taken on bus 0
  CHECK(group.add(ActuatorMember{3, 0, Model::ak10_9, 1, 6, 100, 2}));        // ... not on bus 1
  Reply r;
  r.motor_id = 3;
  r.position_rad = Scalar(1.25);
  can::Frame reply;
  REQUIRE(encode_reply(0, 3, ranges(Model::ak10_9), r, reply) == EncodeStatus::ok);
  // "Enter motor mode" to both: each may answer once.
  group.start();
  (void)group.step_bring_up(0);
  std::array<Scalar, 7> none{};
  (void)group.transmit(none, none, none, none);
  group.begin_period();
  CHECK(group.on_frame(0, reply, 10) == can::FrameUse::taken);
  CHECK(group.on_frame(0, reply, 11) == can::FrameUse::duplicate);
  can::Frame other = reply;
  other.data[0] = 4;  // motor 4: not in the group
  CHECK(group.on_frame(0, other, 11) == can::FrameUse::not_ours);
  can::Frame wrong_id = reply;
  wrong_id.id = 0x7;
  CHECK(group.on_frame(0, wrong_id, 11) == can::FrameUse::not_ours);
  can::Frame fd = reply;
  fd.fd = true;
  CHECK(group.on_frame(0, fd, 11) == can::FrameUse::not_ours);
  std::array<Scalar, 7> q{}, qd{};
  group.estimate(q, qd, false);
  CHECK(q[5] == doctest::Approx(1.25).epsilon(1e-3));
  CHECK(q[6] == 0);  // the bus-1 motor 3 sent nothing
}

namespace {
/// One actuator (motor 3, joint 5) on one bus, fed replies by hand: a period's receive window
/// with the frames in the order they arrive, then its transmit (the frame the next period's
/// reply answers). Brought to the point where "enter motor mode" was sent.
struct OneActuator {
  static can::VirtualBus<2>& bus() {
    static can::VirtualBus<2> b{Rig::classic()};  // (static: the frames it holds)
    return b;
  }
  can::BusSet<1> buses;
  ActuatorGroup<1, 1> group;
  std::array<Scalar, 7> q{}, qd{}, zero{}, sent{};
  supervisor::SupervisorInputs<7> in;
  std::uint64_t now = 0;

  /// `max_speed_rad_s`: the joint's velocity limit given to the group (0: none).
  explicit OneActuator(Scalar max_speed_rad_s = 0) {
    const std::array<can::Bus*, 1> ports{&bus().node(0)};
    REQUIRE(buses.assign(ports));
    ActuatorGroupOptions options;
    options.period_ns = period_ns;
    group.attach(buses, options);
    ActuatorMember m{3, 0, Model::ak10_9, 0, 5, 100, 2};
    m.max_speed_rad_s = max_speed_rad_s;
    REQUIRE(group.add(m));
    group.start();
    (void)group.step_bring_up(0);
    (void)group.transmit(zero, zero, zero, sent);
  }
  static can::Frame reply(Scalar position_rad) {
    Reply r;
    r.motor_id = 3;
    r.position_rad = position_rad;
    can::Frame f;
    REQUIRE(encode_reply(0, 3, ranges(Model::ak10_9), r, f) == EncodeStatus::ok);
    return f;
  }
  template <std::size_t K>
  std::array<can::FrameUse, K> period(const std::array<can::Frame, K>& frames) {
    now += period_ns;
    group.begin_period();
    std::array<can::FrameUse, K> use{};
    for (std::size_t k = 0; k < K; ++k) use[k] = group.on_frame(0, frames[k], now + k);
    group.estimate(q, qd, true);
    group.report_to(in);
    (void)group.transmit(zero, zero, zero, sent);
    return use;
  }
};
constexpr auto taken = can::FrameUse::taken;
constexpr auto conflict = can::FrameUse::conflict;
constexpr Scalar reply_resolution = Scalar(1e-3);  // 16 bits over the AK10-9's +-12.5 rad: 0.4 mrad
}  // namespace

TEST_CASE("a second, different reply in a period, after or before the actuator's own, is a conflict: neither used") {
  for (const bool spoof_first : {false, true}) {
    CAPTURE(spoof_first);
    OneActuator a;
    CHECK(a.period(std::array{OneActuator::reply(Scalar(1))}) == std::array{taken});
    CHECK(a.q[5] == doctest::Approx(1).epsilon(reply_resolution));
    const can::Frame own = OneActuator::reply(Scalar(1.1)), spoof = OneActuator::reply(Scalar(-2));
    CHECK(a.period(spoof_first ? std::array{spoof, own} : std::array{own, spoof}) == std::array{taken, conflict});
    CHECK(a.q[5] == doctest::Approx(1).epsilon(reply_resolution));  // neither 1.1 nor -2
    CHECK(a.in.feedback_conflict[5]);
    CHECK(a.buses.traffic(0).feedback_missing == 1);  // the period counts as without a reply
    // The next period without one: its reply is taken, nothing to report.
    CHECK(a.period(std::array{OneActuator::reply(Scalar(1.2))}) == std::array{taken});
    CHECK(a.q[5] == doctest::Approx(1.2).epsilon(reply_resolution));
    CHECK_FALSE(a.in.feedback_conflict[5]);
  }
}

TEST_CASE("a repeated reply is a duplicate, a late one is taken beside the current one, a third is a conflict") {
  OneActuator a;
  const can::Frame f = OneActuator::reply(Scalar(1));
  CHECK(a.period(std::array{f, f, f}) == std::array{taken, can::FrameUse::duplicate, can::FrameUse::duplicate});
  CHECK_FALSE(a.in.feedback_conflict[5]);
  (void)a.period(std::array<can::Frame, 0>{});  // the reply to this period's command comes late
  CHECK(a.period(std::array{OneActuator::reply(Scalar(1.05)), OneActuator::reply(Scalar(1.1))}) ==
        std::array{taken, taken});
  CHECK_FALSE(a.in.feedback_conflict[5]);
  CHECK(a.q[5] == doctest::Approx(1.1).epsilon(reply_resolution));
  CHECK(a.period(std::array{OneActuator::reply(Scalar(1.15)), OneActuator::reply(Scalar(-2))}) ==
        std::array{taken, conflict});
  CHECK(a.in.feedback_conflict[5]);
}

TEST_CASE("the replies fed to the group are the motor's frames byte by byte") {
  // AK10-9 (mit.hpp, model_table): position over +-12.5 rad in 16 bits, velocity over +-50 rad/s
  // and torque over +-65 Nm in 12 bits, each rounded. 1.521 rad (the spoof below):
  // (1.521 + 12.5) / 25 x 65535 = 36754.6 -> 36755 = 0x8F93; zero velocity and torque:
  // 2047.5 -> 2048 = 0x800 each, packed as 80 0|8 00.
  const can::Frame f = OneActuator::reply(Scalar(1.521));
  CHECK(f.id == 0);
  CHECK_FALSE(f.fd);
  REQUIRE(f.len == 6);
  const std::array<std::uint8_t, 6> golden{0x03, 0x8F, 0x93, 0x80, 0x08, 0x00};
  for (std::size_t k = 0; k < golden.size(); ++k) {
    CAPTURE(k);
    CHECK(f.data[k] == golden[k]);
  }
}

TEST_CASE(
    "after a lost reply, a spoofed reply beside the actuator's own is a conflict: no late one lies there") {
  // 2 rad/s at a 1 ms period: a late reply (at most 15 frames late) lies within 2 x 16 ms =
  // 32 mrad of the actuator's current one; the spoof is 0.5 rad off.
  OneActuator a(Scalar(2));
  // The reply to "enter motor mode", then a window's worth of commands answered on time.
  for (int k = 0; k <= static_cast<int>(ActuatorGroup<1, 1>::reply_answer_window); ++k)
    CHECK(a.period(std::array{OneActuator::reply(Scalar(1) + Scalar(0.001) * Scalar(k))}) ==
          std::array{taken});
  (void)a.period(std::array<can::Frame, 0>{});  // this command's reply is lost: one frame stays unanswered
  CHECK(a.period(std::array{OneActuator::reply(Scalar(1.02))}) == std::array{taken});
  // The spoof after the actuator's own: not taken, the period's reply unused, reported.
  const std::uint64_t missing = a.buses.traffic(0).feedback_missing;
  CHECK(a.period(std::array{OneActuator::reply(Scalar(1.021)), OneActuator::reply(Scalar(1.521))}) ==
        std::array{taken, conflict});
  CHECK(a.q[5] == doctest::Approx(1.02).epsilon(reply_resolution));
  CHECK(a.in.feedback_conflict[5]);
  CHECK(a.buses.traffic(0).feedback_missing == missing + 1);
  // Another lost reply, then the spoof before the actuator's own: the spoofed value is not kept.
  (void)a.period(std::array<can::Frame, 0>{});
  CHECK(a.period(std::array{OneActuator::reply(Scalar(1.03))}) == std::array{taken});
  CHECK(a.period(std::array{OneActuator::reply(Scalar(1.531)), OneActuator::reply(Scalar(1.031))}) ==
        std::array{taken, conflict});
  CHECK(a.q[5] == doctest::Approx(1.03).epsilon(reply_resolution));
  CHECK(a.in.feedback_conflict[5]);
  // A late reply within the joint's reach is still one: taken beside the current one.
  (void)a.period(std::array<can::Frame, 0>{});
  CHECK(a.period(std::array{OneActuator::reply(Scalar(1.04))}) == std::array{taken});
  CHECK(a.period(std::array{OneActuator::reply(Scalar(1.041)), OneActuator::reply(Scalar(1.035))}) ==
        std::array{taken, taken});
  CHECK_FALSE(a.in.feedback_conflict[5]);
}

TEST_CASE("a velocity limit that is negative or not finite is refused: the reply bound needs a real one") {
  static can::VirtualBus<2> bus;
  can::BusSet<1> buses;
  const std::array<can::Bus*, 1> ports{&bus.node(0)};
  REQUIRE(buses.assign(ports));
  ActuatorGroup<4, 1> group;
  group.attach(buses);
  ActuatorMember m{3, 0, Model::ak10_9, 0, 5, 100, 2};
  for (const Scalar bad :
       {Scalar(-1), std::numeric_limits<Scalar>::quiet_NaN(), std::numeric_limits<Scalar>::infinity()}) {
    CAPTURE(bad);
    m.max_speed_rad_s = bad;
    CHECK_FALSE(group.add(m));
  }
  CHECK(group.size() == 0);
  m.max_speed_rad_s = Scalar(2.175);
  CHECK(group.add(m));
}

TEST_CASE(
    "a late reply to an earlier \"enter motor mode\" is no conflict: the retries are further apart than "
    "periods") {
  // The first "enter motor mode" answered late, after the retry 21 ms on: the two replies were
  // sampled 21 ms apart, the joint (limp until motor mode) moving at its 2 rad/s limit, 42 mrad
  // -- beyond the 32 mrad of 16 periods, which bounds late replies only once every frame they
  // may answer went out one period after the other.
  static can::VirtualBus<2> bus{Rig::classic()};
  can::BusSet<1> buses;
  const std::array<can::Bus*, 1> ports{&bus.node(0)};
  REQUIRE(buses.assign(ports));
  ActuatorGroup<1, 1> group;
  ActuatorGroupOptions options;
  options.reply_timeout_ns = 20 * period_ns;
  options.period_ns = period_ns;
  group.attach(buses, options);
  ActuatorMember m{3, 0, Model::ak10_9, 0, 5, 100, 2};
  m.max_speed_rad_s = Scalar(2);
  REQUIRE(group.add(m));
  group.start();
  std::array<Scalar, 7> q{}, qd{}, zero{}, sent{};
  supervisor::SupervisorInputs<7> in;
  std::uint64_t now = 0;
  for (; now <= 21 * period_ns; now += period_ns) {  // enter at 0 and, unanswered, again at 21 ms
    group.begin_period();
    REQUIRE(group.step_bring_up(now) == EnableStatus::in_progress);
    (void)group.transmit(zero, zero, zero, sent);
  }
  CHECK(group.retries() == 1);
  group.begin_period();
  CHECK(group.on_frame(0, OneActuator::reply(Scalar(1)), now) == taken);
  CHECK(group.on_frame(0, OneActuator::reply(Scalar(1.042)), now + 1) == taken);
  group.estimate(q, qd, false);
  group.report_to(in);
  CHECK_FALSE(in.feedback_conflict[5]);
  CHECK(q[5] == doctest::Approx(1.042).epsilon(reply_resolution));
  CHECK(group.in_motor_mode(0));
}
