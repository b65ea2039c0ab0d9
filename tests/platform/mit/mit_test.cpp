// MIT mode: golden command/reply frames at, inside and beyond the range limits.
#include "loom/platform/mit/mit.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <limits>

using namespace loom;
using namespace loom::mit;

namespace {
// Rounding slack of loom::Scalar arithmetic on a quantity of magnitude `scale`
// (decode is u * span / (2^n - 1) + min): a few ulps, so float builds pass too.
double slack(double scale) {
  return 8 * static_cast<double>(std::numeric_limits<Scalar>::epsilon()) * scale;
}
}  // namespace
using can::make_frame;
using can::same_on_wire;

TEST_CASE("MIT command golden frames at the lower limits, the upper limits and the centre") {
  const ModelRanges& r = ranges(Model::ak80_9);
  can::Frame f;
  REQUIRE(encode_command(1, r, Command{-12.5, -50, 0, 0, -18}, f) == EncodeStatus::ok);
  CHECK(same_on_wire(f, make_frame(0x001, {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00})));
  REQUIRE(encode_command(1, r, Command{12.5, 50, 500, 5, 18}, f) == EncodeStatus::ok);
  CHECK(same_on_wire(f, make_frame(0x001, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF})));
  // Centre: p = 0 -> round(32767.5) = 32768 (0x8000); v, t = 0 -> round(2047.5) = 2048 (0x800);
  // kp = 250 -> 0x800, kd = 2.5 -> 0x800.
  REQUIRE(encode_command(7, r, Command{0, 0, 250, 2.5, 0}, f) == EncodeStatus::ok);
  CHECK(same_on_wire(f, make_frame(0x007, {0x80, 0x00, 0x80, 0x08, 0x00, 0x80, 0x08, 0x00})));
}

TEST_CASE("MIT command bit fields are packed big-endian as the MIT protocol lays them out") {
  const can::Frame f = pack_command(0x10, RawCommand{0x1234, 0xABC, 0xDEF, 0x123, 0x456});
  CHECK(same_on_wire(f, make_frame(0x010, {0x12, 0x34, 0xAB, 0xCD, 0xEF, 0x12, 0x34, 0x56})));
  const RawCommand back = unpack_command(f);
  CHECK(back.position == 0x1234);
  CHECK(back.velocity == 0xABC);
  CHECK(back.kp == 0xDEF);
  CHECK(back.kd == 0x123);
  CHECK(back.torque == 0x456);
}

TEST_CASE("MIT values beyond the limits are clamped and flagged; NaN builds no frame") {
  const ModelRanges& r = ranges(Model::ak80_9);
  can::Frame f;
  CHECK(encode_command(1, r, Command{100, -1000, 1e6, -1, 1e3}, f) == EncodeStatus::clamped);
  CHECK(same_on_wire(f, make_frame(0x001, {0xFF, 0xFF, 0x00, 0x0F, 0xFF, 0x00, 0x0F, 0xFF})));
  CHECK(encode_command(1, r, Command{0, 0, 0, 0, std::numeric_limits<Scalar>::quiet_NaN()}, f) ==
        EncodeStatus::non_finite);
  CHECK(f.len == 0);
  CHECK(encode_command(1, r, Command{std::numeric_limits<Scalar>::infinity(), 0, 0, 0, 0}, f) ==
        EncodeStatus::non_finite);
}

TEST_CASE("MIT encode/decode round trip inside the range is within half a quantisation step") {
  const ModelRanges& r = ranges(Model::ak10_9);
  const Command c{1.2345, -12.3, 123.4, 1.234, 30.5};
  can::Frame f;
  REQUIRE(encode_command(3, r, c, f) == EncodeStatus::ok);
  CommandKind kind{};
  Command d;
  REQUIRE(decode_command(f, 3, r, kind, d) == FrameStatus::ok);
  CHECK(kind == CommandKind::command);
  CHECK(std::abs(d.position_rad - c.position_rad) <= 0.5 * 25.0 / 65535 + slack(12.5));
  CHECK(std::abs(d.velocity_rad_s - c.velocity_rad_s) <= 0.5 * 100.0 / 4095 + slack(50));
  CHECK(std::abs(d.kp - c.kp) <= 0.5 * 500.0 / 4095 + slack(500));
  CHECK(std::abs(d.kd - c.kd) <= 0.5 * 5.0 / 4095 + slack(5));
  CHECK(std::abs(d.torque_Nm - c.torque_Nm) <= 0.5 * 130.0 / 4095 + slack(65));
}

