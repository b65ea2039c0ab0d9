// The fault campaign's invariant checker fires: one planted violation of each
// invariant (commanded position, velocity, acceleration, jerk; the true arm's
// position and velocity; contact; NaN) is reported as exactly that invariant,
// fails the case in the campaign's table, and a clean run of the same shape
// holds every invariant. The trajectories are built from a discrete jerk
// profile, so the checker's backward differences see exactly the planted values.
#include "loom/sim/faults/invariants.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "loom/platform/controller/controller.hpp"
#include "loom/sim/faults/campaign.hpp"

using namespace loom;
using sim::faults::Invariant;
using sim::faults::InvariantChecker;
using sim::faults::Invariants;
using sim::faults::InvariantSet;

namespace {

constexpr Scalar dt = Scalar(1e-3);
const supervisor::JointLimits<7> limits = controller::panda_joint_limits();

/// Joint 1's commanded trajectory from (jerk, cycles) phases, from rest at q0;
/// the other joints hold their mid-range positions.
struct Run {
  std::vector<InvariantChecker::Joints> sent;
  InvariantChecker::Joints start{};
};

Run from_jerk(Scalar q0, const std::vector<std::pair<Scalar, int>>& phases, int rest_cycles = 20) {
  Run r;
  for (int j = 0; j < 7; ++j) r.start[j] = (limits.position_min[j] + limits.position_max[j]) / 2;
  r.start[0] = q0;
  Scalar q = q0, v = 0, a = 0;
  InvariantChecker::Joints now = r.start;
  for (int k = 0; k < rest_cycles; ++k) r.sent.push_back(now);
  for (const auto& [jerk, cycles] : phases)
    for (int k = 0; k < cycles; ++k) {
      a += jerk * dt;
      v += a * dt;
      q += v * dt;
      now[0] = q;
      r.sent.push_back(now);
    }
  for (int k = 0; k < rest_cycles; ++k) r.sent.push_back(now);
  return r;
}

/// A gentle move of about 4.6 mrad: jerk at half its limit, acceleration at about half of
/// its limit, velocity below 1 % of its limit.
Run gentle(Scalar q0) {
  const Scalar j = limits.jerk_max[0] / 2;
  return from_jerk(q0, {{j, 2}, {-j, 2}, {0, 300}, {-j, 2}, {j, 2}});
}

/// Runs the checker over `run`, the true arm following the command exactly (velocity from
/// the same differences); `plant(k, sent, q, qd)` may change cycle k's values.
template <typename Plant>
Invariants check(const Run& run, Plant plant, std::uint64_t contacts = 0, Scalar depth = 0) {
  InvariantChecker c(limits, dt);
  InvariantChecker::Joints prev = run.start;
  for (std::size_t k = 0; k < run.sent.size(); ++k) {
    InvariantChecker::Joints sent = run.sent[k], q = run.sent[k], qd{};
    for (int j = 0; j < 7; ++j) qd[j] = (q[j] - prev[j]) / dt;
    prev = run.sent[k];
    plant(k, sent, q, qd);
    c.observe_arm(q, qd);
    c.observe_contacts(k >= run.sent.size() / 2 ? contacts : 0, k >= run.sent.size() / 2 ? depth : 0);
    c.observe_command(true, sent, run.start);
    c.end_cycle();
  }
  return c.invariants();
}

Invariants check(const Run& run) {
  return check(run, [](std::size_t, InvariantChecker::Joints&, InvariantChecker::Joints&,
                       InvariantChecker::Joints&) {});
}

/// The campaign's table row for a case whose run had these invariants.
std::string table_row(const Invariants& inv) {
  sim::faults::CaseResult r;
  r.id = "planted";
  r.fault = "planted violation";
  r.expected_met = true;
  r.visible = true;
  r.invariants = inv;
  return sim::faults::format_table({r});
}

void expect_only(const Invariants& inv, Invariant which) {
  INFO("violated: " << sim::faults::describe(inv.violated()) << "; expected: " << sim::faults::to_string(which));
  CHECK(inv.violated() == InvariantSet::of(which));
  CHECK_FALSE(inv.hold());
  const std::string row = table_row(inv);
  INFO(row);
  CHECK(row.find(std::string("VIOLATED: ") + sim::faults::to_string(which)) != std::string::npos);
  CHECK(row.find("**FAIL**") != std::string::npos);
}

const Scalar mid = (limits.position_min[0] + limits.position_max[0]) / 2;

}  // namespace

