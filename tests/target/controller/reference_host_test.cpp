// The whole-cycle run on this machine against the recorded reference
// (controller_reference.bin, recorded on x86-64): every frame byte for byte and
// every target count equal, here and under qemu-aarch64 (preset aarch64);
// whole_cycle.hpp says why that holds.
// A failure on x86-64 means the controller's behaviour changed: re-record with
//   cmake --build build --target record_controller_reference &&
//   build/bin/record_controller_reference tests/target/controller/controller_reference.bin
#include <doctest/doctest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "whole_cycle.hpp"

namespace {
std::vector<loom::firmware::ControllerCycleRecord> read_reference() {
  const std::string path = LOOM_SOURCE_DIR "/tests/target/controller/controller_reference.bin";
  std::vector<loom::firmware::ControllerCycleRecord> records;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  REQUIRE_MESSAGE(f != nullptr, "missing " << path);
  loom::firmware::ControllerCycleRecord r;
  while (std::fread(&r, sizeof r, 1, f) == 1) records.push_back(r);
  std::fclose(f);
  return records;
}
}  // namespace

TEST_CASE("the whole control cycle reproduces the recorded run: start-up, enable, a tour to one cubby, quick stop") {
  const auto reference = read_reference();
  REQUIRE(reference.size() > 100);
  static loom::firmware::WholeCycleRun run;
  REQUIRE(run.start() == loom::controller::StartupError::none);
  loom::firmware::RunComparison c;
  loom::firmware::ControllerCycleRecord r;
  std::size_t n = 0;
  for (; !run.finished() && n < reference.size() + 1000; ++n) {
    run.step(r);
    if (n < reference.size()) loom::firmware::compare_cycle(reference[n], r, c);
  }
  c.same_length = n == reference.size();
  const auto& rep = run.controller().report();
  INFO("cycles " << n << " (reference " << reference.size() << "), frame mismatches " << c.frame_mismatches
                 << ", target counts differing " << c.count_differences << " (max " << c.max_count_difference
                 << ")");
  CHECK(rep.outcome == loom::controller::Outcome::completed);
  CHECK(rep.targets_reached == 1);
  CHECK(rep.drives_quick_stopped);
  CHECK(c.within_tolerance());
  MESSAGE("cycles " << n << ", target counts differing " << c.count_differences << " (max "
                    << c.max_count_difference << ")");
}
