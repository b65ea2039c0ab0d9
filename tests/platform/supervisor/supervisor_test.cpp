// Every check and every transition of the supervisor, on the Panda's limits
// (panda_limits.csv). Time is simulated: now_ns moves 1 ms per cycle.
#include "loom/platform/supervisor/supervisor.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>

#include "panda_limits_csv.hpp"

namespace {

using namespace loom::supervisor;
using loom::Scalar;
constexpr int N = 7;
constexpr std::uint64_t ms = 1'000'000;

// A robot whose drives follow the command perfectly, stepped one cycle at a time.
struct Rig {
  Supervisor<N> sup{loom::test::panda_limits()};
  SupervisorInputs<N> in;
  JointCommand<N> cmd;
  std::array<bool, N> feedback_alive;
  bool heartbeats_alive = true;

  Rig() {
    in.now_ns = 10 * ms;
    in.position = loom::test::panda_ready_pose;
    cmd.position = in.position;
    feedback_alive.fill(true);
    refresh();
  }
  void refresh() {
    for (int j = 0; j < N; ++j) {
      if (feedback_alive[j]) in.feedback_stamp_ns[j] = in.now_ns;
      if (heartbeats_alive) in.heartbeat_stamp_ns[j] = in.now_ns;
    }
  }
  /// One cycle: time advances, feedback arrives (the drives are where they
  /// were told to be last cycle), both checks run.
  const DriveOutput<N>& cycle() {
    in.now_ns += ms;
    refresh();
    sup.check_feedback(in);
    const DriveOutput<N>& out = sup.check_command(cmd);
    if (out.mode == DriveMode::follow || out.mode == DriveMode::decelerate || out.mode == DriveMode::hold)
      for (int j = 0; j < N; ++j)
        if (std::isfinite(out.position[j]) && std::isfinite(in.position[j])) in.position[j] = out.position[j];
    return out;
  }
  void run_cycles(int n) {
    for (int i = 0; i < n; ++i) cycle();
  }
  void enable() {
    cycle();
    REQUIRE(sup.request_enable().ok());
    in.drive_enabled.fill(true);
    cmd.position = in.position;  // running starts from the measured position
    cycle();
    REQUIRE(sup.state() == State::running);
  }
  /// Smooth motion well inside every limit: q = q0 + 0.1 (1 - cos(w t)),
  /// w = pi rad/s: |v| <= 0.31 rad/s, |a| <= 0.99, |j| <= 3.1.
  void advance_motion() {
    const auto q0 = loom::test::panda_ready_pose;
    const double w = 3.14159265358979;
    t_s += 1e-3;
    for (int j = 0; j < N; ++j) {
      const double amp = j == 3 ? -0.1 : 0.1;
      cmd.position[j] = q0[j] + amp * (1 - std::cos(w * t_s));
      cmd.velocity[j] = amp * w * std::sin(w * t_s);
    }
  }
  void move(int cycles) {
    for (int i = 0; i < cycles; ++i) {
      advance_motion();
      cycle();
    }
  }
  double t_s = 0;
};

const Transition& last(const Supervisor<N>& s) {
  return s.last_transition();
}

// The latest transition into `to` (a stop from rest may already have ended in the same cycle).
Transition latest_into(const Supervisor<N>& s, State to) {
  for (std::uint32_t i = 0; i < s.transition_count() && i < Supervisor<N>::transition_log_size; ++i)
    if (s.transition_back(i).to == to) return s.transition_back(i);
  return {};
}

}  // namespace

TEST_CASE("the Panda limits are read from panda_limits.csv and are valid") {
  JointLimits<N> l;
  std::string error;
#if !defined(LOOM_TEST_LIMITS_FROM_LITERALS)
  const bool read = loom::test::read_panda_limits(l, &error);
  CHECK(error == "");  // shows why on failure
  REQUIRE(read);
#else
  l = loom::test::panda_limits();  // the literal copy of the CSV's values
#endif
  CHECK(is_valid(l));
  CHECK(l.position_max[3] == doctest::Approx(-0.0698));
  CHECK(l.jerk_max[1] == doctest::Approx(3750));
  CHECK(l.torque_max[6] == doctest::Approx(12));
  JointLimits<N> broken = l;
  broken.position_min[2] = broken.position_max[2];
  CHECK_FALSE(is_valid(broken));
  broken = l;
  broken.jerk_max[0] = std::numeric_limits<Scalar>::quiet_NaN();
  CHECK_FALSE(is_valid(broken));
}

