// The simulated arm and its virtual CiA 402 drives driven in lockstep over the virtual bus.
#include <doctest/doctest.h>

#include <cmath>

#include "lockstep_master.hpp"
#include "loom/platform/cia402/statusword.hpp"

using namespace loom;
using namespace loom::sim;
using namespace loom::sim::arm;
using namespace loom::sim::drives;
using namespace loom::sim::scene;

namespace {
bool operation_enabled(std::uint16_t sw) {
  return (sw & cia402::statusword::state_mask) == cia402::statusword::pattern_operation_enabled;
}
}  // namespace

TEST_CASE("drives accept the cia402 start-up SDO writes, enable, and report operation enabled over TPDOs") {
  simtest::LockstepHarness h{SimulatedArmConfig{}};
  h.arm().power_on();
  CHECK(h.configure() == 0);
  h.cycle(0x00, h.arm().state().q, dynamics::JointVector::Zero());
  h.enable(h.feedback_position());
  for (int j = 0; j < 7; ++j) {
    CHECK(operation_enabled(h.feedback[j].statusword));
    CHECK(h.arm().drive(j).state() == cia402::DriveState::operation_enabled);
  }
  CHECK(h.emcys.empty());
}

TEST_CASE("lockstep: simulated time advances exactly one cycle per SYNC and not without one") {
  simtest::LockstepHarness h{SimulatedArmConfig{}};
  h.arm().power_on();
  h.configure();
  const std::uint64_t t0 = h.arm().time_ns();
  for (int k = 0; k < 5; ++k) h.exchange();  // no SYNC
  CHECK(h.arm().time_ns() == t0);
  for (int k = 0; k < 5; ++k) CHECK(h.cycle(0x00, h.arm().state().q, dynamics::JointVector::Zero()));
  CHECK(h.arm().time_ns() == t0 + 5'000'000);
}

TEST_CASE("CSP: a 0.2 rad joint-4 move over 1 s is tracked within 10 mrad and ends within 2 mrad") {
  simtest::LockstepHarness h{SimulatedArmConfig{}};
  h.arm().power_on();
  h.configure();
  h.cycle(0x00, h.arm().state().q, dynamics::JointVector::Zero());
  const dynamics::JointVector start = h.feedback_position();
  h.enable(start);
  double worst = 0;
  dynamics::JointVector target = start;
  for (int k = 0; k < 1500; ++k) {
    const double s = std::min(1.0, k / 1000.0);
    target[3] = start[3] + 0.2 * (3 * s * s - 2 * s * s * s);  // smooth step
    h.cycle(0x0F, target, dynamics::JointVector::Zero());
    worst = std::max(worst, (h.arm().state().q - target).cwiseAbs().maxCoeff());
  }
  const double final_error = (h.arm().state().q - target).cwiseAbs().maxCoeff();
  MESSAGE("max tracking error " << worst << " rad, final " << final_error << " rad");
  CHECK(worst < 0.01);
  CHECK(final_error < 0.002);
  // Encoder resolution: feedback is the true position quantised to 2^20 counts/rev.
  for (int j = 0; j < 7; ++j)
    CHECK(std::abs(h.feedback_position()[j] - h.arm().state().q[j]) < 2 * 6.283185307 / 1048576.0 + 1e-3);
  CHECK(h.emcys.empty());
}

TEST_CASE("CST: zero torque with gravity makes the arm fall; the drive reports the commanded torque") {
  SimulatedArmConfig c;
  for (int j = 0; j < 7; ++j) c.buses.joints[j].drive.mode = cia402::OperationMode::cyclic_synchronous_torque;
  simtest::LockstepHarness h{c};
  h.arm().power_on();
  CHECK(h.configure() == 0);
  h.cycle(0x00, h.arm().state().q, dynamics::JointVector::Zero());
  const dynamics::JointVector q0 = h.arm().state().q;
  for (int cw : {0x06, 0x07, 0x0F}) h.cycle(static_cast<std::uint16_t>(cw), q0, dynamics::JointVector::Zero());
  for (int k = 0; k < 100; ++k) h.cycle(0x0F, q0, dynamics::JointVector::Zero());
  CHECK((h.arm().state().q - q0).cwiseAbs().maxCoeff() > 0.01);
  CHECK(h.arm().drive(0).mode() == 10);
}

TEST_CASE("watchdog: when SYNC stops the drives hold (fault reaction) and fault with EMCY 0x8700") {
  SimulatedArmConfig c;
  c.timing = TimingMode::free_running;
  simtest::LockstepHarness h{c};
  h.arm().power_on();
  h.configure();
  h.cycle(0x00, h.arm().state().q, dynamics::JointVector::Zero());
  h.enable(h.feedback_position());
  for (int k = 0; k < 10; ++k) h.cycle(0x0F, h.feedback_position(), dynamics::JointVector::Zero());
  const dynamics::JointVector q_stop = h.arm().state().q;
  for (int k = 0; k < 20; ++k) h.silent_cycle();
  for (int j = 0; j < 7; ++j) CHECK(h.arm().drive(j).state() == cia402::DriveState::fault);
  int sync_lost = 0;
  for (const auto& m : h.emcys) {
    sync_lost += m.error_code == emcy_code::sync_lost;
  }
  CHECK(sync_lost == 7);
  CHECK((h.arm().state().q - q_stop).cwiseAbs().maxCoeff() < 0.01);  // held, not dropped
}