TEST_CASE("a clean run of the same shape holds every invariant, and the table says pass") {
  const Invariants inv = check(gentle(mid));
  INFO("violated: " << sim::faults::describe(inv.violated()));
  CHECK(inv.hold());
  CHECK(inv.command_jerk_ratio == doctest::Approx(0.5).epsilon(1e-6));  // the checker sees the motion
  CHECK(inv.command_acceleration_ratio > 0);
  CHECK(inv.command_velocity_ratio > 0);
  CHECK(inv.sim_velocity_ratio > 0);
  CHECK(table_row(inv).find("| pass |") != std::string::npos);
}

TEST_CASE("a commanded jerk 20 % above its limit is reported as the jerk invariant alone") {
  const Scalar j = Scalar(1.2) * limits.jerk_max[0];
  REQUIRE(j * dt < limits.acceleration_max[0]);  // one such step stays below the acceleration limit
  const Invariants inv = check(from_jerk(mid, {{j, 1}, {-j, 1}, {0, 10}, {-j, 1}, {j, 1}}));
  CHECK(inv.command_jerk_ratio == doctest::Approx(1.2).epsilon(1e-6));
  expect_only(inv, Invariant::command_jerk);
}

TEST_CASE("a commanded acceleration above its limit, reached within the jerk limit, is reported alone") {
  const Scalar j = Scalar(0.9) * limits.jerk_max[0];
  const int ramp = static_cast<int>(std::ceil(Scalar(1.1) * limits.acceleration_max[0] / (j * dt)));
  const Invariants inv = check(from_jerk(mid, {{j, ramp}, {-j, 2 * ramp}, {j, ramp}}));
  CHECK(inv.command_acceleration_ratio > 1.1);
  expect_only(inv, Invariant::command_acceleration);
}

TEST_CASE("a commanded velocity above its limit, within the acceleration and jerk limits, is reported alone") {
  const Scalar j = Scalar(0.9) * limits.jerk_max[0];
  const Scalar a = Scalar(0.9) * limits.acceleration_max[0];
  const int ramp = static_cast<int>(std::floor(a / (j * dt)));
  const Scalar a_reached = j * dt * ramp;
  // Time at a_reached until the velocity passes 1.1 v_max (the ramps add a_reached * ramp * dt).
  const int hold = static_cast<int>(
      std::ceil((Scalar(1.1) * limits.velocity_max[0] - a_reached * ramp * dt) / (a_reached * dt)));
  // The true arm stays below its velocity limit (as if it lagged the command).
  const Invariants inv =
      check(from_jerk(limits.position_min[0] + Scalar(0.3),
                      {{j, ramp}, {0, hold}, {-j, ramp}, {-j, ramp}, {0, hold}, {j, ramp}}),
            [](std::size_t, InvariantChecker::Joints&, InvariantChecker::Joints&, InvariantChecker::Joints& qd) {
              qd[0] = std::fmin(qd[0], Scalar(0.9) * limits.velocity_max[0]);
            });
  CHECK(inv.command_velocity_ratio > 1.1);
  expect_only(inv, Invariant::command_velocity);
}

TEST_CASE("a commanded position 2 mrad past its limit, at a gentle pace, is reported alone") {
  // Start 1 mrad inside the upper limit; the gentle move goes about 4.6 mrad further. The true
  // arm is kept inside its limits (as if it lagged the command).
  const Run run = gentle(limits.position_max[0] - Scalar(0.001));
  const Invariants inv = check(run, [&](std::size_t, InvariantChecker::Joints&, InvariantChecker::Joints& q,
                                         InvariantChecker::Joints&) {
    q[0] = std::fmin(q[0], limits.position_max[0] - Scalar(0.0005));
  });
  CHECK(inv.command_position_margin_rad < -0.002);
  expect_only(inv, Invariant::command_position);
}

