// The fault campaign's soak: a lockstep cubby tour (restarted whenever it ends) with random bus faults at a low
// rate on every frame -- zero invariant violations, zero allocations after start-up, and every
// supervisor stop explained by the injected faults. Environment: LOOM_SOAK_CYCLES sets the length
// (default 40,000, the normal suite), LOOM_SOAK_SEED the faults' seed (default 7), LOOM_SOAK_JSON a
// file the result is written to as JSON (loom-faults --json's layout). The extended suite runs
// the same program with 1,000,000 cycles (about 17 min of robot time) for each of seeds 1-10
// (test_sim_faults_soak_seed_N, ctest label "extended").
#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "loom/sim/faults/campaign.hpp"
#if LOOM_HAVE_COUNTER
#include "loom/test/alloc_counter.hpp"
#endif

using namespace loom;

namespace {
long positive_from_env(const char* name, long fallback, long most) {
  const char* text = std::getenv(name);
  if (text == nullptr) return fallback;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v <= 0 || v > most) {
    std::fprintf(stderr, "error: %s must be a positive integer (at most %ld), got '%s'\n", name, most, text);
    std::exit(2);
  }
  return v;
}
int soak_cycles() {
  return static_cast<int>(positive_from_env("LOOM_SOAK_CYCLES", 40000, 100000000));
}
std::uint64_t soak_seed() {
  return static_cast<std::uint64_t>(positive_from_env("LOOM_SOAK_SEED", 7, 1000000));
}

void progress(std::uint64_t done, std::uint64_t total) {
  std::printf("soak: %llu / %llu cycles\n", static_cast<unsigned long long>(done),
              static_cast<unsigned long long>(total));
  std::fflush(stdout);
}
}  // namespace

TEST_CASE("soak: random low-rate bus faults on a cubby tour never break an invariant") {
  const int cycles = soak_cycles();
  const std::uint64_t seed = soak_seed();
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  std::printf("soak: %d cycles, seed %llu\n", cycles,
              static_cast<unsigned long long>(seed));  // (stdout's buffer exists before the window)
#if LOOM_HAVE_COUNTER
  const sim::faults::SoakResult s = sim::faults::run_soak(model, cycles, seed, progress, 0, test::allocation_count);
  CHECK(s.allocations_after_start == 0);
  const bool counted = true;
#else
  const sim::faults::SoakResult s = sim::faults::run_soak(model, cycles, seed, progress);
  const bool counted = false;
#endif
  INFO(sim::faults::format_soak(s));
  std::printf("%s\n", sim::faults::format_soak(s).c_str());
  if (const char* path = std::getenv("LOOM_SOAK_JSON")) {
    std::FILE* f = std::fopen(path, "w");
    REQUIRE_MESSAGE(f != nullptr, "cannot write " << path);
    std::fprintf(f, "%s\n", sim::faults::results_json({}, {s}, counted).c_str());
    std::fclose(f);
  }
  CHECK(s.cycles >= static_cast<std::uint64_t>(cycles));
  CHECK(s.invariants.hold());
  CHECK(s.invariants.contacts == 0);
  CHECK(s.invariants.non_finite == 0);
  CHECK(s.unexplained_stops == 0);
  CHECK(s.targets_reached > 0);
  // Fault counters accounted for: the injector fired, and the controller saw losses.
  CHECK(s.injected.dropped > 0);
  CHECK(s.injected.duplicated > 0);
  CHECK(s.injected.delayed > 0);
  CHECK(s.injected.error_frames > 0);
  CHECK(s.feedback_missing > 0);
  CHECK(s.error_frames_seen > 0);
  CHECK(s.duplicates_seen > 0);
}

#if LOOM_HAVE_COUNTER
TEST_CASE("soak: no allocation after start-up, restarts of the controller included") {
  // One-cubby tours, so that the window crosses several controller restarts
  // (each a new PandaController constructed in place on the same buses).
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  const sim::faults::SoakResult s = sim::faults::run_soak(model, 15000, 3, nullptr, 1, test::allocation_count);
  INFO(sim::faults::format_soak(s));
  CHECK(s.sessions >= 3);
  CHECK(s.allocations_after_start == 0);
}
#endif