TEST_CASE("MIT special frames: enter, exit, zero; recognised by the motor side") {
  CHECK(same_on_wire(encode_special(2, SpecialCommand::enter_motor_mode),
                     make_frame(0x002, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC})));
  CHECK(same_on_wire(encode_special(2, SpecialCommand::exit_motor_mode),
                     make_frame(0x002, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFD})));
  CHECK(same_on_wire(encode_special(2, SpecialCommand::set_zero),
                     make_frame(0x002, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE})));
  const ModelRanges& r = ranges(Model::mini_cheetah);
  CommandKind k{};
  Command c;
  REQUIRE(decode_command(encode_special(2, SpecialCommand::enter_motor_mode), 2, r, k, c) == FrameStatus::ok);
  CHECK(k == CommandKind::enter_motor_mode);
  REQUIRE(decode_command(encode_special(2, SpecialCommand::exit_motor_mode), 2, r, k, c) == FrameStatus::ok);
  CHECK(k == CommandKind::exit_motor_mode);
  REQUIRE(decode_command(encode_special(2, SpecialCommand::set_zero), 2, r, k, c) == FrameStatus::ok);
  CHECK(k == CommandKind::set_zero);
  // All 0xFF with 0xFF last is an ordinary command at the upper limits.
  REQUIRE(decode_command(make_frame(2, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}), 2, r, k, c) ==
          FrameStatus::ok);
  CHECK(k == CommandKind::command);
  CHECK(std::abs(c.torque_Nm - 18.0) <= slack(18));
}

TEST_CASE("MIT reply golden frames at, inside and beyond the limits, and their decoding") {
  const ModelRanges& r = ranges(Model::ak80_9);
  can::Frame f;
  Reply lo{1, -12.5, -50, -18, 0, {}};
  REQUIRE(encode_reply(0, 1, r, lo, f) == EncodeStatus::ok);
  CHECK(same_on_wire(f, make_frame(0x000, {0x01, 0x00, 0x00, 0x00, 0x00, 0x00})));
  Reply hi{1, 12.5, 50, 18, 2, {0x28, 0x00}};
  REQUIRE(encode_reply(0, 1, r, hi, f) == EncodeStatus::ok);
  CHECK(same_on_wire(f, make_frame(0x000, {0x01, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x28, 0x00})));
  Reply beyond{1, -100, 99, 0, 0, {}};
  REQUIRE(encode_reply(0, 1, r, beyond, f) == EncodeStatus::clamped);
  CHECK(same_on_wire(f, make_frame(0x000, {0x01, 0x00, 0x00, 0xFF, 0xF8, 0x00})));
  Reply d;
  REQUIRE(decode_reply(f, 0, 1, r, d) == FrameStatus::ok);
  CHECK(d.position_rad == doctest::Approx(-12.5));
  CHECK(d.velocity_rad_s == doctest::Approx(50));
  CHECK(std::abs(d.torque_Nm) <= 0.5 * 36.0 / 4095 + slack(18));
  // Inside: a value on the grid decodes exactly to itself.
  REQUIRE(decode_reply(make_frame(0, {0x01, 0x80, 0x00, 0x80, 0x08, 0x00, 0x19, 0x00}), 0, 1, r, d) ==
          FrameStatus::ok);
  CHECK(std::abs(d.position_rad - (32768 * 25.0 / 65535 - 12.5)) <= slack(12.5));
  CHECK(d.vendor_count == 2);
  CHECK(d.vendor[0] == 0x19);
}

TEST_CASE("MIT decoders reject malformed frames with a status") {
  const ModelRanges& r = ranges(Model::ak80_9);
  Reply d;
  CHECK(decode_reply(make_frame(0, {0x01, 0, 0, 0, 0}), 0, 1, r, d) == FrameStatus::wrong_length);
  CHECK(decode_reply(make_frame(0, {0x02, 0, 0, 0, 0, 0}), 0, 1, r, d) == FrameStatus::node_mismatch);
  CHECK(decode_reply(make_frame(5, {0x01, 0, 0, 0, 0, 0}), 0, 1, r, d) == FrameStatus::unexpected_id);
  auto rtr = make_frame(0, {0x01, 0, 0, 0, 0, 0});
  rtr.rtr = true;
  CHECK(decode_reply(rtr, 0, 1, r, d) == FrameStatus::rtr);
  auto fd = make_frame(0, {0x01, 0, 0, 0, 0, 0});
  fd.fd = true;
  CHECK(decode_reply(fd, 0, 1, r, d) == FrameStatus::fd_not_expected);
  CommandKind k{};
  Command c;
  CHECK(decode_command(make_frame(1, {0, 0, 0, 0, 0, 0, 0}), 1, r, k, c) == FrameStatus::wrong_length);
  CHECK(decode_command(make_frame(2, {0, 0, 0, 0, 0, 0, 0, 0}), 1, r, k, c) == FrameStatus::unexpected_id);
  CHECK(decode_command(make_frame(1, {0, 0, 0, 0, 0, 0, 0, 0}, true), 1, r, k, c) ==
        FrameStatus::extended_id);
}

TEST_CASE("a broken range (max <= min) encodes the lowest code and is flagged, never undefined") {
  bool clamped = false;
  CHECK(float_to_uint(Scalar(1), Range{2, 2}, 12, clamped) == 0);
  CHECK(clamped);
}

TEST_CASE("every MIT model has a usable range table") {
  for (std::size_t i = 0; i < model_table.size(); ++i) {
    const ModelRanges& m = model_table[i];
    CHECK(m.position.max > m.position.min);
    CHECK(m.velocity.max > m.velocity.min);
    CHECK(m.kp.max > m.kp.min);
    CHECK(m.kd.max > m.kd.min);
    CHECK(m.torque.max > m.torque.min);
  }
  CHECK(ranges(Model::ak80_64).torque.max == doctest::Approx(144));
}
