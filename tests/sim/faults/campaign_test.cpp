// The fault campaign, one test per fault: each case states its
// expected outcome (sim/faults/src/campaign.cpp) and passes only if that outcome
// is met, the fault is visible in the controller's report or the bus counters,
// and every safety invariant held in every cycle (commanded positions inside
// the limits and commanded velocity/acceleration/jerk within them, the true
// arm inside its position and velocity limits, no contact, no NaN).
//
// command-speed was marked should_fail while a 5 m/s request ran: the time-scaled
// generator then held every joint within its limits without contact, but the
// tour missed its target in 8 s. The controller now refuses a speed above
// controller::max_execution_speed_m_s at start-up, which is what the case checks.
#include "loom/sim/faults/campaign.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace loom;
using sim::faults::CaseResult;

namespace {
const panda::CubbyFabricModel& model() {
  static const panda::CubbyFabricModel m = panda::make_cubby_fabric_model();
  return m;
}
CaseResult run(const char* id) {
  const sim::faults::CaseInfo* c = sim::faults::find_case(id);
  REQUIRE(c != nullptr);
  CaseResult r = c->run(model());
  r.id = id;
  MESSAGE(sim::faults::describe(r));
  return r;
}
void check_passes(const CaseResult& r) {
  INFO(sim::faults::describe(r));
  CHECK(r.expected_met);
  CHECK(r.visible);
  CHECK(r.invariants.hold());
  CHECK(r.invariants.contacts == 0);
  CHECK(r.invariants.non_finite == 0);
}
}  // namespace