TEST_CASE("soak bookkeeping: every tour ending is classified, a failed start-up explicitly") {
  using controller::ControllerReport;
  using controller::Outcome;
  using controller::StartupError;
  sim::faults::SoakResult s;
  ControllerReport completed;
  completed.outcome = Outcome::completed;
  completed.targets_reached = 9;
  completed.targets_missed = 1;
  sim::faults::account_soak_tour(s, completed, true);
  // A boot-up that never came (every reset lost) and a start-up write whose every request was lost:
  // what the soak's random frame loss can do, counted as failed start-ups, not as "other".
  ControllerReport no_boot;
  no_boot.outcome = Outcome::startup_failed;
  no_boot.startup.error = StartupError::no_boot_up;
  no_boot.startup.joint = 3;
  sim::faults::account_soak_tour(s, no_boot, true);
  ControllerReport unanswered;
  unanswered.outcome = Outcome::startup_failed;
  unanswered.startup.error = StartupError::sdo_write_unanswered;
  sim::faults::account_soak_tour(s, unanswered, true);
  CHECK(s.targets_reached == 9);
  CHECK(s.targets_missed == 1);
  CHECK(s.startup_failures == 2);
  CHECK(s.startup_failures_by_error[static_cast<std::size_t>(StartupError::no_boot_up)] == 1);
  CHECK(s.startup_failures_by_error[static_cast<std::size_t>(StartupError::sdo_write_unanswered)] == 1);
  CHECK(s.other_ends == 0);
  CHECK(s.unexplained_stops == 0);
  CHECK(sim::faults::format_soak(s).find(
            "2 failed start-ups (no boot-up message after every NMT reset retry x1") != std::string::npos);
  // A drive's SDO abort is not something the soak injects: unexplained.
  ControllerReport aborted;
  aborted.outcome = Outcome::startup_failed;
  aborted.startup.error = StartupError::sdo_write_failed;
  sim::faults::account_soak_tour(s, aborted, true);
  CHECK(s.startup_failures == 3);
  CHECK(s.unexplained_stops == 1);
  // A stop request (the soak never makes one) is "other", and unexplained.
  ControllerReport requested;
  requested.outcome = Outcome::stopped_on_request;
  sim::faults::account_soak_tour(s, requested, true);
  CHECK(s.other_ends == 1);
  CHECK(s.unexplained_stops == 2);
  // The tour still running when the soak ends is neither.
  ControllerReport running;
  sim::faults::account_soak_tour(s, running, false);
  CHECK(s.other_ends == 1);
  CHECK(s.unexplained_stops == 2);
  CHECK(!s.pass());
}

namespace {
// The tour of run_soak (every reachable cubby) from `q0`, no bus faults, 30,000 cycles.
controller::ControllerReport tour_from(const panda::CubbyFabricModel& model, const double (&q0)[7],
                                       sim::faults::Invariants& inv) {
  sim::faults::HarnessConfig config = sim::faults::default_harness_config(model);
  for (int j = 0; j < panda::dof; ++j) config.arm.q0(j) = q0[j];
  std::vector<controller::Target> tour;
  for (const panda::Cubby& c : model.scene.cubbies) {
    controller::Target t;
    if (c.reachable && controller::make_cubby_target(model.scene, c.name, t)) tour.push_back(t);
  }
  sim::faults::FaultHarness h(model, config, tour);
  h.start();
  h.run(30000);  // past the contact's cycle (20,215) and the third target
  inv = h.invariants();
  return h.controller().report();
}
}  // namespace

TEST_CASE("soak regression: the tour from the posture of the soak's contact") {
  // The 1,000,000-cycle soak (seed 1) at 158dbf7: its 16th tour started from this posture (the
  // true arm, printed to 4 decimals by loom-faults --soak) and 20,215 cycles later, on its way to
  // the third cubby (front-low-right) at full rate (time scale 1, no generator limit), Franka's
  // finger capsule touched wall2, 0.3 mm deep, while the cuRobo spheres the barrier acted on kept
  // 35.7 mm: the capsule spans the gap between the open fingers, which no cuRobo sphere covers.
  const double q0[] = {-1.6766, -0.1300, 0.0541, -1.9910, -0.2367, 3.3704, 0.3025};
  sim::faults::Invariants inv;
  SUBCASE("the default fabric: no contact, with 4.4 mm of covering-sphere clearance (measured)") {
    const controller::ControllerReport rep = tour_from(panda::make_cubby_fabric_model(), q0, inv);
    INFO("contacts " << inv.contacts << ", fabric clearance " << rep.min_clearance_m << " m");
    CHECK(inv.hold());
    // The covering spheres' clearance bounds the capsules' from below (capsule_cover.hpp).
    CHECK(rep.min_clearance_m > 0);
    CHECK(rep.targets_reached >= 2);
  }
  SUBCASE("the finger capsule's barrier keeps more than one covering inflation (5 mm)") {
    panda::CubbyFabricParams params;
    params.cover_barrier_capsules = panda::finger_capsule_bit;
    const controller::ControllerReport rep = tour_from(panda::make_cubby_fabric_model({}, params), q0, inv);
    INFO("contacts " << inv.contacts << ", fabric clearance " << rep.min_clearance_m << " m");
    CHECK(inv.hold());
    CHECK(rep.min_clearance_m > Scalar(panda::capsule_cover_inflation_m));  // measured: 27 mm
    CHECK(rep.targets_reached >= 2);
  }
}
