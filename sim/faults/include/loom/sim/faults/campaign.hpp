#pragma once
// The fault campaign: every fault is a case with a stated expected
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

namespace loom::sim::faults {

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

/// Every case of the campaign, grouped: bus, drive, hostile, command, process.
std::span<const CaseInfo> campaign_cases();
const CaseInfo* find_case(const char* id);

/// The soak: a lockstep cubby tour of at least `cycles` control cycles, the
/// tour restarted (a new controller on the same buses, no heap) whenever it
/// ends, with random bus faults at a low rate on every frame. `progress` is
/// called about every 10 % (may be null).
/// How one tour of the soak ended (recorded in SoakResult::tours, first tour_capacity tours).
struct SoakTour {
  std::uint64_t start_cycle = 0, end_cycle = 0;  ///< harness cycles (end: the cycle it finished in)
  controller::Outcome outcome = controller::Outcome::none;  ///< none: still running at the end
  controller::StartupError startup_error = controller::StartupError::none;
  int startup_joint = -1;
  supervisor::Reason reason = supervisor::Reason::none;
  std::size_t reached = 0, missed = 0;
  std::array<Scalar, controller::joint_count> start_q{};  ///< the true arm's joints when the tour began
};
/// A contact the simulator reported during the soak, with where the tour was.
struct SoakContact {
  std::uint64_t cycle = 0;
  int link = 0, box = 0;     ///< sim::scene::panda_link_name(link); the scene's box index
  Scalar onset_depth_m = 0;  ///< the depth at the onset (the monitor keeps the deepest overall)
  std::uint32_t tour = 0;    ///< 0-based tour index
  int target = -1;           ///< the tour's current target index
  controller::Phase phase = controller::Phase::idle;
  Scalar fabric_clearance_m = 0;  ///< the fabric's smallest covering-sphere clearance at that cycle
  Scalar fitted_clearance_m = 0;  ///< ... and cuRobo-sphere clearance (the spheres its barrier acts on)
  int closest_point = -1;         ///< the fabric's collision point with fabric_clearance_m
  Scalar time_scale = 0;          ///< the motion generator's rate sigma
  unsigned limited = 0;           ///< the generator's panda::LimitFlags of the last step
};
inline constexpr std::size_t soak_tour_capacity = 256, soak_contact_capacity = 32;

struct SoakResult {
  std::uint64_t seed = 0;  ///< the bus faults' seed (run_soak's argument)
  std::uint64_t cycles = 0;
  std::uint32_t sessions = 0;  ///< controller runs (tours) started
  std::uint64_t targets_reached = 0, targets_missed = 0;
  std::uint32_t supervisor_stops = 0;               ///< tours ended by the supervisor
  std::uint32_t unexplained_stops = 0;              ///< ...for a reason no injected fault explains
  std::array<std::uint32_t, 64> stops_by_reason{};  ///< indexed by supervisor::Reason
  /// Tours whose start-up failed (the drives never enabled), by controller::StartupError. Random
  /// frame loss explains a boot-up that never came (each reset retried, all of them or the answers lost),
  /// a start-up write left unanswered by all its 1 + sdo_max_retries requests, and a supervisor
  /// refusal for feedback loss; any other start-up failure counts in unexplained_stops.
  std::uint32_t startup_failures = 0;
  std::array<std::uint32_t, 8> startup_failures_by_error{};
  /// Tours that ended neither completed, nor by the supervisor, nor in a failed start-up (a stop
  /// request, which the soak never makes): each is also an unexplained stop.
  std::uint32_t other_ends = 0;
  /// Allocations from the end of the set-up (harness built, drives powered, the first cycle run)
  /// to the end of the last cycle; only counted if run_soak was given an allocation counter.
  std::uint64_t allocations_after_start = 0;
  can::FaultCounters injected{};
  std::uint64_t feedback_missing = 0, unexpected = 0, send_failures = 0, error_frames_seen = 0;
  std::uint64_t duplicates_seen = 0;  ///< repeats the controller counted (BusReport::duplicates)
  std::uint64_t nmt_retries = 0;      ///< NMT resets sent again (ControllerReport::nmt_retries)
  std::uint64_t sdo_retries = 0;      ///< SDO start-up requests sent again (ControllerReport::sdo_retries)
  std::uint64_t sdo_stale_responses = 0;   ///< late SDO answers rejected
  std::uint64_t sdo_reconfigurations = 0;  ///< drives configured again after a reboot (ControllerReport)
  std::uint64_t stale_setpoints = 0;  ///< set-points the drives dropped as late or overtaken (sim/drives)
  Invariants invariants{};
  std::array<SoakTour, soak_tour_capacity> tours{};  ///< the first tour_count tours (capacity-bound)
  std::size_t tour_count = 0;
  std::array<SoakContact, soak_contact_capacity> contact_log{};
  std::size_t contact_count = 0;
  bool pass() const { return invariants.hold() && unexplained_stops == 0 && injected.total() > 0; }
};
/// Whether random frame loss explains a start-up failure (see SoakResult::startup_failures).
bool startup_failure_explained_by_frame_loss(const controller::StartupFailure& f);
/// Adds one tour's report to the soak's totals and classifies how it ended (`ended`: the tour
/// finished; false for the tour still running when the soak stops). No allocation.
void account_soak_tour(SoakResult& s, const controller::ControllerReport& rep, bool ended);

/// `tour_targets`: how many of the reachable cubbies one tour visits (0: all of them, about 50 s).
SoakResult run_soak(const panda::CubbyFabricModel& model, std::uint64_t cycles, std::uint64_t seed,
                    void (*progress)(std::uint64_t done, std::uint64_t total) = nullptr,
                    std::size_t tour_targets = 0, std::uint64_t (*allocation_count)() = nullptr);

/// The worst value of each invariant over several soaks, and the seed that gave it: ratios to a
/// limit (max), distances inside the position limits (min), contact depth (max), counts (sum).
struct InvariantExtremes {
  struct Worst {
    Scalar value = 0;
    std::uint64_t seed = 0;
  };
  Worst command_velocity_ratio, command_acceleration_ratio, command_jerk_ratio, sim_velocity_ratio;
  Worst command_position_margin_rad{Scalar(1e9), 0}, sim_position_margin_rad{Scalar(1e9), 0};
  Worst contact_depth_m;
  std::uint64_t contacts = 0, non_finite = 0, judged_cycles = 0;
  std::size_t runs = 0;
  void add(const Invariants& i, std::uint64_t seed);
};
InvariantExtremes worst_over(const std::vector<SoakResult>& soaks);

/// The table (Markdown) of the results: fault, injected, expected, outcome, worst invariant, result.
std::string format_table(const std::vector<CaseResult>& results);
/// The "worst invariant" cell: the largest ratio to a limit, the smallest distance to a position
/// limit, contacts, NaN, and the invariants violated ("-" if no command was judged).
std::string worst_invariant_text(const Invariants& invariants, bool judged);
std::string format_soak(const SoakResult& soak);
/// Markdown: one row per limit, the worst value over the soaks and the seed that gave it.
std::string format_soak_worst(const std::vector<SoakResult>& soaks);
/// JSON (one object, no newline): {"cases":[...],"passed":N,"failed":N,"soak":{...}|null,"soaks":[...],
/// "soak_worst":{...},"pass":...}: each case's columns and invariants; each soak's totals and
/// invariants ("soak": the one soak when exactly one ran; "soaks" and "soak_worst", the worst of
/// every invariant over them with its seed, only with soaks; "allocations_after_start" only where
/// they were counted).
std::string results_json(const std::vector<CaseResult>& cases, const std::vector<SoakResult>& soaks,
                         bool allocations_counted);
/// One line per tour that did not complete and per contact (for analysis; `scene` names the boxes).
std::string format_soak_details(const SoakResult& soak, const sim::scene::Scene& scene);
/// One line per case for a terminal / test log.
std::string describe(const CaseResult& r);

}  // namespace loom::sim::faults
