// The trajectory meter against hand-computed backward differences: a ramp from
// rest, a cubic, a NaN joint, the position margin. Small made-up limits (two
// joints) so every expected ratio is a number one can check by hand.
#include "loom/platform/supervisor/trajectory_meter.hpp"

#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <limits>

namespace {

using namespace loom::supervisor;
using loom::Scalar;

JointLimits<2> two_joint_limits() {
  JointLimits<2> l;
  l.position_min = {-1, -2};
  l.position_max = {1, 2};
  l.velocity_max = {2, 4};
  l.acceleration_max = {100, 100};
  l.jerk_max = {1e5, 1e5};
  l.torque_max = {10, 10};
  return l;
}

/// Relative tolerance: 1e-9 in double; in float (cortex-m4f), a few of float's 1.2e-7 per
/// operation, and the third differences of a cubic lose three digits more.
constexpr double tight = sizeof(Scalar) == 8 ? 1e-9 : 1e-5;
constexpr double third_difference = sizeof(Scalar) == 8 ? 1e-6 : 2e-2;

}  // namespace

TEST_CASE("a ramp from rest: velocity v, then the start's acceleration v/dt and jerk v/dt^2 are the maxima") {
  const Scalar dt = Scalar(0.001), v = Scalar(0.5);  // joint 0 at 0.5 rad/s: a quarter of its limit
  TrajectoryMeter<2> meter(two_joint_limits(), dt);
  meter.rest_at({0, 0});
  for (int k = 1; k <= 100; ++k) (void)meter.sample({v * dt * Scalar(k), 0}, static_cast<std::uint64_t>(k));
  const TrajectoryExtremes& x = meter.extremes();
  CHECK(x.velocity_ratio == doctest::Approx(0.25).epsilon(tight));
  // First sample: a = (v - 0) / dt = 500 rad/s^2 (5 x the limit), j = a / dt = 5e5 (5 x).
  CHECK(x.acceleration_ratio == doctest::Approx(5.0).epsilon(tight));
  CHECK(x.jerk_ratio == doctest::Approx(5.0).epsilon(tight));
  CHECK(x.jerk_joint == 0);
  CHECK(x.jerk_ns == 1);  // the first sample made the step
  CHECK(x.samples == 100);
  CHECK(x.position_margin_rad == doctest::Approx(1 - v * dt * 100).epsilon(1e-12));
  CHECK(x.non_finite == 0);
}

TEST_CASE(
    "a cubic q = c t^3 from rest has jerk 6c once the differences settle, and the start jump is recorded") {
  const Scalar dt = Scalar(0.001), c = Scalar(10);
  TrajectoryMeter<2> meter(two_joint_limits(), dt);
  meter.rest_at({0, 0});
  // Third backward difference of c (k dt)^3 is exactly 6 c dt^3 for k >= 3.
  Scalar jerk_late = 0;
  for (int k = 1; k <= 50; ++k) {
    const Scalar t = dt * Scalar(k);
    (void)meter.sample({0, c * t * t * t}, static_cast<std::uint64_t>(k));
    if (k == 50) jerk_late = meter.extremes().jerk_ratio;
  }
  // The start (first sample: q1 = c dt^3, j1 = c) is far smaller than 6c: the maximum is 6c.
  CHECK(jerk_late == doctest::Approx(6 * c / 1e5).epsilon(third_difference));
  CHECK(meter.extremes().jerk_joint == 1);
}

TEST_CASE("a NaN joint is skipped and counted; the other joint is still measured") {
  TrajectoryMeter<2> meter(two_joint_limits(), Scalar(0.01));
  meter.rest_at({0, 0});
  const Scalar nan = std::numeric_limits<Scalar>::quiet_NaN();
  (void)meter.sample({nan, Scalar(0.02)}, 1);
  CHECK(meter.extremes().non_finite == 1);
  CHECK(meter.extremes().velocity_ratio == doctest::Approx(0.5));  // joint 1: 2 rad/s of 4
  CHECK(meter.extremes().velocity_joint == 1);
  // Joint 0 kept its history: the next finite value is differenced against its rest.
  (void)meter.sample({Scalar(0.01), Scalar(0.02)}, 2);
  CHECK(meter.extremes().velocity_ratio == doctest::Approx(0.5));  // joint 0: 1 rad/s of 2
  CHECK(meter.extremes().non_finite == 1);
}

TEST_CASE("a position beyond a limit gives a negative margin; rest_at restarts the differences") {
  TrajectoryMeter<2> meter(two_joint_limits(), Scalar(0.001));
  meter.rest_at({Scalar(1.2), 0});
  const unsigned raised = meter.sample({Scalar(1.2), 0}, 7);
  CHECK(meter.extremes().position_margin_rad == doctest::Approx(-0.2));
  CHECK(raised == record_none);  // at rest and staying there: no ratio above zero
  CHECK(meter.extremes().velocity_ratio == 0);
}

TEST_CASE("last() holds the latest sample's ratios, the largest over the joints, and zero after rest_at") {
  const Scalar dt = Scalar(0.001);
  TrajectoryMeter<2> meter(two_joint_limits(), dt);
  meter.rest_at({0, 0});
  // Joint 0 steps 1 mrad (v = 1 rad/s: 0.5 of its limit), joint 1 2 mrad (2 rad/s: 0.5 too), then 3 mrad.
  (void)meter.sample({Scalar(0.001), Scalar(0.002)}, 1);
  CHECK(meter.last().velocity_ratio == doctest::Approx(0.5).epsilon(tight));
  // From rest: a = v / dt, 1000 and 2000 rad/s^2 against 100: the larger, 20.
  CHECK(meter.last().acceleration_ratio == doctest::Approx(20).epsilon(tight));
  (void)meter.sample({Scalar(0.001), Scalar(0.005)}, 2);  // joint 0 stops, joint 1 at 3 rad/s
  CHECK(meter.last().velocity_ratio == doctest::Approx(0.75).epsilon(tight));
  // Joint 0: a = (0 - 1) / dt = -1000 rad/s^2, joint 1: a = (3 - 2) / dt = 1000: both 10 x their limit.
  CHECK(meter.last().acceleration_ratio == doctest::Approx(10).epsilon(tight));
  CHECK(meter.extremes().velocity_ratio == doctest::Approx(0.75).epsilon(tight));
  (void)meter.sample({Scalar(0.001), Scalar(0.005)}, 3);  // at rest: the velocity ratio of this sample is 0
  CHECK(meter.last().velocity_ratio == 0);
  CHECK(meter.extremes().velocity_ratio == doctest::Approx(0.75).epsilon(tight));  // the maximum stays
  meter.rest_at({0, 0});
  CHECK(meter.last().velocity_ratio == 0);
  CHECK(meter.last().jerk_ratio == 0);
}