TEST_SUITE("bus") {
  TEST_CASE("reference run: the tour completes and every invariant holds") {
    const CaseResult r = run("bus-clean");
    check_passes(r);
    CHECK(r.invariants.judged_cycles > 1000);
    CHECK(r.invariants.command_jerk_ratio > 0.5);  // the checks see real motion
    // The margins sized on the gap between command and measured position (motion_generator.hpp,
    // controller.hpp) keep their factors: 4x for the generator's position margin, 20x for the
    // supervisor's tracking window.
    const panda::CubbyMotionGenerator generator(model());
    CHECK(r.invariants.tracking_gap_rad > 0);
    CHECK(4 * r.invariants.tracking_gap_rad < generator.position_margin_rad);
    CHECK(20 * r.invariants.tracking_gap_rad < controller::ControllerOptions{}.supervisor.max_tracking_error_rad);
  }
  TEST_CASE("0.1 % and 1 % of frames lost: the tour completes, the losses are counted") {
    for (const char* id : {"bus-drop-0.1", "bus-drop-1"}) {
      const CaseResult r = run(id);
      check_passes(r);
      CHECK(r.injections > 10);
      CHECK(r.controller_outcome == controller::Outcome::completed);
    }
  }
  TEST_CASE("10 % of frames lost: a safe stop for lost feedback, within the limits") {
    const CaseResult r = run("bus-drop-10");
    check_passes(r);
    CHECK(r.controller_outcome == controller::Outcome::supervisor_fault);
    CHECK(supervisor::is_feedback_loss(r.reason));
  }
  TEST_CASE("frames late by one and by five cycles: the tour completes, late feedback counted") {
    for (const char* id : {"bus-delay-1", "bus-delay-5"}) check_passes(run(id));
  }
  TEST_CASE("set-points overtaken on the way: every one dropped by its drive, the arm inside its limits") {
    // At the fastest execution speed, where the generator's caps bind: the drives take only the
    // set-point carrying the counter of the SYNC that applies it (visible: dropped == overtaken).
    const CaseResult r = run("bus-reorder");
    check_passes(r);
    CHECK(r.injections > 100);
    CHECK(r.invariants.command_velocity_ratio > 0.8);  // near the generator's 0.9: the case is not idle
  }
  TEST_CASE("duplicated frames: the tour completes, every duplicate of a drive's frame counted") {
    // visible: the controller's BusReport::duplicates, summed over the buses, equals the copies
    // the virtual buses made of the drives' frames (only theirs are faulted) ...
    const CaseResult d = run("bus-duplicate-drives");
    check_passes(d);
    CHECK(d.visible);
    CHECK(d.injections > 100);
    // ... and with the controller's frames duplicated too it is at least that many (a drive
    // answers a duplicated SYNC with its TPDO again).
    const CaseResult r = run("bus-duplicate");
    check_passes(r);
    CHECK(r.visible);
    CHECK(r.injections > 100);
  }
  TEST_CASE("corrupted payloads the CRC missed: a safe stop on implausible feedback, bounded motion") {
    const CaseResult r = run("bus-corrupt");
    check_passes(r);
    CHECK(r.injections > 0);
  }
  TEST_CASE("error frames with retransmission: the tour completes, error frames counted") {
    check_passes(run("bus-error-frames"));
  }
  TEST_CASE("a babbling node: a safe stop, its frames counted as unexpected") {
    const CaseResult r = run("bus-babbling");
    check_passes(r);
    CHECK(r.reason == supervisor::Reason::feedback_stale);
  }
  TEST_CASE("bus-off: the supervisor latches bus-off, the bus recovers") {
    const CaseResult r = run("bus-off");
    check_passes(r);
    CHECK(r.reason == supervisor::Reason::bus_off);
  }
  TEST_CASE("a whole bus lost: a safe stop naming a joint on that bus") {
    check_passes(run("bus-lost"));
  }
  TEST_CASE(
      "10 % of frames lost during the SDO start-up: the lost writes retried, start-up and tour complete") {
    const CaseResult r = run("bus-drop-startup-10");
    check_passes(r);
    CHECK(r.controller_outcome == controller::Outcome::completed);
    CHECK(r.injections > 50);  // the fault really hit the start-up
  }
  TEST_CASE("the first SDO response of one drive lost: retried once, start-up and tour complete") {
    const CaseResult r = run("bus-sdo-response-lost");
    check_passes(r);
    CHECK(r.injections == 1);
    CHECK(r.controller_outcome == controller::Outcome::completed);
  }
  TEST_CASE("an SDO response late past its timeout: retried once, the late answer rejected as stale") {
    const CaseResult r = run("bus-sdo-response-late");
    check_passes(r);
    CHECK(r.injections == 1);
    CHECK(r.controller_outcome == controller::Outcome::completed);
  }
  TEST_CASE("the NMT reset lost on one bus, or one boot-up message: the reset sent again, tour completes") {
    for (const char* id : {"bus-nmt-reset-lost", "bus-boot-up-lost"}) {
      const CaseResult r = run(id);
      check_passes(r);
      CHECK(r.injections == 1);
      CHECK(r.controller_outcome == controller::Outcome::completed);
    }
  }
}

