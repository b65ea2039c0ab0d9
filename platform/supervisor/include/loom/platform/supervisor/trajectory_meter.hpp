#pragma once
// The trajectory meter: how close a stream of commanded joint positions comes
// to the joint limits. Velocity, acceleration and jerk are backward differences
// at the period dt, from a configuration at rest (rest_at): the rule the
// supervisor judges commands by, and libfranka's rate limiter too. The meter
// only measures (worst ratios, where they happened, the smallest distance
// inside the position limits); judging and stopping stay with the supervisor.
//
//   v_k = (q_k - q_{k-1}) / dt,  a_k = (v_k - v_{k-1}) / dt,  j_k = (a_k - a_{k-1}) / dt
//   ratio = |x| / x_max per joint; the meter keeps the largest of each over every sample.
//
// Freestanding, header-only, no heap.
#include <array>
#include <cmath>
#include <cstdint>

#include "loom/core/scalar.hpp"
#include "loom/platform/supervisor/joint_limits.hpp"

namespace loom::supervisor {

/// The worst values a TrajectoryMeter saw.
struct TrajectoryExtremes {
  Scalar velocity_ratio = 0;      ///< max |v| / v_max over every joint and sample
  Scalar acceleration_ratio = 0;  ///< max |a| / a_max
  Scalar jerk_ratio = 0;          ///< max |j| / j_max
  int velocity_joint = -1, acceleration_joint = -1, jerk_joint = -1;  ///< where each maximum occurred
  std::uint64_t velocity_ns = 0, acceleration_ns = 0, jerk_ns = 0;    ///< ... and when (the sample's time)
  /// Smallest distance of a sampled position inside [min, max] (negative: outside), rad.
  Scalar position_margin_rad = Scalar(1e9);
  std::uint64_t samples = 0;     ///< samples measured
  std::uint64_t non_finite = 0;  ///< samples with a NaN/Inf position (those joints are skipped)
};

/// The ratios of one sample, the largest over the joints (TrajectoryMeter::last).
struct TrajectoryRatios {
  Scalar velocity_ratio = 0, acceleration_ratio = 0, jerk_ratio = 0;
};

/// Which maxima a sample raised (bits of TrajectoryMeter::sample's result).
enum TrajectoryRecord : unsigned {
  record_none = 0,
  record_velocity = 1u << 0,
  record_acceleration = 1u << 1,
  record_jerk = 1u << 2,
};

template <int N>
class TrajectoryMeter {
 public:
  /// `period_s`: the sampling period dt of the differences, s.
  TrajectoryMeter(const JointLimits<N>& limits, Scalar period_s) : limits_(limits), dt_(period_s) {}

  /// The next sample is differenced against `q`, at rest (zero velocity and acceleration).
  void rest_at(const std::array<Scalar, N>& q) {
    previous_q_ = q;
    previous_v_ = {};
    previous_a_ = {};
    last_ = {};
  }

  /// Measure the commanded positions `q` at `time_ns`. A joint whose value is NaN/Inf is
  /// skipped (its history kept) and the sample counted in non_finite. Returns the
  /// TrajectoryRecord bits of the maxima this sample raised.
  unsigned sample(const std::array<Scalar, N>& q, std::uint64_t time_ns) {
    unsigned raised = record_none;
    bool finite = true;
    last_ = {};
    for (int j = 0; j < N; ++j) {
      const Scalar qj = q[j];
      if (!std::isfinite(qj)) {
        finite = false;
        continue;
      }
      extremes_.position_margin_rad =
          std::fmin(extremes_.position_margin_rad,
                    std::fmin(qj - limits_.position_min[j], limits_.position_max[j] - qj));
      const Scalar v = (qj - previous_q_[j]) / dt_;
      const Scalar a = (v - previous_v_[j]) / dt_;
      const Scalar jerk = (a - previous_a_[j]) / dt_;
      last_.velocity_ratio = std::fmax(last_.velocity_ratio, std::fabs(v) / limits_.velocity_max[j]);
      last_.acceleration_ratio =
          std::fmax(last_.acceleration_ratio, std::fabs(a) / limits_.acceleration_max[j]);
      last_.jerk_ratio = std::fmax(last_.jerk_ratio, std::fabs(jerk) / limits_.jerk_max[j]);
      raised |= keep_max(std::fabs(v) / limits_.velocity_max[j], extremes_.velocity_ratio,
                         extremes_.velocity_joint, extremes_.velocity_ns, j, time_ns, record_velocity);
      raised |= keep_max(std::fabs(a) / limits_.acceleration_max[j], extremes_.acceleration_ratio,
                         extremes_.acceleration_joint, extremes_.acceleration_ns, j, time_ns,
                         record_acceleration);
      raised |= keep_max(std::fabs(jerk) / limits_.jerk_max[j], extremes_.jerk_ratio, extremes_.jerk_joint,
                         extremes_.jerk_ns, j, time_ns, record_jerk);
      previous_q_[j] = qj;
      previous_v_[j] = v;
      previous_a_[j] = a;
    }
    ++extremes_.samples;
    if (!finite) ++extremes_.non_finite;
    return raised;
  }

  const TrajectoryExtremes& extremes() const { return extremes_; }
  /// The ratios of the latest sample (zero after rest_at, until the next sample): what a
  /// plot of the ratios against time shows.
  const TrajectoryRatios& last() const { return last_; }
  const JointLimits<N>& limits() const { return limits_; }
  Scalar period_s() const { return dt_; }

 private:
  static unsigned keep_max(Scalar ratio, Scalar& best, int& joint, std::uint64_t& when, int j,
                           std::uint64_t time_ns, unsigned bit) {
    if (!(ratio > best)) return record_none;  // (NaN never raises a maximum)
    best = ratio;
    joint = j;
    when = time_ns;
    return bit;
  }

  JointLimits<N> limits_;
  Scalar dt_;
  std::array<Scalar, N> previous_q_{}, previous_v_{}, previous_a_{};
  TrajectoryExtremes extremes_{};
  TrajectoryRatios last_{};
};

}  // namespace loom::supervisor
