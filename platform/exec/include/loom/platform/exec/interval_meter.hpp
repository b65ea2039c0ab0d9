#pragma once
// The intervals of a periodic event as the producer saw it send the event: for
// SYNC, what the drives interpolate on (CiA 402 CSP, 0x60C2). Each event is
// recorded with the clock read just before its send and the time the send took
// (the clock read after it minus that before), so that a capture of the same
// frames (candump's kernel timestamps) can be compared with it: a frame's
// timestamp on the wire lies within its send, so every captured interval lies
// within [interval - max_send_ns, interval + max_send_ns] of the producer's.
//
// Freestanding, no heap: one fixed-size histogram (histogram.hpp).
#include <cstdint>

#include "loom/platform/exec/histogram.hpp"

namespace loom::exec {

class IntervalMeter {
 public:
  explicit IntervalMeter(std::uint64_t period_ns = 1'000'000) : period_ns_(period_ns) {}

  /// An event sent at `sent_ns` (the clock read just before the send) whose send took `send_ns`.
  void record(std::uint64_t sent_ns, std::uint64_t send_ns) {
    ++events_;
    if (send_ns > max_send_ns_) max_send_ns_ = send_ns;
    if (events_ > 1) {
      const std::uint64_t interval = sent_ns - last_ns_;
      const std::uint64_t deviation = interval > period_ns_ ? interval - period_ns_ : period_ns_ - interval;
      deviation_.record(deviation);
      deviation_sum_ns_ += deviation;
      interval_sum_ns_ += interval;
      if (events_ == 2 || interval < min_interval_ns_) min_interval_ns_ = interval;
      if (interval > max_interval_ns_) max_interval_ns_ = interval;
    }
    last_ns_ = sent_ns;
  }

  std::uint64_t period_ns() const { return period_ns_; }
  std::uint64_t events() const { return events_; }
  /// Intervals measured: events() - 1 (0 before the second event).
  std::uint64_t intervals() const { return events_ > 1 ? events_ - 1 : 0; }
  /// The shortest and longest interval (0 before the second event).
  std::uint64_t min_interval_ns() const { return min_interval_ns_; }
  std::uint64_t max_interval_ns() const { return max_interval_ns_; }
  std::uint64_t mean_interval_ns() const { return intervals() > 0 ? interval_sum_ns_ / intervals() : 0; }
  /// |interval - period|: the mean, a percentile (conservative, histogram.hpp) and the largest.
  std::uint64_t mean_deviation_ns() const { return intervals() > 0 ? deviation_sum_ns_ / intervals() : 0; }
  std::uint64_t deviation_percentile_ns(std::uint32_t ppm) const { return deviation_.percentile_ns(ppm); }
  std::uint64_t max_deviation_ns() const { return deviation_.max_ns(); }
  /// The longest send: the bound between the clock read and the frame's timestamp on the wire.
  std::uint64_t max_send_ns() const { return max_send_ns_; }

 private:
  std::uint64_t period_ns_;
  std::uint64_t events_ = 0;
  std::uint64_t last_ns_ = 0;
  std::uint64_t min_interval_ns_ = 0, max_interval_ns_ = 0;
  std::uint64_t interval_sum_ns_ = 0, deviation_sum_ns_ = 0;
  std::uint64_t max_send_ns_ = 0;
  Histogram<> deviation_{};
};

}  // namespace loom::exec