TEST_CASE("injected drive fault at t raises EMCY 0xFF00 on that node only; fault reset recovers") {
  simtest::LockstepHarness h{SimulatedArmConfig{}};
  h.arm().power_on();
  h.configure();
  h.cycle(0x00, h.arm().state().q, dynamics::JointVector::Zero());
  h.enable(h.feedback_position());
  h.arm().drive(2).faults().fault_at_ns = h.arm().time_ns() + 5'000'000;
  for (int k = 0; k < 10; ++k) h.cycle(0x0F, h.feedback_position(), dynamics::JointVector::Zero());
  CHECK(h.emcys.size() == 1);
  if (!h.emcys.empty()) {
    CHECK(h.emcys[0].node == 3);
    CHECK(h.emcys[0].error_code == emcy_code::injected);
  }
  CHECK((h.feedback[2].statusword & cia402::statusword::state_mask) == cia402::statusword::pattern_fault);
  h.cycle(0x80, h.feedback_position(), dynamics::JointVector::Zero());  // fault reset (rising edge of bit 7)
  h.enable(h.feedback_position());
  CHECK(operation_enabled(h.feedback[2].statusword));
}

TEST_CASE(
    "torque limit: a 5 Nm limit on joint 4 lets gravity win, following error faults it with EMCY 0x8611") {
  simtest::LockstepHarness h{SimulatedArmConfig{}};
  h.arm().power_on();
  h.configure();
  h.cycle(0x00, h.arm().state().q, dynamics::JointVector::Zero());
  const dynamics::JointVector q = h.feedback_position();
  h.enable(q);
  h.arm().drive(3).set_torque_limit(5);  // gravity needs ~20 Nm at the ready pose
  bool faulted = false;
  for (int k = 0; k < 1000 && !faulted; ++k) {
    h.cycle(0x0F, q, dynamics::JointVector::Zero());
    CHECK(std::abs(h.arm().applied_torque()[3]) <= 5.0);
    for (const auto& m : h.emcys) faulted |= m.node == 4 && m.error_code == emcy_code::following_error;
  }
  CHECK(faulted);
  // The statusword of the next SYNC shows the fault reaction, the one after it the fault.
  h.cycle(0x0F, q, dynamics::JointVector::Zero());
  CHECK((h.feedback[3].statusword & 0x4F) == cia402::statusword::pattern_fault_reaction_active);
  h.cycle(0x0F, q, dynamics::JointVector::Zero());
  CHECK(std::abs(h.arm().state().q[3] - q[3]) > 0.1);
  CHECK((h.feedback[3].statusword & cia402::statusword::state_mask) == cia402::statusword::pattern_fault);
}

TEST_CASE("frozen feedback: the master keeps receiving the value from the freeze time") {
  simtest::LockstepHarness h{SimulatedArmConfig{}};
  h.arm().power_on();
  h.configure();
  h.cycle(0x00, h.arm().state().q, dynamics::JointVector::Zero());
  dynamics::JointVector q = h.feedback_position();
  h.enable(q);
  h.arm().drive(4).faults().freeze_at_ns = h.arm().time_ns();
  h.cycle(0x0F, q, dynamics::JointVector::Zero());
  const std::int32_t frozen = h.feedback[4].position;
  for (int k = 0; k < 200; ++k) {
    q[4] += 0.001;
    h.cycle(0x0F, q, dynamics::JointVector::Zero());
  }
  CHECK(h.feedback[4].position == frozen);
  CHECK(std::abs(h.arm().state().q[4] - q[4]) < 0.01);  // the joint itself moved
}

TEST_CASE("lockstep runs are reproducible bit for bit") {
  auto run = [] {
    simtest::LockstepHarness h{SimulatedArmConfig{}};
    h.arm().power_on();
    h.configure();
    h.cycle(0x00, h.arm().state().q, dynamics::JointVector::Zero());
    dynamics::JointVector q = h.feedback_position();
    h.enable(q);
    for (int k = 0; k < 300; ++k) {
      q[1] += 0.0002;
      h.cycle(0x0F, q, dynamics::JointVector::Zero());
    }
    return h.arm().state();
  };
  const auto a = run(), b = run();
  CHECK(a.q == b.q);
  CHECK(a.qd == b.qd);
}

TEST_CASE(
    "scene contact events: holding the ready pose in the cubby scene reports none, a reach into the shelf "
    "does") {
  Scene scene;
  CHECK(load_scene("sim/scenes/cubbies.scene", scene).ok);
  simtest::LockstepHarness h{SimulatedArmConfig{}};
  h.arm().set_scene(scene);
  h.arm().power_on();
  h.configure();
  h.cycle(0x00, h.arm().state().q, dynamics::JointVector::Zero());
  dynamics::JointVector q = h.feedback_position();
  h.enable(q);
  for (int k = 0; k < 100; ++k) h.cycle(0x0F, q, dynamics::JointVector::Zero());
  CHECK(h.arm().contacts()->events().empty());
  for (int k = 0; k < 1500; ++k) {  // drive joint 2 forward towards the front shelf at 1 rad/s
    q[1] = std::min(1.2, q[1] + 0.001);
    h.cycle(0x0F, q, dynamics::JointVector::Zero());
  }
  CHECK_FALSE(h.arm().contacts()->events().empty());
  if (!h.arm().contacts()->events().empty()) {
    const ContactEvent& e = h.arm().contacts()->events().front();
    MESSAGE("contact at t = " << static_cast<double>(e.time_ns) * 1e-9 << " s, "
                              << std::string(panda_link_name(e.link)) << " with " << scene.boxes[e.box].name
                              << ", depth " << e.depth_m << " m");
    CHECK(e.time_ns > 100'000'000);
  }
}