TEST_CASE("the true arm 1 mrad past a position limit is reported as the arm's position alone") {
  const Invariants inv = check(gentle(mid), [](std::size_t k, InvariantChecker::Joints&,
                                               InvariantChecker::Joints& q, InvariantChecker::Joints&) {
    if (k == 60) q[3] = limits.position_min[3] - Scalar(0.001);
  });
  CHECK(inv.sim_position_margin_rad == doctest::Approx(-0.001).epsilon(1e-6));
  expect_only(inv, Invariant::arm_position);
}

TEST_CASE("the true arm 5 % above a velocity limit in one cycle is reported as the arm's velocity alone") {
  const Invariants inv = check(gentle(mid), [](std::size_t k, InvariantChecker::Joints&, InvariantChecker::Joints&,
                                               InvariantChecker::Joints& qd) {
    if (k == 60) qd[5] = -Scalar(1.05) * limits.velocity_max[5];
  });
  CHECK(inv.sim_velocity_ratio == doctest::Approx(1.05).epsilon(1e-6));
  expect_only(inv, Invariant::arm_velocity);
}

TEST_CASE("one contact reported by the simulator is reported as the contact invariant alone") {
  const Invariants inv = check(
      gentle(mid), [](std::size_t, InvariantChecker::Joints&, InvariantChecker::Joints&, InvariantChecker::Joints&) {},
      1, Scalar(0.002));
  CHECK(inv.contacts == 1);
  CHECK(inv.contact_depth_m == doctest::Approx(0.002));
  expect_only(inv, Invariant::contact);
  CHECK(table_row(inv).find("CONTACT 0.0020 m") != std::string::npos);
}

TEST_CASE("a NaN in one commanded position, or in the true arm's state, is reported as the NaN invariant alone") {
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  const Invariants in_command = check(gentle(mid), [&](std::size_t k, InvariantChecker::Joints& sent,
                                                       InvariantChecker::Joints&, InvariantChecker::Joints&) {
    if (k == 60) sent[3] = nan;
  });
  CHECK(in_command.non_finite == 1);
  expect_only(in_command, Invariant::finite);
  const Invariants in_arm = check(gentle(mid), [&](std::size_t k, InvariantChecker::Joints&,
                                                   InvariantChecker::Joints&, InvariantChecker::Joints& qd) {
    if (k == 61) qd[2] = nan;
  });
  CHECK(in_arm.non_finite == 1);
  expect_only(in_arm, Invariant::finite);
}

TEST_CASE("a stretch that is not judged is not differenced: the command may jump while the supervisor holds") {
  // A jump of 0.1 rad while not judged, then judged again from the measured position at rest.
  InvariantChecker c(limits, dt);
  InvariantChecker::Joints q{};
  for (int j = 0; j < 7; ++j) q[j] = (limits.position_min[j] + limits.position_max[j]) / 2;
  for (int k = 0; k < 5; ++k) c.observe_command(true, q, q);
  InvariantChecker::Joints jumped = q;
  jumped[0] += Scalar(0.1);
  c.observe_command(false, jumped, q);
  c.observe_command(true, jumped, jumped);
  CHECK(c.invariants().hold());
  // The same jump while judged is a velocity, acceleration and jerk violation.
  InvariantChecker judged(limits, dt);
  for (int k = 0; k < 5; ++k) judged.observe_command(true, q, q);
  judged.observe_command(true, jumped, q);
  const InvariantSet v = judged.invariants().violated();
  CHECK(v.has(Invariant::command_velocity));
  CHECK(v.has(Invariant::command_acceleration));
  CHECK(v.has(Invariant::command_jerk));
  CHECK_FALSE(v.has(Invariant::command_position));
}
