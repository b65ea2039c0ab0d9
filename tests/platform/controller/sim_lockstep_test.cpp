// The controller in lockstep against sim's simulated arm (rigid-body dynamics
// and virtual CiA 402 drives with their own position loops, sim/arm): the same
// harness as the ideal-drive tests with the drive side swapped in one line.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "sim_harness.hpp"

using namespace loom;
using namespace loom::controller;
using loom::controller::test::arm_config;
using loom::controller::test::SimHarness;

TEST_CASE(
    "against the simulated arm: bring-up enables all seven virtual drives and a cubby is reached within 1 "
    "cm") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  SimHarness h(model, ControllerOptions{}, controller::panda_default_config(), arm_config(model));
  std::array<Target, 2> targets{};
  REQUIRE(make_cubby_target(model.scene, "front-mid-left", targets[0]));
  REQUIRE(make_cubby_target(model.scene, "left-high", targets[1]));
  REQUIRE(h.controller().set_targets(targets));
  h.start();
  int k = 0;
  for (; k < 3000 && h.controller().phase() != Phase::running && !h.controller().finished(); ++k) h.step();
  {
    const ControllerReport& r = h.controller().report();
    INFO("phase " << std::string(to_string(h.controller().phase())) << ", start-up "
                  << std::string(to_string(r.startup.error)) << " joint " << r.startup.joint << " abort 0x"
                  << std::hex << r.startup.abort_code << std::dec << " drive "
                  << std::string(cia402::to_string(r.startup.drive_status)));
    REQUIRE(h.controller().phase() == Phase::running);
  }
  for (int j = 0; j < 7; ++j) CHECK(h.drives().drive(j).state() == cia402::DriveState::operation_enabled);
  h.run(40'000);
  const ControllerReport& r = h.controller().report();
  INFO("outcome " << std::string(to_string(r.outcome)) << ", supervisor "
                  << std::string(supervisor::to_string(r.supervisor_reason)) << " joint "
                  << r.supervisor_joint);
  REQUIRE(h.controller().finished());
  CHECK(r.outcome == Outcome::completed);
  CHECK(r.targets_reached == 2);
  CHECK(r.min_clearance_m > 0.0);
  INFO("largest jerk ratio at " << static_cast<double>(r.max_jerk_ns - r.running_ns) * 1e-9
                                << " s after running began, joint " << r.max_jerk_joint + 1 << ", phase "
                                << std::string(to_string(r.max_jerk_phase)));
  CHECK(r.max_jerk_ratio <= 1.0);
  CHECK(r.drives_quick_stopped);
  // The true end state of the simulated arm is where the controller commanded it (drive loop error).
  for (int j = 0; j < 7; ++j)
    CHECK(std::fabs(h.drives().state().q(j) - h.controller().sent_position()[j]) < 0.01);
}

TEST_CASE(
    "against the simulated arm: a drive fault mid-motion stops the arm and quick-stops the drives, naming "
    "the joint") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  SimHarness h(model, ControllerOptions{}, controller::panda_default_config(), arm_config(model));
  std::array<Target, 1> targets{};
  REQUIRE(make_cubby_target(model.scene, "left-high", targets[0]));
  REQUIRE(h.controller().set_targets(targets));
  h.drives().drive(2).faults().fault_at_ns = 1'000'000'000;  // joint 3 faults (EMCY 0xFF00) 1 s in
  h.start();
  h.run(20'000);
  const ControllerReport& r = h.controller().report();
  REQUIRE(h.controller().finished());
  CHECK(r.outcome == Outcome::supervisor_fault);
  CHECK((r.supervisor_reason == supervisor::Reason::drive_fault ||
         r.supervisor_reason == supervisor::Reason::emergency_message));
  CHECK(r.supervisor_joint == 2);
  CHECK(r.targets_reached == 0);
  for (int j = 0; j < 7; ++j)
    if (j != 2) CHECK(h.drives().drive(j).state() == cia402::DriveState::quick_stop_active);
  CHECK(h.drives().drive(2).state() == cia402::DriveState::fault);
}
