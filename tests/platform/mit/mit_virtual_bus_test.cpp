// MIT mode over the in-process virtual bus: the master enters motor mode on
// two motors, commands them, and decodes their replies; a reply from the wrong
// motor and a frame for another ID are rejected with their statuses.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "loom/platform/can/virtual_bus.hpp"
#include "loom/platform/mit/mit.hpp"

using namespace loom;
using namespace loom::mit;

namespace {
/// A motor written with the motor-side codec: it holds the commanded position once in motor mode.
struct MiniMotor {
  std::uint8_t id = 1;
  bool motor_mode = false;
  Scalar position = 0;
  void handle(can::Bus& bus, const ModelRanges& r) {
    std::array<can::Frame, 8> rx{};
    const std::size_t n = bus.receive(rx);
    for (std::size_t i = 0; i < n; ++i) {
      CommandKind kind{};
      Command c;
      if (decode_command(rx[i], id, r, kind, c) != FrameStatus::ok) continue;
      if (kind == CommandKind::enter_motor_mode) motor_mode = true;
      if (kind == CommandKind::exit_motor_mode) motor_mode = false;
      if (kind == CommandKind::set_zero) position = 0;
      if (kind == CommandKind::command && motor_mode) position = c.position_rad;
      can::Frame reply;
      if (encode_reply(0, id, r, Reply{id, position, 0, Scalar(0.5), 0, {}}, reply) == EncodeStatus::non_finite)
        continue;  // no frame built
      bus.send(reply);
    }
  }
};
}  // namespace

TEST_CASE("over the virtual bus: MIT motors enter motor mode, follow commands, replies decode to them") {
  static can::VirtualBus<3> bus;
  const ModelRanges& r = ranges(Model::ak80_9);
  MiniMotor m1{1}, m2{2};
  can::Bus& master = bus.node(0);
  REQUIRE(master.send(encode_special(1, SpecialCommand::enter_motor_mode)) == can::SendResult::sent);
  REQUIRE(master.send(encode_special(2, SpecialCommand::enter_motor_mode)) == can::SendResult::sent);
  std::uint64_t t = 0;
  std::array<can::Frame, 8> rx{};
  Reply back;
  for (int cycle = 0; cycle < 3; ++cycle) {
    bus.advance_to(t + 300'000);
    m1.handle(bus.node(1), r);
    m2.handle(bus.node(2), r);
    t += 1'000'000;
    bus.advance_to(t);
    master.receive(rx);
    can::Frame c1, c2;
    REQUIRE(encode_command(1, r, Command{Scalar(0.5), 0, 20, 1, 0}, c1) == EncodeStatus::ok);
    REQUIRE(encode_command(2, r, Command{Scalar(-2.0), 0, 20, 1, 0}, c2) == EncodeStatus::ok);
    master.send(c1);
    master.send(c2);
  }
  bus.advance_to(t + 300'000);
  m1.handle(bus.node(1), r);
  m2.handle(bus.node(2), r);
  bus.advance_to(t + 1'000'000);
  const std::size_t n = master.receive(rx);
  REQUIRE(n == 2);
  int matched = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (decode_reply(rx[i], 0, 1, r, back) == FrameStatus::ok) {
      ++matched;
      CHECK(std::abs(back.position_rad - 0.5) <= 25.0 / 65535);
    } else {
      CHECK(decode_reply(rx[i], 0, 1, r, back) == FrameStatus::node_mismatch);  // motor 2's reply
      REQUIRE(decode_reply(rx[i], 0, 2, r, back) == FrameStatus::ok);
      CHECK(std::abs(back.position_rad + 2.0) <= 25.0 / 65535);
    }
    CHECK(std::abs(back.torque_Nm - 0.5) <= 36.0 / 4095);
  }
  CHECK(matched == 1);
  CHECK(m1.motor_mode);
  CHECK(m2.motor_mode);
}
