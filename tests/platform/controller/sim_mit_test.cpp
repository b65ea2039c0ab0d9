// The controller with MIT-mode actuators (mit::ActuatorGroup) in lockstep against
// sim's simulated arm with virtual MIT actuators (Katz's firmware behaviour,
// sim/drives): the same harness as the CiA 402 tests, the bus plan's protocol
// switched. Four classic buses: one command and one reply per joint and period
// fit at 1 kHz on no fewer (loom-busplan: 54 % each).
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <string>

#include "sim_harness.hpp"

using namespace loom;
using namespace loom::controller;
using loom::controller::test::SimHarness;

namespace {
BusConfig mit_plan() {
  return make_panda_config(4, false, busplan::Protocol::mit);
}
sim::arm::SimulatedArmConfig mit_arm(const panda::CubbyFabricModel& model) {
  sim::arm::SimulatedArmConfig c = loom::controller::test::arm_config(model);
  c.buses = mit_plan();
  return c;
}
}  // namespace

TEST_CASE(
    "MIT-mode actuators on the simulated arm: all seven enter motor mode, a two-cubby tour completes, the true "
    "arm follows the commands within the supervisor's tracking limit and touches nothing") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  SimHarness h(model, ControllerOptions{}, mit_plan(), mit_arm(model));
  const sim::scene::Scene scene = sim::scene::scene_from_cubbies(model.scene);
  h.drives().set_scene(scene);
  std::array<Target, 2> targets{};
  REQUIRE(make_cubby_target(model.scene, "front-mid-left", targets[0]));
  REQUIRE(make_cubby_target(model.scene, "left-high", targets[1]));
  REQUIRE(h.controller().set_targets(targets));
  h.start();
  int k = 0;
  for (; k < 100 && h.controller().phase() != Phase::running && !h.controller().finished(); ++k) h.step();
  REQUIRE(h.controller().phase() == Phase::running);
  CHECK(k < 20);  // enter motor mode answered at once, then settle_replies (10) commands: no SDO start-up
  for (int j = 0; j < 7; ++j) CHECK(h.drives().mit_actuator(j).motor_mode());
  // Tracking: the true joint against the command of the cycle before (the actuator applies a
  // command when it arrives, the arm moves during the period that follows).
  std::array<Scalar, 7> previous = h.controller().sent_position();
  double worst = 0;
  for (int n = 0; n < 40'000 && !h.controller().finished(); ++n) {
    h.step();
    if (h.controller().phase() == Phase::running)
      for (int j = 0; j < 7; ++j) worst = std::max(worst, std::fabs(double(h.drives().state().q(j) - previous[j])));
    previous = h.controller().sent_position();
  }
  const ControllerReport& r = h.controller().report();
  INFO("outcome " << std::string(to_string(r.outcome)) << ", supervisor "
                  << std::string(supervisor::to_string(r.supervisor_reason)) << " joint " << r.supervisor_joint
                  << ", worst tracking " << worst << " rad");
  REQUIRE(h.controller().finished());
  CHECK(r.outcome == Outcome::completed);
  CHECK(r.targets_reached == 2);
  CHECK(r.supervisor_reason == supervisor::Reason::none);
  CHECK(r.max_jerk_ratio <= 1.0);
  CHECK(worst < double(ControllerOptions{}.supervisor.max_tracking_error_rad));
  MESSAGE("MIT tour: worst true-arm tracking error " << worst << " rad");
  REQUIRE(h.drives().contacts() != nullptr);
  CHECK(h.drives().contacts()->events().empty());
  CHECK(r.drives_quick_stopped);  // holding: the actuators' only stop
  for (std::size_t b = 0; b < 4; ++b) {
    CHECK(r.buses[b].unexpected == 0);
    CHECK(r.buses[b].feedback_missing == 0);
  }
}

TEST_CASE("an MIT actuator that never answers fails the start-up after 1 + mit_max_retries frames, naming it") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  sim::arm::SimulatedArmConfig arm = mit_arm(model);
  arm.buses.joints[2].mit_motor_id = 42;  // the actuator of joint 3 listens on another ID
  ControllerOptions o;
  SimHarness h(model, o, mit_plan(), arm);
  std::array<Target, 1> targets{};
  REQUIRE(make_cubby_target(model.scene, "left-high", targets[0]));
  REQUIRE(h.controller().set_targets(targets));
  h.start();
  h.run(2000);
  const ControllerReport& r = h.controller().report();
  REQUIRE(h.controller().finished());
  CHECK(r.outcome == Outcome::startup_failed);
  CHECK(r.startup.error == StartupError::actuator_no_reply);
  CHECK(r.startup.joint == 2);
  CHECK(r.startup.node == 3);  // the motor ID it was sent to
  CHECK(r.startup.attempts == 1 + o.mit_max_retries);
  CHECK(h.controller().actuator_group().retries() == o.mit_max_retries);
  CHECK(r.targets_reached == 0);
}
