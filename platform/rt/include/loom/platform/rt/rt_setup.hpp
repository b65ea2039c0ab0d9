#pragma once
// Real-time setup of the calling thread on Linux. Each step reports whether it
// worked or exactly why not (e.g. missing privileges); a failed step never
// stops the others, and the control loop runs either way -- the report says
// what it runs without.
#include <cstddef>
#include <cstdint>

#include "loom/platform/exec/text.hpp"

namespace loom::rt {

enum class RtStep : std::uint8_t { lock_memory, fifo_priority, cpu_affinity, stack_prefault, dma_latency };
inline constexpr std::size_t rt_step_count = 5;

constexpr const char* to_string(RtStep s) {
  switch (s) {
    case RtStep::lock_memory:
      return "mlockall";
    case RtStep::fifo_priority:
      return "SCHED_FIFO";
    case RtStep::cpu_affinity:
      return "CPU affinity";
    case RtStep::stack_prefault:
      return "stack prefault";
    case RtStep::dma_latency:
      return "/dev/cpu_dma_latency";
  }
  return "unknown";
}

struct RtOptions {
  bool lock_memory = true;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  int fifo_priority = 80;   ///< SCHED_FIFO priority of this thread (1..99), 0 = leave the policy
  int cpu = -1;             ///< pin this thread to one CPU, -1 = leave the affinity
  std::size_t prefault_stack_bytes = 256 * 1024;  ///< touch this much stack now (0 = skip)
  bool dma_latency = true;                        ///< hold /dev/cpu_dma_latency at dma_latency_us
  std::int32_t dma_latency_us = 0;                ///< 0: keep CPUs out of deep idle states
};

struct StepReport {
  RtStep step = RtStep::lock_memory;
  bool requested = false;
  bool ok = false;
  int error = 0;          ///< errno of the failing call, 0 on success or when skipped
  char detail[192] = {};  ///< what was done, or why it failed and what would fix it
};

class RtSetup {
 public:
  RtSetup() = default;
  RtSetup(const RtSetup&) = delete;
  RtSetup& operator=(const RtSetup&) = delete;
  /// Closes /dev/cpu_dma_latency, which gives the latency request back.
  ~RtSetup();

  /// Runs every requested step in order; returns true if all requested steps worked.
  bool apply(const RtOptions& options);

  const StepReport& report(RtStep s) const { return reports_[static_cast<std::size_t>(s)]; }
  bool all_ok() const;

  /// apply(), then the report under a heading, and a warning line when a step
  /// failed (the programs run on without it). Returns apply()'s result.
  template <exec::Sink S>
  bool apply_and_print(const RtOptions& options, S& sink) {
    const bool all = apply(options);
    sink("real-time setup:\n");
    print(sink);
    if (!all) sink("  (the loop runs without the failed steps: expect larger latencies)\n");
    return all;
  }

  /// One line per step: "  [ok]   mlockall: ..." / "  [FAIL] SCHED_FIFO: ..." / "  [skip] ...".
  template <exec::Sink S>
  void print(S& sink) const {
    for (const StepReport& r : reports_) {
      exec::FixedText<256> line;
      line.append(!r.requested ? "  [skip] " : r.ok ? "  [ok]   " : "  [FAIL] ");
      line.append(to_string(r.step)).append(": ").append(r.detail).append('\n');
      sink(line.c_str());
    }
  }

 private:
  StepReport reports_[rt_step_count] = {};
  int dma_fd_ = -1;
};

}  // namespace loom::rt