TEST_CASE("init -> enabling -> running: an enable request, then all drives reporting enabled") {
  Rig r;
  r.cycle();
  CHECK(r.sup.state() == State::init);
  CHECK(r.sup.output().mode == DriveMode::disabled);
  CHECK(r.sup.request_enable().ok());
  CHECK(r.sup.state() == State::enabling);
  CHECK(last(r.sup).reason == Reason::enable_requested);
  r.in.drive_enabled.fill(true);
  r.in.drive_enabled[4] = false;
  r.cycle();
  CHECK(r.sup.state() == State::enabling);  // one drive not yet enabled
  CHECK(r.sup.output().mode == DriveMode::hold);
  r.in.drive_enabled[4] = true;
  r.cycle();
  CHECK(r.sup.state() == State::running);
  CHECK(last(r.sup).from == State::enabling);
  CHECK(last(r.sup).reason == Reason::drives_enabled);
  CHECK(r.sup.request_enable().reason == Reason::refused_not_ready);
}

TEST_CASE("enabling is refused while a fault condition is present and allowed once it clears") {
  Rig r;
  r.in.drive_fault[2] = true;
  r.cycle();
  const Verdict v = r.sup.request_enable();
  CHECK(v.reason == Reason::drive_fault);
  CHECK(v.joint == 2);
  CHECK(r.sup.state() == State::init);
  CHECK(r.sup.latched().empty());  // nothing latches in init
  r.in.drive_fault[2] = false;
  r.cycle();
  CHECK(r.sup.request_enable().ok());
}

TEST_CASE("enabling times out into fault when a drive never reports enabled") {
  Rig r;
  r.cycle();
  REQUIRE(r.sup.request_enable().ok());
  r.in.drive_enabled.fill(true);
  r.in.drive_enabled[0] = false;
  r.run_cycles(500);
  CHECK(r.sup.state() == State::enabling);  // exactly 500 ms: not yet
  r.cycle();
  CHECK(r.sup.state() == State::fault);
  CHECK(last(r.sup).reason == Reason::enable_timeout);
  CHECK(r.sup.latched().has(Reason::enable_timeout));
}

TEST_CASE("a smooth command inside every limit passes through unchanged for 2 s") {
  Rig r;
  r.enable();
  for (int i = 0; i < 2000; ++i) {
    r.move(1);
    REQUIRE(r.sup.state() == State::running);
    REQUIRE(r.sup.output().mode == DriveMode::follow);
    for (int j = 0; j < N; ++j) REQUIRE(r.sup.output().position[j] == r.cmd.position[j]);
  }
  CHECK(r.sup.latched().empty());
}

TEST_CASE("a NaN in one joint's feedback commands the quick stop, then latches fault naming the joint") {
  Rig r;
  r.enable();
  r.move(100);
  r.in.velocity[3] = std::numeric_limits<Scalar>::quiet_NaN();
  r.in.now_ns += ms;
  r.refresh();
  const Verdict v = r.sup.check_feedback(r.in);
  CHECK(v.reason == Reason::non_finite_feedback);
  CHECK(v.joint == 3);
  CHECK(r.sup.state() == State::stopping);
  CHECK(last(r.sup).reason == Reason::non_finite_feedback);
  CHECK(last(r.sup).joint == 3);
  CHECK(r.sup.check_command(r.cmd).mode == DriveMode::quick_stop);
  r.run_cycles(498);
  CHECK(r.sup.state() == State::stopping);
  r.run_cycles(2);
  CHECK(r.sup.state() == State::fault);
  CHECK(last(r.sup).reason == Reason::quick_stop_complete);
  CHECK(r.sup.output().mode == DriveMode::quick_stop);
  CHECK(r.sup.latched().has(Reason::non_finite_feedback));
  CHECK(r.sup.reset().reason == Reason::non_finite_feedback);  // still NaN
  r.in.velocity[3] = 0;
  r.cycle();
  CHECK(r.sup.reset().ok());
  CHECK(r.sup.state() == State::init);
  CHECK(last(r.sup).reason == Reason::reset_accepted);
  CHECK(r.sup.latched().empty());
}

