#pragma once
// The fault campaign's safety invariants and the checker that judges them
// every cycle (the FaultHarness feeds it; tests feed it planted violations).
//
// Commanded: the positions the controller transmits while its supervisor
// commands motion or the safe stop, judged by backward differences at the
// period from the measured position at rest -- the rule the supervisor and
// libfranka's rate limiter use: v = (q_k - q_{k-1}) / dt, a and j likewise
// (supervisor::TrajectoryMeter, the same measurement the controller reports).
// Simulated: the arm's true joint positions and velocities (sim/dynamics), and
// its capsules against the scene (sim/scene ContactMonitor, independent of the
// fabric's own collision spheres).
//
// Host-only part of sim/; observe_* allocate nothing.
#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "loom/core/scalar.hpp"
#include "loom/platform/supervisor/joint_limits.hpp"
#include "loom/platform/supervisor/trajectory_meter.hpp"

namespace loom::sim::faults {

inline constexpr int invariant_joints = 7;

/// One invariant of the campaign.
enum class Invariant : std::uint8_t {
  command_position,      ///< commanded position inside the joint limits
  command_velocity,      ///< |v| <= v_max of the commanded trajectory
  command_acceleration,  ///< |a| <= a_max
  command_jerk,          ///< |j| <= j_max
  arm_position,          ///< the true arm's positions inside the limits
  arm_velocity,          ///< the true arm's |qd| <= v_max
  contact,               ///< no arm capsule touches the scene
  finite,                ///< no NaN/Inf in a command or the true state
};
inline constexpr int invariant_count = 8;
const char* to_string(Invariant i);

/// A set of invariants (bit i: Invariant i).
struct InvariantSet {
  std::uint16_t bits = 0;
  void add(Invariant i) { bits = static_cast<std::uint16_t>(bits | (1u << static_cast<unsigned>(i))); }
  bool has(Invariant i) const { return (bits >> static_cast<unsigned>(i)) & 1u; }
  bool empty() const { return bits == 0; }
  bool operator==(const InvariantSet&) const = default;
  static InvariantSet of(Invariant i) {
    InvariantSet s;
    s.add(i);
    return s;
  }
};

/// The invariants as worst values over a run.
struct Invariants {
  Scalar command_position_margin_rad = 1e9;  ///< min distance of a commanded position inside its limits
  Scalar command_velocity_ratio = 0;         ///< max |v| / v_max of the commanded trajectory
  Scalar command_acceleration_ratio = 0;     ///< max |a| / a_max
  Scalar command_jerk_ratio = 0;             ///< max |j| / j_max
  Scalar sim_position_margin_rad = 1e9;      ///< min distance of a true joint position inside its limits
  Scalar sim_velocity_ratio = 0;             ///< max |qd| / v_max of the true arm
  Scalar contact_depth_m = 0;                ///< deepest penetration of an arm capsule into the scene
  std::uint64_t contacts = 0;                ///< contact events (the simulator's check)
  std::uint64_t non_finite = 0;              ///< cycles with NaN/Inf in a command or the true state
  std::uint64_t judged_cycles = 0;           ///< cycles whose command was judged
  /// Not an invariant, a measurement: the largest |measured - previous command| of a joint over
  /// the judged cycles (the drives' following error plus the feedback's age).
  Scalar tracking_gap_rad = 0;

  /// The invariants that do not hold: a position outside its limits, a ratio above 1 (plus
  /// `tolerance` for rounding), a contact, a NaN.
  InvariantSet violated(Scalar tolerance = Scalar(1e-9)) const;
  /// Every invariant holds.
  bool hold(Scalar tolerance = Scalar(1e-9)) const { return violated(tolerance).empty(); }
  /// The largest of the ratios (1 = at a limit); a position outside its limits counts as > 1.
  Scalar worst_ratio() const;
};

/// "command jerk, contact" (empty string for none).
std::string describe(InvariantSet s);

/// Judges one run, cycle by cycle.
class InvariantChecker {
 public:
  using Joints = std::array<Scalar, invariant_joints>;
  InvariantChecker(const supervisor::JointLimits<invariant_joints>& limits, Scalar period_s)
      : limits_(limits), meter_(limits, period_s) {}

  /// The true arm this cycle.
  void observe_arm(const Joints& q, const Joints& qd);
  /// The simulator's contact record so far (events, deepest penetration).
  void observe_contacts(std::uint64_t events, Scalar max_depth_m);
  /// What was transmitted this cycle. `judged`: the supervisor commands motion or the safe
  /// stop; the first judged cycle of a stretch is differenced against `origin` at rest, the
  /// measured position the set-points were computed from (the controller's period computes them
  /// after its transmit, so they go out the period after that position was read). `measured`:
  /// this cycle's, against the previous cycle's command (tracking_gap_rad). A cycle that is not
  /// judged ends the stretch. `now_ns`: the cycle's time (where maxima occurred).
  void observe_command(bool judged, const Joints& sent, const Joints& measured, const Joints& origin,
                       std::uint64_t now_ns);
  /// The same with the set-points computed from this cycle's `measured`.
  void observe_command(bool judged, const Joints& sent, const Joints& measured, std::uint64_t now_ns = 0) {
    observe_command(judged, sent, measured, measured, now_ns);
  }
  /// Closes the cycle (counts it once if anything in it was not finite).
  void end_cycle();

  const Invariants& invariants() const { return inv_; }
  /// Resets the differences (a new controller process starts a new stretch).
  void restart_stretch() { judging_ = false; }

 private:
  supervisor::JointLimits<invariant_joints> limits_;
  supervisor::TrajectoryMeter<invariant_joints> meter_;
  Invariants inv_{};
  Joints previous_sent_{};
  bool judging_ = false;
  bool bad_this_cycle_ = false;
};

}  // namespace loom::sim::faults
