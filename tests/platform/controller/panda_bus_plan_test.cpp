// The Panda's bus plan (platform/controller panda_bus_plan.hpp) through the
// planner: the default plan fits, the classic and single-bus ones do not, and
// the drives' torque unit is the Panda's torque limit.
#include "loom/platform/controller/panda_bus_plan.hpp"

#include <doctest/doctest.h>

#include <limits>

#include "loom/platform/busplan/busplan.hpp"

using namespace loom;
using namespace loom::busplan;
using loom::controller::make_panda_config;
using loom::controller::panda_default_config;
using loom::controller::PandaBusConfig;

// Utilisation is busy_ns / cycle_ns in loom::Scalar: a few ulps of it.
static const double scalar_tol = 8 * static_cast<double>(std::numeric_limits<Scalar>::epsilon());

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

TEST_CASE("the limit refuses the default Panda plan at 50 %, naming its first bus") {
  CHECK_FALSE(compute_plan(panda_default_config(), Scalar(0.5)).fits());
  CHECK(compute_plan(panda_default_config(), Scalar(0.5)).offending_bus == 0);
}

TEST_CASE("the Panda's set-points carry the SYNC counter (overflow 240), its MIT plans do not") {
  using loom::controller::panda_sync_counter_overflow;
  const PandaBusConfig plain = without_setpoint_counter(panda_default_config());
  CHECK_FALSE(plain.sync_counter);
  const auto base = compute_plan(plain);
  PandaBusConfig mirrored = panda_default_config();
  CHECK(mirrored.sync_counter);
  CHECK(panda_sync_counter_overflow == 240);
  for (std::size_t j = 0; j < mirrored.joint_count; ++j)
    CHECK(mirrored.joints[j].drive.sync_counter_overflow == panda_sync_counter_overflow);
  // RPDO1 FD 6 -> 7 bytes (2 us each at 5 Mbit/s) and the SYNC's byte (10 us at 1 Mbit/s).
  const auto m = compute_plan(mirrored);
  CHECK(m.buses[0].busy_ns - base.buses[0].busy_ns == 10'000 + 4 * 2'000);
  CHECK(m.buses[1].busy_ns - base.buses[1].busy_ns == 10'000 + 3 * 2'000);
  const PandaBusConfig mit = make_panda_config(2, false, Protocol::mit);
  CHECK_FALSE(mit.sync_counter);
  CHECK(mit.joints[0].drive.sync_counter_overflow == 0);
}

TEST_CASE("the Panda drives' heartbeats take 1.3 and 1.0 points of the default plan at 1 kHz") {
  PandaBusConfig c = panda_default_config();
  const auto with = compute_plan(c);
  for (std::size_t j = 0; j < c.joint_count; ++j) c.joints[j].drive.heartbeat_ms = 0;
  const auto without = compute_plan(c);
  CHECK(with.buses[0].heartbeat_producers == 4);
  CHECK(with.buses[1].heartbeat_producers == 3);
  CHECK(with.buses[0].heartbeat_ns == 13'000);
  CHECK(with.buses[1].heartbeat_ns == 9'750);
  CHECK(with.buses[0].utilization - without.buses[0].utilization == doctest::Approx(0.013).epsilon(sizeof(loom::Scalar) == 8 ? 1e-9 : 1e-4));
  CHECK(with.buses[1].utilization - without.buses[1].utilization == doctest::Approx(0.00975).epsilon(sizeof(loom::Scalar) == 8 ? 1e-9 : 1e-4));
  CHECK(with.buses[0].peak_cycle_ns == without.buses[0].busy_ns + 4 * 65'000);
}

TEST_CASE("each Panda drive's rated torque is its joint's torque limit, for both protocols") {
  for (const PandaBusConfig& c : {panda_default_config(), make_panda_config(4, false, Protocol::mit)}) {
    REQUIRE(c.joint_count == std::size_t(panda::dof));
    for (int j = 0; j < panda::dof; ++j)
      CHECK(c.joints[std::size_t(j)].drive.rated_torque_Nm == Scalar(panda::PandaModel::tau_max_Nm[std::size_t(j)]));
  }
}
