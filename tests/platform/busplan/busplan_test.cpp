// Bus plan: worst-case frame bit counts, per-bus utilisation, refusal above the limit
// (on a small robot of the test's own; the Panda's plan: tests/platform/controller).
#include "loom/platform/busplan/busplan.hpp"

#include <doctest/doctest.h>

#include "loom/platform/busplan/joint_config.hpp"

using namespace loom;
using namespace loom::busplan;

TEST_CASE("classic frame bit counts: 8 data bytes take 111 bits unstuffed and 135 worst case") {
  CHECK(classic_frame_bits_unstuffed(8) == 111);
  CHECK(classic_frame_bits_worst(8) == 135);
  CHECK(classic_frame_bits_worst(0) == 55);
  CHECK(classic_frame_bits_worst(6) == 115);
  CHECK(classic_frame_bits_worst(8, true) == 160);  // 29-bit ID: 54 + 64 + 13 + 29
}

TEST_CASE("FD frame bits: nominal and data phase, CRC-17 up to 16 bytes and CRC-21 above") {
  const FdFrameBits b12 = fd_frame_bits_worst(12);
  CHECK(b12.nominal == 33);  // 17 arbitration + 4 stuff + 12 tail
  CHECK(b12.data == 5 + 96 + 25 + 4 + 6 + 17 + 1);
  const FdFrameBits b20 = fd_frame_bits_worst(20);
  CHECK(b20.data == 5 + 160 + 41 + 4 + 7 + 21 + 1);
  BusConfig fd{"x", 1'000'000, 5'000'000, true};
  CHECK(frame_time_ns(FrameSpec{12, true, true}, fd) == 33'000 + 154 * 200);
  CHECK(frame_time_ns(FrameSpec{12, true, false}, fd) == (33 + 154) * 1000);  // no BRS
  CHECK(frame_time_ns(FrameSpec{8, false, false}, fd) == 135'000);
}

// A robot of this test's own: four CiA 402 FD joints, two on each of two FD buses.
static RobotBusConfig<4, 2> two_bus_robot() {
  RobotBusConfig<4, 2> c;
  c.bus_count = 2;
  c.buses[0] = BusConfig{"a", 1'000'000, 5'000'000, true};
  c.buses[1] = BusConfig{"b", 1'000'000, 5'000'000, true};
  c.joint_count = 4;
  for (std::size_t j = 0; j < 4; ++j) {
    c.joints[j].bus = static_cast<std::uint8_t>(j / 2);
    c.joints[j].drive.node_id = static_cast<std::uint8_t>(j + 1);
    c.joints[j].drive.fd = true;
  }
  return c;
}

TEST_CASE("a plan's load per bus: two FD joints and SYNC take 28.6 % of a 1 ms cycle") {
  const auto p = compute_plan(two_bus_robot());
  REQUIRE(p.fits());
  CHECK(p.buses[0].frames_per_cycle == 5);  // 2 x (RPDO + TPDO) + SYNC
  // RPDO 6 bytes FD: 33 us + 94 bits at 5 Mbit/s; TPDO 12 bytes: 33 us + 154 bits; SYNC 55 us.
  CHECK(p.buses[0].busy_ns == 2 * (33'000 + 94 * 200 + 33'000 + 154 * 200) + 55'000);
  CHECK(p.buses[1].busy_ns == p.buses[0].busy_ns);
}

TEST_CASE("the limit is configurable and plans with bad assignments are refused with their reason") {
  CHECK_FALSE(compute_plan(two_bus_robot(), Scalar(0.2)).fits());
  CHECK(compute_plan(two_bus_robot(), Scalar(0.2)).offending_bus == 0);
  auto c = two_bus_robot();
  c.joints[3].bus = 3;
  CHECK(compute_plan(c).status == PlanStatus::joint_on_missing_bus);
  CHECK(compute_plan(c).offending_joint == 3);
  c = two_bus_robot();
  c.buses[1].fd = false;
  CHECK(compute_plan(c).status == PlanStatus::fd_joint_on_classic_bus);
  c = two_bus_robot();
  c.buses[0].bitrate = 0;
  CHECK(compute_plan(c).status == PlanStatus::invalid_bitrate);
  c = two_bus_robot();
  c.cycle_ns = 0;
  CHECK(compute_plan(c).status == PlanStatus::invalid_cycle);
  c.bus_count = 0;
  CHECK(compute_plan(c).status == PlanStatus::no_buses);
}

TEST_CASE("the SYNC counter adds one byte to the SYNC frame") {
  auto c = two_bus_robot();
  const auto base = compute_plan(c);
  c.sync_counter = true;
  const auto counted = compute_plan(c);
  CHECK(counted.buses[0].busy_ns - base.buses[0].busy_ns ==
        (classic_frame_bits_worst(1) - classic_frame_bits_worst(0)) * 1000);
}