TEST_CASE("a joint whose feedback stops is stale after more than 3 ms and triggers the quick stop") {
  Rig r;
  r.enable();
  r.move(50);
  r.feedback_alive[5] = false;  // joint 6's frames stop arriving
  r.move(3);                    // ages 1, 2, 3 ms: allowed
  CHECK(r.sup.state() == State::running);
  r.move(1);  // age 4 ms
  CHECK(r.sup.state() == State::stopping);
  CHECK(r.sup.quick_stopped());
  CHECK(last(r.sup).reason == Reason::feedback_stale);
  CHECK(last(r.sup).joint == 5);
  CHECK(r.sup.output().mode == DriveMode::quick_stop);
  r.run_cycles(600);
  CHECK(r.sup.state() == State::fault);
  CHECK(r.sup.reset().reason == Reason::feedback_stale);
  r.feedback_alive[5] = true;
  r.cycle();
  CHECK(r.sup.reset().ok());
}

TEST_CASE("a target outside the position limits is never sent: the robot decelerates and stops in fault") {
  // Joint 4 at rest one ulp below its upper limit (-0.0698 rad), then asked for one ulp above
  // it (in Scalar: 1 nrad would round to the limit itself in float): velocity, acceleration
  // and jerk of that step are tiny, only the position is wrong.
  Rig fresh;
  auto upper = fresh.sup.limits().position_max[3];
  fresh.in.position[3] = std::nextafter(upper, decltype(upper)(-1));
  fresh.enable();
  fresh.cmd.position[3] = std::nextafter(upper, decltype(upper)(1));
  const DriveOutput<N>& out = fresh.cycle();
  CHECK(fresh.sup.last_command_verdict().reason == Reason::command_position_limit);
  CHECK(fresh.sup.last_command_verdict().joint == 3);
  CHECK(latest_into(fresh.sup, State::stopping).reason == Reason::command_position_limit);
  CHECK(out.mode == DriveMode::decelerate);
  CHECK(out.position[3] <= fresh.sup.limits().position_max[3]);
  fresh.run_cycles(5);
  CHECK(fresh.sup.state() == State::fault);  // it was at rest: the stop is short
  CHECK(last(fresh.sup).reason == Reason::standstill_reached);
  // The controller still asks for the bad target: reset refused; once it stops asking, accepted.
  CHECK(fresh.sup.reset().reason == Reason::command_position_limit);
  fresh.cmd.position[3] = fresh.sup.limits().position_max[3] - 1e-3;
  fresh.cycle();
  CHECK(fresh.sup.reset().ok());
}

TEST_CASE("a command whose jerk exceeds the limit is refused while one just below it passes") {
  // From rest, a step d gives v = d/dt, a = d/dt^2, j = d/dt^3. Joint 2's jerk
  // limit is 3750 rad/s^3 (acceleration 7.5): d = 3.7e-6 rad gives j = 3700 (ok),
  // d = 3.8e-6 rad gives j = 3800 with a = 3.8 < 7.5 and v = 3.8e-3 < 2.175.
  for (const double step : {3.7e-6, 3.8e-6}) {
    Rig r;
    r.enable();
    r.cmd.position[1] += step;
    r.cycle();
    if (step < 3.75e-6) {
      CHECK(r.sup.state() == State::running);
      CHECK(r.sup.last_command_verdict().ok());
    } else {
      CHECK(latest_into(r.sup, State::stopping).reason == Reason::command_jerk_limit);
      CHECK(latest_into(r.sup, State::stopping).joint == 1);
      CHECK(r.sup.latched().has(Reason::command_jerk_limit));
      CHECK_FALSE(r.sup.latched().has(Reason::command_acceleration_limit));
      CHECK(r.sup.output().mode == DriveMode::decelerate);
      CHECK(r.sup.output().position[1] == loom::test::panda_ready_pose[1]);  // the step was not sent
      r.run_cycles(3);
      CHECK(r.sup.state() == State::fault);
      CHECK(r.sup.reset().ok());  // a rate violation is an event, gone once stopped
    }
  }
}