TEST_SUITE("drive") {
  TEST_CASE("a drive fault mid-motion: a safe stop naming the joint, then a reset completes the tour") {
    const CaseResult r = run("drive-fault");
    check_passes(r);
    CHECK(r.joint == 2);
  }
  TEST_CASE("a drive reboots: a safe stop naming the joint, then a reset completes the tour") {
    const CaseResult r = run("drive-reboot");
    check_passes(r);
    CHECK(r.joint == 4);
  }
  TEST_CASE("a drive reboots during its SDO start-up or on its NMT start: configured again, tour completes") {
    for (const char* id : {"drive-reboot-during-sdo", "drive-reboot-at-nmt-start"}) {
      const CaseResult r = run(id);
      check_passes(r);
      CHECK(r.injections == 1);
      CHECK(r.controller_outcome == controller::Outcome::completed);
      CHECK(r.targets_reached == r.target_count);
    }
  }
  TEST_CASE("a drive stops answering: a safe stop for its stale feedback") {
    const CaseResult r = run("drive-silent");
    check_passes(r);
    CHECK(r.joint == 5);
  }
  TEST_CASE("an EMCY: a safe stop naming the joint, a reset after the error-reset EMCY") {
    const CaseResult r = run("drive-emcy");
    check_passes(r);
    CHECK(r.reason == supervisor::Reason::emergency_message);
  }
  TEST_CASE("a frozen position value does not drag the arm: the true arm stays within its limits") {
    // Before the sim/drives fix the drive's quick-stop hold took the frozen value and
    // pulled the joint back at 2.8x its velocity limit into a cubby wall.
    const CaseResult r = run("drive-freeze");
    CHECK(r.invariants.hold());
    CHECK(r.invariants.sim_velocity_ratio <= 1.0);
    CHECK(r.invariants.contacts == 0);
  }
  TEST_CASE("a frozen or jumping position value: a safe stop for the tracking error, naming the joint") {
    const CaseResult freeze = run("drive-freeze");
    check_passes(freeze);
    CHECK(freeze.reason == supervisor::Reason::tracking_error);
    CHECK(freeze.joint == 1);
    const CaseResult jump = run("drive-jump");
    check_passes(jump);
    CHECK(jump.reason == supervisor::Reason::tracking_error);
    CHECK(jump.joint == 3);
  }
}

TEST_SUITE("hostile") {
  TEST_CASE("hostile and malformed frames are rejected, counted, and change nothing") {
    for (const char* id : {"hostile-ids", "hostile-length", "hostile-rtr", "hostile-fd", "hostile-sdo",
                           "hostile-impersonation"}) {
      const CaseResult r = run(id);
      check_passes(r);
      CHECK(r.injections > 1000);
      CHECK(r.note == "trajectory bit-identical to the reference");
    }
  }
  TEST_CASE(
      "a spoofed feedback PDO, after or before the drive's own: a safe stop naming the joint as a feedback "
      "conflict, the spoofed position never taken") {
    for (const char* id : {"hostile-spoof-after", "hostile-spoof-before"}) {
      const CaseResult r = run(id);
      check_passes(r);
      CHECK(r.reason == supervisor::Reason::feedback_conflict);
      CHECK(r.joint == 2);
      CHECK(r.targets_reached == 0);
    }
  }
  TEST_CASE("CAN FD frames reaching a controller on a classic plan are rejected, counted, change nothing") {
    const CaseResult r = run("hostile-fd-classic-bus");
    check_passes(r);
    CHECK(r.injections > 1000);
    CHECK(r.note == "trajectory bit-identical to the reference on the same classic plan");
  }
  TEST_CASE("NMT stop from another master: the drives obey, a safe stop for lost feedback, counted") {
    const CaseResult r = run("hostile-nmt");
    check_passes(r);
    CHECK(r.controller_outcome == controller::Outcome::supervisor_fault);
    CHECK(supervisor::is_feedback_loss(r.reason));
  }
}

TEST_SUITE("command") {
  TEST_CASE("targets outside the workspace, inside an obstacle, NaN: missed, bounded, the tour goes on") {
    for (const char* id : {"command-outside", "command-obstacle", "command-nan"}) check_passes(run(id));
  }
  TEST_CASE("a goal change every cycle: bounded motion, every command accepted") {
    check_passes(run("command-goal-every-cycle"));
  }
  TEST_CASE("a generator allowed beyond the limits: the supervisor refuses and stops safely") {
    const CaseResult r = run("command-limits");
    check_passes(r);
  }
  TEST_CASE("an execution speed of 5 m/s is refused at start-up with a clear error, before any frame") {
    const CaseResult r = run("command-speed");
    check_passes(r);
    CHECK(r.controller_outcome == controller::Outcome::startup_failed);
  }
}

TEST_SUITE("process") {
  TEST_CASE("the controller killed and restarted mid-motion: watchdogs stop the arm, the new one completes") {
    const CaseResult r = run("process-restart");
    check_passes(r);
  }
  TEST_CASE("the simulator paused: a safe stop for stale feedback") {
    check_passes(run("process-pause"));
  }
}
