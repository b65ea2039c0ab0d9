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

// A robot of this test's own: four CiA 402 FD joints, two on each of two FD buses, each drive with
// the default producer heartbeat (20 ms).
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

TEST_CASE("a plan's load per bus: two FD joints, SYNC and their heartbeats take 29.3 % of a 1 ms cycle") {
  const auto p = compute_plan(two_bus_robot());
  REQUIRE(p.fits());
  CHECK(p.buses[0].frames_per_cycle == 5);  // 2 x (RPDO + TPDO) + SYNC
  // RPDO 6 bytes FD: 33 us + 94 bits at 5 Mbit/s; TPDO 12 bytes: 33 us + 154 bits; SYNC 55 us;
  // each drive's heartbeat (classic, 1 byte: 65 us) every 20 ms: 3.25 us per 1 ms cycle.
  CHECK(p.buses[0].busy_ns == 2 * (33'000 + 94 * 200 + 33'000 + 154 * 200) + 55'000 + 2 * 3'250);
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

TEST_CASE("the SYNC counter adds one byte to the SYNC frame, and to each RPDO1 that mirrors it") {
  auto c = two_bus_robot();
  const auto base = compute_plan(c);
  c.sync_counter = true;  // the SYNC counter alone
  const auto counted = compute_plan(c);
  const std::uint64_t sync_byte = (classic_frame_bits_worst(1) - classic_frame_bits_worst(0)) * 1000;
  CHECK(counted.buses[0].busy_ns - base.buses[0].busy_ns == sync_byte);
  // Set-points with the counter (RPDO1 FD 6 -> 7 bytes: 10 more data-phase bits, 2 us at
  // 5 Mbit/s), and the SYNC with it even where the plan's flag says nothing.
  auto mirrored = two_bus_robot();
  for (std::size_t j = 0; j < mirrored.joint_count; ++j) mirrored.joints[j].drive.sync_counter_overflow = 240;
  const auto m = compute_plan(mirrored);
  CHECK(m.buses[0].busy_ns - base.buses[0].busy_ns == sync_byte + 2 * 2'000);
  CHECK(m.buses[1].busy_ns - base.buses[1].busy_ns == sync_byte + 2 * 2'000);
  // without_setpoint_counter() takes both away again.
  const auto plain = without_setpoint_counter(mirrored);
  CHECK_FALSE(plain.sync_counter);
  CHECK(plain.joints[0].drive.sync_counter_overflow == 0);
  CHECK(compute_plan(plain).buses[0].busy_ns == base.buses[0].busy_ns);
}

TEST_CASE("the drives' heartbeats (0x1017) count, averaged over the cycle, and all at once in the peak cycle") {
  // Heartbeat: a classic frame with 1 data byte, 65 bits worst case at the nominal 1 Mbit/s.
  CHECK(classic_frame_bits_worst(1) == 65);
  const BusConfig fd{"x", 1'000'000, 5'000'000, true};
  CHECK(heartbeat_ns_per_cycle(20, 1'000'000, fd) == 3'250);
  CHECK(heartbeat_ns_per_cycle(0, 1'000'000, fd) == 0);
  CHECK(heartbeat_ns_per_cycle(20, 10'000'000, fd) == 32'500);  // 10 ms cycle: half a beat per cycle
  CHECK(heartbeat_ns_per_cycle(3, 1'000'000, fd) == 21'667);    // rounded up
  auto c = two_bus_robot();
  const auto with = compute_plan(c);
  for (std::size_t j = 0; j < c.joint_count; ++j) c.joints[j].drive.heartbeat_ms = 0;
  const auto without = compute_plan(c);
  REQUIRE(with.fits());
  CHECK(with.buses[0].heartbeat_producers == 2);
  CHECK(without.buses[0].heartbeat_producers == 0);
  CHECK(without.buses[0].heartbeat_ns == 0);
  CHECK(with.buses[0].heartbeat_ns == 6'500);
  CHECK(with.buses[0].busy_ns - without.buses[0].busy_ns == 6'500);
  // Heartbeats are not cyclic frames; a cycle with all of them adds one 65 us frame per drive.
  CHECK(with.buses[0].frames_per_cycle == without.buses[0].frames_per_cycle);
  CHECK(with.buses[0].peak_cycle_ns == without.buses[0].busy_ns + 2 * 65'000);
  CHECK(without.buses[0].peak_cycle_ns == without.buses[0].busy_ns);
  // MIT actuators send no heartbeat.
  auto mit = two_bus_robot();
  for (std::size_t j = 0; j < mit.joint_count; ++j) {
    mit.joints[j].protocol = Protocol::mit;
    mit.joints[j].drive.fd = false;
  }
  const auto pm = compute_plan(mit);
  CHECK(pm.buses[0].heartbeat_producers == 0);
  CHECK(pm.buses[0].heartbeat_ns == 0);
}
