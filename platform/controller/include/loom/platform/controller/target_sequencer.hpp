#pragma once
// The tour of targets: one goal after another, each reached (close and slow
// enough), held for a dwell time, then the next; a goal not reached within its
// time limit is given up, and a goal the caller refuses (no motion can reach it)
// is given up at once, before any motion toward it. The sequencer keeps the
// record of the tour (TourRecord: per target its outcome, time, clearance, final
// error, path length) and tells its client what happened.
//
// Robot-neutral: Target is any copyable type (the Panda controller's has a cubby
// goal and a name), Refusal an enum whose value-initialised member means "not
// refused". The client, given to begin() and track(), provides
//   Refusal refusal_of(const Target&);         // why no motion can reach it, or Refusal{}
//   void start_goal(const Target&);            // the trajectory source takes it as its goal
//   void on_tour_event(TourEvent, int index);  // started / reached / missed / tour done (-1)
// Freestanding, header-only, no heap.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "loom/core/scalar.hpp"

namespace loom::controller {

enum class TargetOutcome : std::uint8_t { pending, active, reached, missed };

/// One target's line of the tour record.
template <class Target, class Refusal>
struct TargetRecord {
  Target target{};
  TargetOutcome outcome = TargetOutcome::pending;
  Scalar time_s = 0;           ///< from the goal change to reached (or to giving up)
  Scalar min_clearance_m = 0;  ///< smallest clearance on the way (TourProgress::clearance_m)
  Scalar final_error_m = 0;    ///< distance to the target when reached / given up (NaN: refused)
  Scalar path_length_m = 0;    ///< path length of the tracked point on the way
  Refusal refusal{};           ///< set when the target was given up at once
};

/// The record of a tour.
template <class Target, class Refusal, std::size_t Capacity>
struct TourRecord {
  std::size_t target_count = 0;
  std::size_t targets_reached = 0;
  std::size_t targets_missed = 0;   ///< not reached in time, or refused (counted in both)
  std::size_t targets_refused = 0;  ///< given up at once, before any motion (TargetRecord::refusal)
  std::array<TargetRecord<Target, Refusal>, Capacity> targets{};
  Scalar min_clearance_m = 0;  ///< over every tracked step, between targets too
};

struct TourOptions {
  /// A target is reached when the tracked point is this close (paper: success within 1 cm) ...
  Scalar reached_distance_m = Scalar(0.01);
  /// ... and moves slower than this.
  Scalar reached_speed_m_s = Scalar(0.02);
  /// Time to stay at a reached target before the next goal is set.
  std::uint64_t dwell_ns = 200'000'000;
  /// A target not reached within this time is given up (counted as missed) and the tour goes on.
  std::uint64_t time_limit_ns = 20'000'000'000ull;
};

/// What one step of the motion showed (the caller measures it: for the Panda, the fabric's
/// end effector and collision spheres).
struct TourProgress {
  Vec<3> position = Vec<3>::Zero();  ///< the tracked point (path length), m
  Scalar error_m = 0;                ///< its distance to the current goal, m
  Scalar speed_m_s = 0;              ///< its speed, m/s
  Scalar clearance_m = 0;            ///< smallest clearance to the obstacles in this step, m
};

enum class TourEvent : std::uint8_t {
  target_started,  ///< the target became the goal
  target_reached,  ///< close and slow enough (its record has time, clearance, error)
  target_missed,   ///< not reached in time, or refused at once (its record's refusal)
  tour_done,       ///< no target left (index -1)
};

template <class Target, class Refusal, std::size_t Capacity>
class TargetSequencer {
 public:
  using Record = TourRecord<Target, Refusal, Capacity>;

  /// `record` (kept by the caller, e.g. inside its report) must outlive the sequencer.
  TargetSequencer(Record& record, const TourOptions& options) : record_(&record), options_(options) {}

  /// Set the tour; false if there are more than Capacity targets.
  [[nodiscard]] bool set_targets(std::span<const Target> targets) {
    if (targets.size() > Capacity) return false;
    record_->target_count = targets.size();
    for (std::size_t i = 0; i < targets.size(); ++i) {
      record_->targets[i] = TargetRecord<Target, Refusal>{};
      record_->targets[i].target = targets[i];
    }
    return true;
  }

