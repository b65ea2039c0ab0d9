// The soak of issue 10: a lockstep cubby tour (restarted whenever it ends) with
// random bus faults at a low rate on every frame -- zero invariant violations,
// zero allocations after start-up, and every supervisor stop explained by the
// injected faults. The environment variable LOOM_SOAK_CYCLES sets the length
// (default 40,000, the normal suite); test_sim_faults_soak_extended runs the same
// program with 1,000,000 (about 17 min of robot time, ctest label "extended").
#include <doctest/doctest.h>

#include <cstdio>
#include <cstdlib>

#include "loom/sim/faults/campaign.hpp"
#if LOOM_HAVE_COUNTER
#include "loom/test/alloc_counter.hpp"
#endif

using namespace loom;

namespace {
int soak_cycles() {
  const char* text = std::getenv("LOOM_SOAK_CYCLES");
  if (text == nullptr) return 40000;
  char* end = nullptr;
  const long cycles = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || cycles <= 0 || cycles > 100000000) {
    std::fprintf(stderr, "error: LOOM_SOAK_CYCLES must be a positive integer (at most 1e8), got '%s'\n", text);
    std::exit(2);
  }
  return static_cast<int>(cycles);
}

void progress(std::uint64_t done, std::uint64_t total) {
  std::printf("soak: %llu / %llu cycles\n", static_cast<unsigned long long>(done),
              static_cast<unsigned long long>(total));
  std::fflush(stdout);
}
}  // namespace

TEST_CASE("soak: random low-rate bus faults on a cubby tour never break an invariant") {
  const int cycles = soak_cycles();
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  std::printf("soak: %d cycles\n", cycles);  // (stdout's buffer exists before the window)
#if LOOM_HAVE_COUNTER
  const faults::SoakResult s =
      faults::run_soak(model, cycles, 7, progress, 0, test::allocation_count);
  CHECK(s.allocations_after_start == 0);
#else
  const faults::SoakResult s = faults::run_soak(model, cycles, 7, progress);
#endif
  INFO(faults::format_soak(s));
  std::printf("%s\n", faults::format_soak(s).c_str());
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
}

#if LOOM_HAVE_COUNTER
TEST_CASE("soak: no allocation after start-up, restarts of the controller included") {
  // One-cubby tours, so that the window crosses several controller restarts
  // (each a new PandaController constructed in place on the same buses).
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  const faults::SoakResult s = faults::run_soak(model, 15000, 3, nullptr, 1, test::allocation_count);
  INFO(faults::format_soak(s));
  CHECK(s.sessions >= 3);
  CHECK(s.allocations_after_start == 0);
}
#endif
