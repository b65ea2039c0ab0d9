#pragma once
// The deterministic cyclic executive: one release every period on an absolute
// grid (release_k = start + k * period, never "now + period", so that wake-up
// latency does not accumulate into drift), and the same fixed phases in the
// same order every cycle:
//   receive -> transmit -> SYNC -> estimate -> supervise (pre) -> compute -> supervise (post)
// The cycle begins by reading what arrived during the sleep (the answers to the previous SYNC),
// then sends its output -- the set-points the previous cycle computed, and the SYNC that latches
// them (CiA 301 synchronous PDOs) -- before any computation. So the SYNC leaves at the same point
// of every period, a drain of the receive queues after the wake-up, and the period on the wire
// carries the wake-up latency, never the compute time's variation; and what is read is exactly
// what answered the previous SYNC (a drive answering this period's SYNC within microseconds
// cannot slip into this cycle's reading). Then the feedback is decoded and the next set-points computed, to go
// out at the next wake-up.
//
// Overrun policy: a cycle that ends after its deadline (release + deadline_ns,
// the period by default) is counted as late; if it also ran past the next
// release, the schedule skips the whole periods it ran into and resumes on the
// grid -- it never runs a burst of catch-up cycles. `max_consecutive_misses`
// late cycles in a row report a timing fault to the cycle (once per streak),
// whose supervisor then brings the robot to a safe stop; the executive itself
// keeps running so that the stop can be commanded.
//
// Freestanding, no heap: all measurements live in fixed-size histograms.
#include <concepts>
#include <cstddef>
#include <cstdint>

#include "loom/platform/exec/clock.hpp"
#include "loom/platform/exec/histogram.hpp"

namespace loom::exec {

/// The fixed phases of a cycle, in execution order.
enum class Phase : std::uint8_t { receive, transmit, sync, estimate, supervise_pre, compute, supervise_post };
inline constexpr std::size_t phase_count = 7;

constexpr const char* to_string(Phase p) {
  switch (p) {
    case Phase::receive:
      return "receive";
    case Phase::transmit:
      return "transmit";
    case Phase::sync:
      return "sync";
    case Phase::estimate:
      return "estimate";
    case Phase::supervise_pre:
      return "supervise-pre";
    case Phase::compute:
      return "compute";
    case Phase::supervise_post:
      return "supervise-post";
  }
  return "unknown";
}

/// What every phase of cycle k is told.
struct CycleContext {
  std::uint64_t index = 0;       ///< cycles run before this one
  std::uint64_t release_ns = 0;  ///< the grid time this cycle was scheduled for
  std::uint64_t wake_ns = 0;     ///< when it actually started
  std::uint64_t period_ns = 0;
  std::uint32_t skipped_before = 0;      ///< periods skipped right before this cycle
  std::uint32_t consecutive_misses = 0;  ///< late cycles in a row before this one
};

/// Reported once when the number of late cycles in a row reaches the limit.
struct TimingFault {
  std::uint64_t cycle_index = 0;
  std::uint32_t consecutive_misses = 0;
  std::uint64_t last_overrun_ns = 0;  ///< how far the last late cycle ran past its deadline
};

/// The phases as member functions of one type (no std::function, no virtual
/// calls): the executive is a template over it and the calls inline.
template <typename C>
concept CyclePhases = requires(C& c, const CycleContext& ctx, const TimingFault& fault) {
  c.receive(ctx);
  c.transmit(ctx);
  c.sync(ctx);
  c.estimate(ctx);
  c.supervise_pre(ctx);
  c.compute(ctx);
  c.supervise_post(ctx);
  c.on_timing_fault(fault);
};

struct ExecutiveConfig {
  std::uint64_t period_ns = 1'000'000;  ///< 1 kHz by default
  /// A cycle must finish within this time after its release; 0 means one period.
  std::uint64_t deadline_ns = 0;
  /// Late cycles in a row that report a timing fault (0 never reports).
  std::uint32_t max_consecutive_misses = 3;
};

using LatencyHistogram = Histogram<>;

struct ExecutiveStats {
  LatencyHistogram wake_latency;  ///< wake - release
  LatencyHistogram compute_time;  ///< wake to the end of the last phase (all phases)
  LatencyHistogram cycle_time;    ///< wake to the next cycle's wake
  LatencyHistogram phase_time[phase_count];
  std::uint64_t cycles = 0;
  std::uint64_t late_cycles = 0;
  std::uint64_t skipped_periods = 0;
  std::uint32_t consecutive_misses = 0;
  std::uint32_t max_consecutive_misses = 0;
  std::uint64_t timing_faults = 0;
  std::uint64_t max_overrun_ns = 0;

  void reset() {
    wake_latency.reset();
    compute_time.reset();
    cycle_time.reset();
    for (auto& h : phase_time) h.reset();
    cycles = late_cycles = skipped_periods = timing_faults = max_overrun_ns = 0;
    consecutive_misses = max_consecutive_misses = 0;
  }
};

/// What one step() did.
struct CycleReport {
  std::uint64_t release_ns = 0;
  std::uint64_t wake_ns = 0;
  std::uint64_t end_ns = 0;
  bool late = false;
  std::uint32_t skipped_periods = 0;  ///< whole periods skipped after this cycle
  bool timing_fault = false;          ///< this cycle reported a timing fault
};

template <Clock ClockT, CyclePhases CycleT>
class Executive {
 public:
  Executive(ClockT& clock, CycleT& cycle, const ExecutiveConfig& config = {})
      : clock_(clock), cycle_(cycle), config_(config) {
    if (config_.period_ns == 0) config_.period_ns = 1;  // a zero period would never advance the grid
    if (config_.deadline_ns == 0) config_.deadline_ns = config_.period_ns;
  }

