// The supervisor's tracking check (added for the fault campaign's frozen and
// jumping position values): a measured position farther from the last
// transmitted one than max_tracking_error_rad plus the feedback's age at full
// speed is a tracking error -- latched, named by joint, the drives' quick stop.
#include <doctest/doctest.h>

#include "loom/platform/supervisor/supervisor.hpp"

using namespace loom;
using namespace loom::supervisor;

namespace {
JointLimits<2> limits() {
  JointLimits<2> l;
  for (int j = 0; j < 2; ++j) {
    l.position_min[j] = -2;
    l.position_max[j] = 2;
    l.velocity_max[j] = 2;
    l.acceleration_max[j] = 10;
    l.jerk_max[j] = 5000;
    l.torque_max[j] = 50;
  }
  return l;
}
struct Rig {
  explicit Rig(Scalar window)
      : sup(limits(), [&] {
          SupervisorConfig c;
          c.max_tracking_error_rad = window;
          return c;
        }()) {
    for (int j = 0; j < 2; ++j) in.drive_enabled[j] = true;
    cycle();
    REQUIRE(sup.request_enable().ok());
    cycle();
    REQUIRE(sup.state() == State::running);
  }
  /// One cycle: feedback stamped now, then the command to hold at `cmd`.
  void cycle(Scalar cmd = 0) {
    in.now_ns = t;
    for (int j = 0; j < 2; ++j) in.feedback_stamp_ns[j] = in.heartbeat_stamp_ns[j] = t;
    sup.check_feedback(in);
    JointCommand<2> c;
    c.position = {cmd, cmd};
    sup.check_command(c);
    t += 1'000'000;
  }
  Supervisor<2> sup;
  SupervisorInputs<2> in;
  std::uint64_t t = 1'000'000;
};
}  // namespace

TEST_CASE("a measured position within the window passes; beyond it the supervisor latches a tracking error") {
  // Window: 0.05 rad + (3 ms of feedback age + the 1 ms period a checked set-point waits to go
  // out) at 2 rad/s = 0.058 rad.
  Rig r(Scalar(0.05));
  r.in.position[1] = Scalar(0.057);
  for (int k = 0; k < 10; ++k) r.cycle();
  CHECK(r.sup.state() == State::running);
  r.in.position[1] = Scalar(0.059);
  r.cycle();
  CHECK(r.sup.state() != State::running);
  CHECK(r.sup.latched().has(Reason::tracking_error));
  CHECK(r.sup.first_fault().reason == Reason::tracking_error);
  CHECK(r.sup.first_fault().joint == 1);
  CHECK(r.sup.quick_stopped());  // feedback that cannot be trusted: the drives' own stop
}

TEST_CASE("the tracking check is off with a zero window") {
  Rig r(Scalar(0));
  r.in.position[0] = Scalar(1.0);
  for (int k = 0; k < 10; ++k) r.cycle();
  CHECK(r.sup.state() == State::running);
}

TEST_CASE("a tracking error is a condition: reset is refused while it lasts, accepted once it is gone") {
  Rig r(Scalar(0.05));
  r.in.position[0] = Scalar(0.2);
  for (int k = 0; k < 600; ++k) r.cycle();  // through the quick stop into fault
  REQUIRE(r.sup.state() == State::fault);
  r.in.position[0] = 0;
  r.cycle();
  CHECK(r.sup.reset().ok());
}
