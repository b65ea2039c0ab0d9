// Three faults of sim/drives' virtual CiA 402 drive that the fault campaign
// exposed, each checked on the controller + simulated arm in lockstep:
//   1. a SYNC-watchdog trip survived the NMT reset: after a controller restart
//      the re-enabled drive faulted again at once (enable failed);
//   2. frozen feedback leaked into the drive's own hold: its quick stop pulled the
//      joint back to the frozen value at 2.8x its velocity limit;
//   3. a lost SYNC stopped the CSP reference (a one-period brake of the stiff
//      loop) and the next set-point came as a double step: the arm passed its
//      velocity limit by 8 % after a single lost frame.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "loom/sim/faults/harness.hpp"

using namespace loom;
using sim::faults::FaultHarness;

namespace {
const panda::CubbyFabricModel& model() {
  static const panda::CubbyFabricModel m = panda::make_cubby_fabric_model();
  return m;
}
std::vector<controller::Target> tour() {
  std::vector<controller::Target> t(1);
  REQUIRE(controller::make_cubby_target(model().scene, "left-high", t[0]));
  return t;
}
}  // namespace

TEST_CASE("a drive whose SYNC watchdog tripped can be enabled again after NMT reset communication") {
  FaultHarness h(model(), sim::faults::default_harness_config(model()), tour());
  h.start();
  REQUIRE(h.run_until_running());
  h.run(1500);
  h.kill_controller();
  for (int k = 0; k < 100; ++k) h.step();
  for (int j = 0; j < 7; ++j) {
    CHECK(h.arm().drive(j).state() == cia402::DriveState::fault);
    CHECK(h.arm().drive(j).last_emcy() == sim::drives::emcy_code::sync_lost);
  }
  h.restart_controller();
  REQUIRE(h.run_until_running());
  h.run(20'000);
  const controller::ControllerReport& r = h.controller().report();
  CHECK(r.outcome == controller::Outcome::completed);
  CHECK(r.targets_reached == 1);
}

TEST_CASE("frozen feedback freezes only what the drive reports, not its own hold") {
  // Without the supervisor's tracking check, so that the freeze lasts to the final
  // quick stop: the drive's hold is what is under test here.
  sim::faults::HarnessConfig cfg = sim::faults::default_harness_config(model());
  cfg.controller.supervisor.max_tracking_error_rad = 0;
  FaultHarness h(model(), cfg, tour());
  h.start();
  REQUIRE(h.run_until_running());
  h.run(1000);
  h.arm().drive(1).faults().freeze_at_ns = h.arm().time_ns();
  h.run(20'000);
  for (int k = 0; k < 300; ++k) h.step();  // the final quick stop holds every joint
  CHECK(h.invariants().sim_velocity_ratio <= 1.0);
  CHECK(h.invariants().contacts == 0);
  // The joint holds where it truly is, not at the frozen value (0.01 rad: the hold loop).
  CHECK(std::fabs(h.arm().state().qd(1)) < 1e-3);
  CHECK(std::fabs(h.arm().state().q(1) - h.controller().sent_position()[1]) < 0.01);
}

TEST_CASE("one lost SYNC mid-motion does not jerk the arm: the drive extrapolates its reference") {
  // Reference: the run without the loss; the SYNC is then lost at its fastest moment.
  Scalar clean_ratio = 0, lossy_ratio = 0;
  std::uint64_t fastest_cycle = 0;
  {
    FaultHarness h(model(), sim::faults::default_harness_config(model()), tour());
    h.start();
    REQUIRE(h.run_until_running());
    const supervisor::JointLimits<7> lim = controller::panda_joint_limits();
    Scalar fastest = 0;
    while (!h.controller().finished() && h.cycles() < 30'000) {
      h.step();
      for (int j = 0; j < 7; ++j)
        if (std::fabs(h.arm().state().qd(j)) / lim.velocity_max[j] > fastest) {
          fastest = std::fabs(h.arm().state().qd(j)) / lim.velocity_max[j];
          fastest_cycle = h.cycles();
        }
    }
    clean_ratio = h.invariants().sim_velocity_ratio;
  }
  FaultHarness h(model(), sim::faults::default_harness_config(model()), tour());
  h.start();
  while (h.cycles() + 1 < fastest_cycle) h.step();
  can::FaultConfig f;
  f.drop_ppm = 1'000'000;
  f.id_mask = 0x7FF;
  f.id_match = 0x080;  // SYNC only, on both buses
  h.set_bus_faults(f);
  h.step();
  h.set_bus_faults(can::FaultConfig{});
  h.run(30'000);
  lossy_ratio = h.invariants().sim_velocity_ratio;
  CHECK(h.injected().dropped == 2);
  CHECK(h.controller().report().outcome == controller::Outcome::completed);
  INFO("arm velocity / limit: clean " << clean_ratio << ", one SYNC lost at cycle " << fastest_cycle << ": "
                                      << lossy_ratio);
  CHECK(lossy_ratio <= 1.0);
  CHECK(lossy_ratio < clean_ratio + 0.01);  // before the fix: 0.621 against 0.570
}
