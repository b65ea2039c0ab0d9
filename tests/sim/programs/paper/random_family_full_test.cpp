// The validation set of the random cubby family (docs/tuning.md): problems 0-999 of seed 2 on the
// sim plant (loom-panda's controller against the simulated arm), about 18 minutes of CPU, so
// labels "extended" and "experiment" (scripts/test --extended). The goal: at least 99 % reached
// and no contact. The fabric does not reach it yet (docs/tuning.md, "Measured on the defaults"),
// so the case is expected to fail; doctest reports it as a failure the day it passes, and the
// decorator must then go.
#include <doctest/doctest.h>

#include "loom/sim/paper/cubbies.hpp"

namespace paper = loom::sim::paper;

TEST_CASE("the random family's validation set: at least 99 % reached, no contact" * doctest::should_fail()) {
  const paper::RandomSweepResult r = paper::run_random(2, 0, 1000, paper::CubbyRunOptions{});
  REQUIRE(r.n == 1000);
  INFO(r.successes << " of " << r.n << ", " << r.contacts << " with contact, mean time " << r.mean_time_s
                   << " s");
  CHECK(r.success_rate() >= 0.99);
  CHECK(r.contacts == 0);
  CHECK(r.limit_violations == 0);
}
