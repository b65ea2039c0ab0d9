#pragma once
// The fault campaign (issue 10): every fault is a case with a stated expected
// outcome, run on the FaultHarness (controller + simulated arm, lockstep, the
// in-process virtual bus) with the safety invariants checked every cycle.
// A case passes when its expected outcome is met, the fault is visible in the
// controller's report (or the bus counters), and every invariant holds.
//
// Host-only: results carry strings; the cycles themselves do not allocate.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "loom/sim/faults/harness.hpp"

namespace loom::faults {

struct CaseResult {
  std::string id;        ///< short name, e.g. "bus-drop-1"
  std::string fault;     ///< what was done, e.g. "bus: 1 % of frames dropped"
  std::string expected;  ///< the outcome the case requires
  std::string outcome;   ///< what happened (controller outcome, supervisor reason, targets)
  std::string injected;  ///< how often / what was injected, in words
  std::uint64_t injections = 0;
  bool expected_met = false;
  bool visible = false;  ///< the fault shows in the report or the counters
  std::string visible_as;
  Invariants invariants{};
  std::uint64_t cycles = 0;
  controller::Outcome controller_outcome = controller::Outcome::none;
  supervisor::Reason reason = supervisor::Reason::none;
  int joint = -1;
  std::size_t targets_reached = 0, targets_missed = 0, target_count = 0;
  std::string note;  ///< anything a reader of the table should know
  bool pass() const { return expected_met && visible && invariants.hold(); }
};

struct CaseInfo {
  const char* id;
  const char* group;  ///< bus, drive, hostile, command, process
  CaseResult (*run)(const panda::CubbyFabricModel& model);
};

/// Every case of the campaign, in the order of the issue.
std::span<const CaseInfo> campaign_cases();
const CaseInfo* find_case(const char* id);

/// The soak: a lockstep cubby tour of at least `cycles` control cycles, the
/// tour restarted (a new controller on the same buses, no heap) whenever it
/// ends, with random bus faults at a low rate on every frame. `progress` is
/// called about every 10 % (may be null).
struct SoakResult {
  std::uint64_t cycles = 0;
  std::uint32_t sessions = 0;  ///< controller runs (tours) started
  std::uint64_t targets_reached = 0, targets_missed = 0;
  std::uint32_t supervisor_stops = 0;               ///< tours ended by the supervisor
  std::uint32_t unexplained_stops = 0;              ///< ...for a reason no injected fault explains
  std::array<std::uint32_t, 64> stops_by_reason{};  ///< indexed by supervisor::Reason
  std::uint32_t other_ends = 0;  ///< tours that ended neither completed nor by the supervisor
  /// Allocations from the end of the set-up (harness built, drives powered, the first cycle run)
  /// to the end of the last cycle; only counted if run_soak was given an allocation counter.
  std::uint64_t allocations_after_start = 0;
  can::FaultCounters injected{};
  std::uint64_t feedback_missing = 0, unexpected = 0, send_failures = 0, error_frames_seen = 0;
  std::uint64_t duplicates_seen = 0;  ///< repeats the controller counted (BusReport::duplicates)
  std::uint64_t nmt_retries = 0;      ///< NMT resets sent again (ControllerReport::nmt_retries)
  std::uint64_t sdo_retries = 0;      ///< SDO start-up requests sent again (ControllerReport::sdo_retries)
  std::uint64_t sdo_stale_responses = 0;  ///< late SDO answers rejected
  Invariants invariants{};
  bool pass() const { return invariants.hold() && unexplained_stops == 0 && injected.total() > 0; }
};
/// `tour_targets`: how many of the reachable cubbies one tour visits (0: all of them, about 50 s).
SoakResult run_soak(const panda::CubbyFabricModel& model, std::uint64_t cycles, std::uint64_t seed,
                    void (*progress)(std::uint64_t done, std::uint64_t total) = nullptr,
                    std::size_t tour_targets = 0, std::uint64_t (*allocation_count)() = nullptr);

/// The README table (Markdown) of the results.
std::string format_table(const std::vector<CaseResult>& results);
std::string format_soak(const SoakResult& soak);
/// One line per case for a terminal / test log.
std::string describe(const CaseResult& r);

}  // namespace loom::faults