  /// Begin the tour with its first target at now_ns (or end it at once if it has none).
  template <class Client>
  void begin(std::uint64_t now_ns, Client& client) {
    begin_at(0, now_ns, client);
  }

  /// One step of motion at now_ns: the clearance and path are recorded, and the current target
  /// is reached (then, after the dwell, the next one begins) or given up after its time limit.
  template <class Client>
  void track(const TourProgress& p, std::uint64_t now_ns, Client& client) {
    if (steps_ == 0 || p.clearance_m < record_->min_clearance_m) record_->min_clearance_m = p.clearance_m;
    ++steps_;
    if (index_ < 0) return;
    TargetRecord<Target, Refusal>& r = record_->targets[static_cast<std::size_t>(index_)];
    r.min_clearance_m = std::fmin(r.min_clearance_m, p.clearance_m);
    if (have_last_position_) r.path_length_m += (p.position - last_position_).norm();
    last_position_ = p.position;
    have_last_position_ = true;
    if (!reached_) {
      if (p.error_m < options_.reached_distance_m && p.speed_m_s < options_.reached_speed_m_s) {
        reached_ = true;
        reached_ns_ = now_ns;
        r.time_s = seconds(age(now_ns, start_ns_));
        r.final_error_m = p.error_m;
        r.outcome = TargetOutcome::reached;
        ++record_->targets_reached;
        client.on_tour_event(TourEvent::target_reached, index_);
      } else if (age(now_ns, start_ns_) > options_.time_limit_ns) {
        r.outcome = TargetOutcome::missed;
        r.time_s = seconds(age(now_ns, start_ns_));
        r.final_error_m = p.error_m;
        ++record_->targets_missed;
        client.on_tour_event(TourEvent::target_missed, index_);
        begin_at(index_ + 1, now_ns, client);
      }
    } else if (age(now_ns, reached_ns_) >= options_.dwell_ns) {
      begin_at(index_ + 1, now_ns, client);
    }
  }

  /// The current target's index, -1 before the tour and after its end.
  int current() const { return index_; }
  const Record& record() const { return *record_; }
  const TourOptions& options() const { return options_; }

 private:
  static constexpr Scalar seconds(std::uint64_t ns) { return static_cast<Scalar>(ns) * Scalar(1e-9); }
  static constexpr std::uint64_t age(std::uint64_t now, std::uint64_t then) { return now > then ? now - then : 0; }

  template <class Client>
  void begin_at(int index, std::uint64_t now_ns, Client& client) {
    // A target no motion can reach is given up at once, the motion left where it is, and the
    // next one taken (a loop, not recursion: every target of the tour may be refused).
    for (; static_cast<std::size_t>(index) < record_->target_count; ++index) {
      index_ = index;
      start_ns_ = now_ns;
      reached_ = false;
      TargetRecord<Target, Refusal>& r = record_->targets[static_cast<std::size_t>(index)];
      r.refusal = client.refusal_of(r.target);
      if (r.refusal == Refusal{}) {
        r.outcome = TargetOutcome::active;
        r.min_clearance_m = Scalar(1e9);
        client.start_goal(r.target);
        client.on_tour_event(TourEvent::target_started, index);
        return;
      }
      r.outcome = TargetOutcome::missed;
      r.final_error_m = std::numeric_limits<Scalar>::quiet_NaN();  // no distance to a refused goal
      ++record_->targets_missed;
      ++record_->targets_refused;
      client.on_tour_event(TourEvent::target_missed, index);
    }
    index_ = -1;
    client.on_tour_event(TourEvent::tour_done, -1);
  }

  Record* record_;
  TourOptions options_;
  int index_ = -1;
  std::uint64_t start_ns_ = 0, reached_ns_ = 0;
  bool reached_ = false;
  Vec<3> last_position_ = Vec<3>::Zero();
  bool have_last_position_ = false;
  std::uint64_t steps_ = 0;
};

}  // namespace loom::controller