TEST_CASE("a trajectory at legal jerk that keeps accelerating is stopped at the acceleration limit") {
  Rig r;
  r.enable();
  // Joint 1: jerk 7000 < 7500 each cycle; acceleration 7, 14, 21 > 15 on the third cycle.
  Scalar v = 0, a = 0;
  int cycles = 0;
  while (r.sup.state() == State::running && cycles < 10) {
    a += 7000 * 1e-3;
    v += a * 1e-3;
    r.cmd.position[0] += v * 1e-3;
    r.cycle();
    ++cycles;
  }
  CHECK(cycles == 3);
  CHECK(latest_into(r.sup, State::stopping).reason == Reason::command_acceleration_limit);
  CHECK(latest_into(r.sup, State::stopping).joint == 0);
}

TEST_CASE("a commanded velocity above the limit, implied or feed-forward, is refused") {
  Rig r;
  r.enable();
  r.cmd.velocity[6] = 2.62;  // joint 7 limit 2.61 rad/s
  r.cycle();
  CHECK(latest_into(r.sup, State::stopping).reason == Reason::command_velocity_limit);
  CHECK(latest_into(r.sup, State::stopping).joint == 6);
}

TEST_CASE("a torque above the limit is refused only where torque is commanded") {
  Rig r;
  r.enable();
  r.cmd.torque[4] = 12.5;  // joint 5 limit 12 Nm
  r.cycle();
  CHECK(r.sup.state() == State::running);  // position mode: the torque field is not used
  r.cmd.torque_commanded = true;
  r.cmd.torque[4] = 11.9;
  r.cycle();
  CHECK(r.sup.state() == State::running);
  CHECK(r.sup.output().torque_mode);
  r.cmd.torque[4] = -12.5;
  r.cycle();
  CHECK(latest_into(r.sup, State::stopping).reason == Reason::command_torque_limit);
  CHECK(latest_into(r.sup, State::stopping).joint == 4);
  CHECK(r.sup.output().torque_mode == false);
}

TEST_CASE("a NaN in the command starts a deceleration instead of reaching the drives") {
  Rig r;
  r.enable();
  r.move(200);
  r.advance_motion();
  r.cmd.position[2] = std::numeric_limits<Scalar>::infinity();
  const DriveOutput<N>& out = r.cycle();
  CHECK(latest_into(r.sup, State::stopping).reason == Reason::non_finite_command);
  CHECK(latest_into(r.sup, State::stopping).joint == 2);
  CHECK(out.mode == DriveMode::decelerate);
  for (int j = 0; j < N; ++j) CHECK(std::isfinite(out.position[j]));
}

TEST_CASE("a drive fault mid-motion commands the quick stop; reset is refused until the drive clears it") {
  Rig r;
  r.enable();
  r.move(300);
  r.in.drive_fault[1] = true;
  r.cycle();
  CHECK(r.sup.state() == State::stopping);
  CHECK(last(r.sup).reason == Reason::drive_fault);
  CHECK(last(r.sup).joint == 1);
  CHECK(r.sup.output().mode == DriveMode::quick_stop);
  CHECK(r.sup.reset().reason == Reason::refused_not_in_fault);
  r.run_cycles(500);
  CHECK(r.sup.state() == State::fault);
  const Verdict refused = r.sup.reset();
  CHECK(refused.reason == Reason::drive_fault);
  CHECK(refused.joint == 1);
  CHECK(r.sup.state() == State::fault);
  r.in.drive_fault[1] = false;
  r.cycle();
  CHECK(r.sup.reset().ok());
  CHECK(r.sup.state() == State::init);
}

TEST_CASE("an EMCY from a drive commands the quick stop") {
  Rig r;
  r.enable();
  r.move(10);
  r.in.emergency[6] = true;
  r.cycle();
  CHECK(last(r.sup).reason == Reason::emergency_message);
  CHECK(last(r.sup).joint == 6);
  CHECK(r.sup.quick_stopped());
}

TEST_CASE("a feedback conflict (another node on a drive's identifier) commands the quick stop naming the joint") {
  Rig r;
  r.enable();
  r.move(10);
  r.in.feedback_conflict[2] = true;  // one period with more feedback frames of joint 3 than it sends
  r.cycle();
  CHECK(r.sup.state() == State::stopping);
  CHECK(last(r.sup).reason == Reason::feedback_conflict);
  CHECK(last(r.sup).joint == 2);
  CHECK(r.sup.quick_stopped());
  CHECK(r.sup.output().mode == DriveMode::quick_stop);
  r.in.feedback_conflict[2] = false;
  r.run_cycles(500);
  CHECK(r.sup.state() == State::fault);
  CHECK(r.sup.reset().ok());  // a condition of its period: gone once no frame conflicts
}