  /// Puts the first release one period from now.
  void start() { start_at(clock_.now_ns() + config_.period_ns); }
  void start_at(std::uint64_t first_release_ns) {
    next_release_ns_ = first_release_ns;
    started_ = true;
    have_previous_wake_ = false;
  }

  /// Sleeps until the next release and runs one cycle. Starts the schedule if
  /// start() was not called.
  CycleReport step() {
    if (!started_) start();
    CycleReport report;
    const std::uint64_t release = next_release_ns_;
    clock_.sleep_until(release);
    const std::uint64_t wake = clock_.now_ns();
    report.release_ns = release;
    report.wake_ns = wake;
    stats_.wake_latency.record(wake > release ? wake - release : 0);
    if (have_previous_wake_) stats_.cycle_time.record(wake - previous_wake_ns_);
    previous_wake_ns_ = wake;
    have_previous_wake_ = true;

    CycleContext ctx;
    ctx.index = stats_.cycles;
    ctx.release_ns = release;
    ctx.wake_ns = wake;
    ctx.period_ns = config_.period_ns;
    ctx.skipped_before = skipped_last_;
    ctx.consecutive_misses = stats_.consecutive_misses;

    std::uint64_t t = wake;
    t = timed(Phase::receive, t, [&] { cycle_.receive(ctx); });
    t = timed(Phase::transmit, t, [&] { cycle_.transmit(ctx); });
    t = timed(Phase::sync, t, [&] { cycle_.sync(ctx); });
    t = timed(Phase::estimate, t, [&] { cycle_.estimate(ctx); });
    t = timed(Phase::supervise_pre, t, [&] { cycle_.supervise_pre(ctx); });
    t = timed(Phase::compute, t, [&] { cycle_.compute(ctx); });
    t = timed(Phase::supervise_post, t, [&] { cycle_.supervise_post(ctx); });
    const std::uint64_t end = t;
    report.end_ns = end;
    stats_.compute_time.record(end - wake);
    ++stats_.cycles;

    // Next release: the first grid point at or after the end of this cycle.
    const std::uint64_t period = config_.period_ns;
    std::uint64_t periods_ahead = 1;
    if (end > release + period) periods_ahead = (end - release + period - 1) / period;
    skipped_last_ = static_cast<std::uint32_t>(periods_ahead - 1);
    next_release_ns_ = release + periods_ahead * period;
    report.skipped_periods = skipped_last_;
    stats_.skipped_periods += skipped_last_;

    if (end > release + config_.deadline_ns) {
      report.late = true;
      const std::uint64_t overrun = end - (release + config_.deadline_ns);
      if (overrun > stats_.max_overrun_ns) stats_.max_overrun_ns = overrun;
      ++stats_.late_cycles;
      ++stats_.consecutive_misses;
      if (stats_.consecutive_misses > stats_.max_consecutive_misses)
        stats_.max_consecutive_misses = stats_.consecutive_misses;
      if (config_.max_consecutive_misses != 0 &&
          stats_.consecutive_misses == config_.max_consecutive_misses) {
        TimingFault fault;
        fault.cycle_index = ctx.index;
        fault.consecutive_misses = stats_.consecutive_misses;
        fault.last_overrun_ns = overrun;
        ++stats_.timing_faults;
        report.timing_fault = true;
        cycle_.on_timing_fault(fault);
      }
    } else {
      stats_.consecutive_misses = 0;
    }
    return report;
  }

  /// Runs up to `cycles` cycles; returns how many ran (fewer if a phase called
  /// request_stop()).
  std::uint64_t run(std::uint64_t cycles) {
    stop_requested_ = false;
    std::uint64_t n = 0;
    while (n < cycles && !stop_requested_) {
      step();
      ++n;
    }
    return n;
  }

  /// Ends run() after the current cycle (safe to call from a phase).
  void request_stop() { stop_requested_ = true; }

  const ExecutiveStats& stats() const { return stats_; }
  ExecutiveStats& stats() { return stats_; }
  const ExecutiveConfig& config() const { return config_; }
  std::uint64_t next_release_ns() const { return next_release_ns_; }

 private:
  template <typename F>
  std::uint64_t timed(Phase phase, std::uint64_t start, F&& run_phase) {
    run_phase();
    const std::uint64_t end = clock_.now_ns();
    stats_.phase_time[static_cast<std::size_t>(phase)].record(end - start);
    return end;
  }

  ClockT& clock_;
  CycleT& cycle_;
  ExecutiveConfig config_;
  ExecutiveStats stats_;
  std::uint64_t next_release_ns_ = 0;
  std::uint64_t previous_wake_ns_ = 0;
  std::uint32_t skipped_last_ = 0;
  bool started_ = false;
  bool have_previous_wake_ = false;
  bool stop_requested_ = false;
};

}  // namespace loom::exec
