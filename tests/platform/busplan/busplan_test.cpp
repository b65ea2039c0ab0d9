// Bus plan: worst-case frame bit counts, per-bus utilisation, refusal above the limit.
#include "loom/platform/busplan/busplan.hpp"

#include <doctest/doctest.h>

#include <limits>

#include "loom/platform/busplan/joint_config.hpp"

using namespace loom;
using namespace loom::busplan;

// Utilisation is busy_ns / cycle_ns in loom::Scalar: a few ulps of it.
static const double scalar_tol = 8 * static_cast<double>(std::numeric_limits<Scalar>::epsilon());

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

TEST_CASE("seven joints with one command and one reply on one classic 1 Mbit/s bus need 1.6-1.9 ms") {
  PandaBusConfig mit1 = make_panda_config(1, false, Protocol::mit);
  const auto p = compute_plan(mit1);
  CHECK_FALSE(p.fits());
  CHECK(p.status == PlanStatus::over_limit);
  CHECK(p.buses[0].frames_per_cycle == 14);
  CHECK(p.buses[0].busy_ns == 14 * 135'000);                        // 1.89 ms worst case
  CHECK(14 * classic_frame_bits_unstuffed(8) * 1000 == 1'554'000);  // 1.55 ms without stuffing
}

TEST_CASE("the default Panda plan fits under 70 % on both buses and one or two classic buses do not") {
  const auto p = compute_plan(panda_default_config());
  REQUIRE(p.fits());
  REQUIRE(p.bus_count == 2);
  CHECK(p.buses[0].joints == 4);
  CHECK(p.buses[1].joints == 3);
  CHECK(p.buses[0].frames_per_cycle == 9);  // 4 x (RPDO + TPDO) + SYNC
  CHECK(p.buses[1].frames_per_cycle == 7);
  // RPDO 7 bytes FD (with the SYNC counter): 33 us + 104 bits at 5 Mbit/s; TPDO 12 bytes: 33 us +
  // 154 bits; SYNC with its counter 65 us; each drive's heartbeat (classic, 1 byte: 65 us) every
  // 20 ms: 3.25 us per 1 ms cycle.
  CHECK(p.buses[0].busy_ns == 4 * (33'000 + 104 * 200 + 33'000 + 154 * 200) + 65'000 + 4 * 3'250);
  CHECK(p.buses[0].utilization == doctest::Approx(0.5484).epsilon(scalar_tol));
  CHECK(p.buses[1].utilization == doctest::Approx(0.42755).epsilon(scalar_tol));
  CHECK_FALSE(compute_plan(make_panda_config(1, false)).fits());
  CHECK_FALSE(compute_plan(make_panda_config(2, false)).fits());
  CHECK_FALSE(compute_plan(make_panda_config(1, true)).fits());  // one FD bus: 86.4 %
  // Classic CiA 402 needs 3 frames per joint (RPDO + 2 TPDOs): even 2 joints per bus are 74.5 %.
  const auto classic4 = compute_plan(make_panda_config(4, false));
  CHECK_FALSE(classic4.fits());
  // RPDO1 7 bytes classic: 125 us; the TPDOs 6 bytes: 115 us.
  CHECK(classic4.buses[0].busy_ns == 2 * (125'000 + 2 * 115'000) + 65'000 + 2 * 3'250);
  // MIT mode (2 frames per joint, no SYNC) on four classic buses fits: 2 x 2 x 135 us = 54 %.
  CHECK(compute_plan(make_panda_config(4, false, Protocol::mit)).fits());
}

TEST_CASE("the limit is configurable and plans with bad assignments are refused with their reason") {
  CHECK_FALSE(compute_plan(panda_default_config(), Scalar(0.5)).fits());
  CHECK(compute_plan(panda_default_config(), Scalar(0.5)).offending_bus == 0);
  PandaBusConfig c = panda_default_config();
  c.joints[6].bus = 3;
  CHECK(compute_plan(c).status == PlanStatus::joint_on_missing_bus);
  CHECK(compute_plan(c).offending_joint == 6);
  c = panda_default_config();
  c.buses[1].fd = false;
  CHECK(compute_plan(c).status == PlanStatus::fd_joint_on_classic_bus);
  c = panda_default_config();
  c.buses[0].bitrate = 0;
  CHECK(compute_plan(c).status == PlanStatus::invalid_bitrate);
  c = panda_default_config();
  c.cycle_ns = 0;
  CHECK(compute_plan(c).status == PlanStatus::invalid_cycle);
  c.bus_count = 0;
  CHECK(compute_plan(c).status == PlanStatus::no_buses);
}

TEST_CASE("the SYNC counter adds one byte to the SYNC frame, and to each RPDO1 that mirrors it") {
  const PandaBusConfig plain = without_setpoint_counter(panda_default_config());
  CHECK_FALSE(plain.sync_counter);
  const auto base = compute_plan(plain);
  PandaBusConfig c = plain;
  c.sync_counter = true;  // the SYNC counter alone
  const auto counted = compute_plan(c);
  const std::uint64_t sync_byte = (classic_frame_bits_worst(1) - classic_frame_bits_worst(0)) * 1000;
  CHECK(counted.buses[0].busy_ns - base.buses[0].busy_ns == sync_byte);
  // The default plan: set-points with the counter (RPDO1 FD 6 -> 7 bytes: 10 more data-phase bits,
  // 2 us at 5 Mbit/s), and the SYNC with it even where the plan's flag says nothing.
  PandaBusConfig mirrored = panda_default_config();
  CHECK(mirrored.sync_counter);
  CHECK(mirrored.joints[0].drive.sync_counter_overflow == panda_sync_counter_overflow);
  mirrored.sync_counter = false;
  const auto m = compute_plan(mirrored);
  CHECK(m.buses[0].busy_ns - base.buses[0].busy_ns == sync_byte + 4 * 2'000);
  CHECK(m.buses[1].busy_ns - base.buses[1].busy_ns == sync_byte + 3 * 2'000);
  // MIT plans carry neither.
  const PandaBusConfig mit = make_panda_config(2, false, Protocol::mit);
  CHECK_FALSE(mit.sync_counter);
  CHECK(mit.joints[0].drive.sync_counter_overflow == 0);
}

TEST_CASE("the drives' heartbeats (0x1017) count: 1.3 and 1.0 points on the default plan at 1 kHz") {
  // Heartbeat: a classic frame with 1 data byte, 65 bits worst case at the nominal 1 Mbit/s.
  CHECK(classic_frame_bits_worst(1) == 65);
  const BusConfig fd{"x", 1'000'000, 5'000'000, true};
  CHECK(heartbeat_ns_per_cycle(20, 1'000'000, fd) == 3'250);
  CHECK(heartbeat_ns_per_cycle(0, 1'000'000, fd) == 0);
  CHECK(heartbeat_ns_per_cycle(20, 10'000'000, fd) == 32'500);  // 10 ms cycle: half a beat per cycle
  CHECK(heartbeat_ns_per_cycle(3, 1'000'000, fd) == 21'667);    // rounded up
  PandaBusConfig c = panda_default_config();
  const auto with = compute_plan(c);
  for (std::size_t j = 0; j < c.joint_count; ++j) c.joints[j].drive.heartbeat_ms = 0;
  const auto without = compute_plan(c);
  REQUIRE(with.fits());
  CHECK(with.buses[0].heartbeat_producers == 4);
  CHECK(with.buses[1].heartbeat_producers == 3);
  CHECK(without.buses[0].heartbeat_producers == 0);
  CHECK(without.buses[0].heartbeat_ns == 0);
  CHECK(with.buses[0].heartbeat_ns == 13'000);
  CHECK(with.buses[1].heartbeat_ns == 9'750);
  CHECK(with.buses[0].utilization - without.buses[0].utilization == doctest::Approx(0.013).epsilon(1e-9));
  CHECK(with.buses[1].utilization - without.buses[1].utilization == doctest::Approx(0.00975).epsilon(1e-9));
  // Heartbeats are not cyclic frames; a cycle with all of them adds one 65 us frame per drive.
  CHECK(with.buses[0].frames_per_cycle == without.buses[0].frames_per_cycle);
  CHECK(with.buses[0].peak_cycle_ns == without.buses[0].busy_ns + 4 * 65'000);
  CHECK(without.buses[0].peak_cycle_ns == without.buses[0].busy_ns);
  // MIT actuators send no heartbeat.
  const auto mit = compute_plan(make_panda_config(2, false, Protocol::mit));
  CHECK(mit.buses[0].heartbeat_producers == 0);
  CHECK(mit.buses[0].heartbeat_ns == 0);
}