TEST_CASE("a heartbeat older than 100 ms is lost and commands the quick stop") {
  Rig r;
  r.enable();
  r.heartbeats_alive = false;
  r.run_cycles(100);
  CHECK(r.sup.state() == State::running);
  r.cycle();
  CHECK(r.sup.state() == State::stopping);
  CHECK(last(r.sup).reason == Reason::heartbeat_lost);
}

TEST_CASE("bus-off commands the quick stop and blocks reset until the bus is back") {
  Rig r;
  r.enable();
  r.move(20);
  r.in.bus_off = true;
  r.cycle();
  CHECK(r.sup.state() == State::stopping);
  CHECK(last(r.sup).reason == Reason::bus_off);
  CHECK(r.sup.output().mode == DriveMode::quick_stop);
  r.run_cycles(500);
  CHECK(r.sup.state() == State::fault);
  CHECK(r.sup.reset().reason == Reason::bus_off);
  r.in.bus_off = false;
  r.cycle();
  CHECK(r.sup.reset().ok());
}

TEST_CASE("a measured position outside the limits decelerates (feedback is still there)") {
  Rig r;
  r.enable();
  r.in.position[5] = r.sup.limits().position_min[5] - 0.01;
  r.in.now_ns += ms;
  r.refresh();
  CHECK(r.sup.check_feedback(r.in).reason == Reason::feedback_position_limit);
  CHECK(r.sup.state() == State::stopping);
  CHECK_FALSE(r.sup.quick_stopped());
}

TEST_CASE("repeated deadline misses decelerate to standstill and end in fault; reset is then accepted") {
  Rig r;
  r.enable();
  r.move(500);  // moving at about 0.31 rad/s
  r.sup.report_deadline_misses();
  CHECK(r.sup.state() == State::stopping);
  CHECK(last(r.sup).reason == Reason::deadline_misses);
  CHECK_FALSE(r.sup.quick_stopped());
  int cycles = 0;
  while (r.sup.state() == State::stopping && cycles < 1000) {
    r.cycle();
    ++cycles;
  }
  CHECK(r.sup.state() == State::fault);
  CHECK(last(r.sup).reason == Reason::standstill_reached);
  CHECK(cycles < 200);
  r.cycle();
  CHECK(r.sup.output().mode == DriveMode::hold);
  CHECK(r.sup.reset().ok());
}

TEST_CASE("a requested stop decelerates to stopped without a fault and the robot can be enabled again") {
  Rig r;
  r.enable();
  r.move(400);
  CHECK(r.sup.request_stop().ok());
  CHECK(last(r.sup).reason == Reason::stop_requested);
  r.run_cycles(300);
  CHECK(r.sup.state() == State::stopped);
  CHECK(last(r.sup).reason == Reason::standstill_reached);
  CHECK(r.sup.latched().empty());
  const auto held = r.sup.output().position;
  r.run_cycles(10);
  CHECK(r.sup.output().mode == DriveMode::hold);
  for (int j = 0; j < N; ++j) CHECK(r.sup.output().position[j] == held[j]);
  CHECK(r.sup.request_enable().ok());
  r.cmd.position = r.in.position;
  r.cycle();
  CHECK(r.sup.state() == State::running);
}

TEST_CASE("a stop requested while enabling goes to stopped; a fault while stopped goes to fault") {
  Rig r;
  r.cycle();
  REQUIRE(r.sup.request_enable().ok());
  CHECK(r.sup.request_stop().ok());
  CHECK(r.sup.state() == State::stopped);
  CHECK(last(r.sup).reason == Reason::stop_requested);
  r.in.emergency[0] = true;
  r.cycle();
  CHECK(r.sup.state() == State::fault);
  CHECK(last(r.sup).from == State::stopped);
  CHECK(last(r.sup).reason == Reason::emergency_message);
  CHECK(r.sup.output().mode == DriveMode::quick_stop);
}

TEST_CASE("feedback lost during a deceleration hands over to the drives' quick stop") {
  Rig r;
  r.enable();
  r.move(500);
  r.sup.report_deadline_misses();
  r.cycle();
  CHECK(r.sup.output().mode == DriveMode::decelerate);
  r.in.bus_off = true;
  r.cycle();
  CHECK(r.sup.state() == State::stopping);
  CHECK(last(r.sup).from == State::stopping);
  CHECK(last(r.sup).reason == Reason::bus_off);
  CHECK(r.sup.output().mode == DriveMode::quick_stop);
  CHECK(r.sup.latched().has(Reason::deadline_misses));
  CHECK(r.sup.latched().has(Reason::bus_off));
}

TEST_CASE("the safe stop through the supervisor stays within velocity, acceleration and jerk limits") {
  Rig r;
  r.enable();
  r.move(500);  // near peak velocity of the motion (0.31 rad/s), decelerating at 0 ... 1 rad/s^2
  r.sup.report_deadline_misses();
  const JointLimits<N>& l = r.sup.limits();
  std::array<Scalar, N> q = r.cmd.position, v{}, a{};
  // The last accepted command state, from the motion law, as the reference for differences.
  for (int j = 0; j < N; ++j) {
    const Scalar amp = j == 3 ? -0.1 : 0.1, w = 3.14159265358979, t = r.t_s, dt = 1e-3;
    const auto pos = [&](Scalar tt) {
      return loom::test::panda_ready_pose[j] + amp * (1 - std::cos(w * tt));
    };
    v[j] = (pos(t) - pos(t - dt)) / dt;
    a[j] = (v[j] - (pos(t - dt) - pos(t - 2 * dt)) / dt) / dt;
  }
  int cycles = 0;
  while (r.sup.state() == State::stopping) {
    const DriveOutput<N>& out = r.cycle();
    REQUIRE(++cycles < 1000);
    for (int j = 0; j < N; ++j) {
      const Scalar vn = (out.position[j] - q[j]) / 1e-3, an = (vn - v[j]) / 1e-3, jn = (an - a[j]) / 1e-3;
      CHECK(std::fabs(vn) <= l.velocity_max[j]);
      CHECK(std::fabs(an) <= l.acceleration_max[j]);
      CHECK(std::fabs(jn) <= l.jerk_max[j]);
      q[j] = out.position[j];
      v[j] = vn;
      a[j] = an;
    }
  }
  CHECK(r.sup.state() == State::fault);
  for (int j = 0; j < N; ++j) CHECK(std::fabs(v[j]) < 1e-9);
}

TEST_CASE("reset is refused outside the fault state") {
  Rig r;
  CHECK(r.sup.reset().reason == Reason::refused_not_in_fault);
  r.enable();
  CHECK(r.sup.reset().reason == Reason::refused_not_in_fault);
}

TEST_CASE("every state, reason and drive mode has a name and every fault reason fits the fault set") {
  for (int s = 0; s <= static_cast<int>(State::fault); ++s)
    CHECK(std::string(to_string(static_cast<State>(s))) != "unknown");
  for (int m = 0; m <= static_cast<int>(DriveMode::quick_stop); ++m)
    CHECK(std::string(to_string(static_cast<DriveMode>(m))) != "unknown");
  FaultSet all;
  for (int x = 0; x <= static_cast<int>(Reason::refused_invalid_limits); ++x) {
    const auto reason = static_cast<Reason>(x);
    CHECK(std::string(to_string(reason)) != "unknown");
    all.add(reason);
    if (is_fault(reason)) CHECK(all.has(reason));
  }
  CHECK(all.first() == first_fault_reason);
  CHECK(static_cast<int>(last_fault_reason) - static_cast<int>(first_fault_reason) < 32);
}

TEST_CASE("a supervisor given invalid limits refuses to enable") {
  JointLimits<N> l = loom::test::panda_limits();
  l.velocity_max[2] = 0;
  Supervisor<N> sup(l);
  CHECK(sup.request_enable().reason == Reason::refused_invalid_limits);
  CHECK(sup.state() == State::init);
}

TEST_CASE("after a quick stop and a reset, the next enable and stop start clean") {
  Rig r;
  r.enable();
  r.in.bus_off = true;
  r.cycle();
  r.run_cycles(500);
  r.in.bus_off = false;
  r.cycle();
  REQUIRE(r.sup.reset().ok());
  CHECK_FALSE(r.sup.quick_stopped());
  r.enable();
  CHECK(r.sup.request_stop().ok());
  r.cycle();
  CHECK(r.sup.output().mode == DriveMode::decelerate);
}
