// The executive under a simulated clock: every time below is exact because the
// clock moves only when the test says so (no wall-clock assertion anywhere).
#include "loom/platform/exec/executive.hpp"

#include <doctest/doctest.h>

#include <array>
#include <cstdint>
#include <string>

#include "loom/platform/exec/report.hpp"
#include "loom/platform/exec/simulated_clock.hpp"

namespace {

using loom::exec::CycleContext;
using loom::exec::Executive;
using loom::exec::ExecutiveConfig;
using loom::exec::SimulatedClock;
using loom::exec::TimingFault;

constexpr std::uint64_t ms = 1'000'000;
constexpr std::uint64_t us = 1'000;

// A cycle whose compute phase takes as long as the test asks, cycle by cycle.
struct ScriptedCycle {
  SimulatedClock* clock = nullptr;
  std::uint64_t compute_ns = 100 * us;
  std::uint64_t per_phase_ns = 0;
  std::array<std::uint64_t, 64> compute_script{};  // nonzero entries override compute_ns for that cycle
  std::array<std::uint64_t, 64> releases{};
  std::array<char, 16> order{};
  int order_len = 0;
  int faults = 0;
  TimingFault last_fault;
  std::uint64_t seen = 0;

  void note(char c) {
    if (seen == 0 && order_len < 16) order[order_len++] = c;
    clock->advance(per_phase_ns);
  }
  void receive(const CycleContext& ctx) {
    if (ctx.index < releases.size()) releases[static_cast<std::size_t>(ctx.index)] = ctx.release_ns;
    note('r');
  }
  void estimate(const CycleContext&) { note('e'); }
  void supervise_pre(const CycleContext&) { note('s'); }
  void compute(const CycleContext& ctx) {
    note('c');
    const std::uint64_t scripted =
        ctx.index < compute_script.size() ? compute_script[static_cast<std::size_t>(ctx.index)] : 0;
    clock->advance(scripted != 0 ? scripted : compute_ns);
  }
  void supervise_post(const CycleContext&) {
    note('S');
    ++seen;
  }
  void transmit(const CycleContext&) { note('t'); }
  void sync(const CycleContext&) { note('y'); }
  void on_timing_fault(const TimingFault& f) {
    ++faults;
    last_fault = f;
  }
};

static_assert(loom::exec::CyclePhases<ScriptedCycle>);
static_assert(loom::exec::Clock<SimulatedClock>);

}  // namespace

TEST_CASE("phases run in the fixed order receive, transmit, sync, estimate, supervise, compute, supervise") {
  SimulatedClock clock;
  ScriptedCycle cycle;
  cycle.clock = &clock;
  Executive exec(clock, cycle);
  exec.step();
  CHECK(std::string(cycle.order.data(), cycle.order_len) == "rtyescS");
}

TEST_CASE("releases stay on the absolute 1 ms grid: wake-up latency does not accumulate into drift") {
  SimulatedClock clock(5 * ms);
  clock.wake_latency_ns = 37 * us;
  ScriptedCycle cycle;
  cycle.clock = &clock;
  Executive exec(clock, cycle);
  exec.start();
  CHECK(exec.run(50) == 50);
  for (std::size_t k = 0; k < 50; ++k) CHECK(cycle.releases[k] == 5 * ms + (k + 1) * ms);
  CHECK(exec.stats().late_cycles == 0);
  CHECK(exec.stats().skipped_periods == 0);
  // The latency histogram saw exactly the simulated 37 us every cycle, and the
  // period between wake-ups is exactly 1 ms.
  CHECK(exec.stats().wake_latency.count() == 50);
  CHECK(exec.stats().wake_latency.min_ns() == 37 * us);
  CHECK(exec.stats().wake_latency.max_ns() == 37 * us);
  CHECK(exec.stats().cycle_time.count() == 49);
  CHECK(exec.stats().cycle_time.min_ns() == ms);
  CHECK(exec.stats().cycle_time.max_ns() == ms);
  CHECK(exec.stats().compute_time.max_ns() == 100 * us);
}

TEST_CASE(
    "a cycle that runs 2.5 periods is counted late and skips two whole periods without a catch-up burst") {
  SimulatedClock clock(0);
  ScriptedCycle cycle;
  cycle.clock = &clock;
  cycle.compute_script[3] = 2500 * us;  // cycle 3 released at 4 ms ends at 6.5 ms
  Executive exec(clock, cycle);
  exec.start();
  exec.run(8);
  CHECK(cycle.releases[3] == 4 * ms);
  // The next release is the first grid point after 6.5 ms: 7 ms. The periods at
  // 5 and 6 ms are skipped, not run back to back.
  CHECK(cycle.releases[4] == 7 * ms);
  CHECK(cycle.releases[5] == 8 * ms);
  CHECK(exec.stats().late_cycles == 1);
  CHECK(exec.stats().skipped_periods == 2);
  CHECK(exec.stats().max_overrun_ns == 1500 * us);
  CHECK(cycle.faults == 0);  // one late cycle is below the 3-in-a-row limit
  // Every later release is still on the grid.
  for (std::size_t k = 4; k < 8; ++k) CHECK(cycle.releases[k] % ms == 0);
}

TEST_CASE("a cycle that ends exactly at the next release is on time and skips nothing") {
  SimulatedClock clock(0);
  ScriptedCycle cycle;
  cycle.clock = &clock;
  cycle.compute_script[0] = 1 * ms;
  Executive exec(clock, cycle);
  exec.start();
  const auto r = exec.step();
  CHECK_FALSE(r.late);
  CHECK(r.skipped_periods == 0);
  CHECK(exec.next_release_ns() == 2 * ms);
}

TEST_CASE("a cycle past a 500 us deadline but before the next release is late and skips no period") {
  SimulatedClock clock(0);
  ScriptedCycle cycle;
  cycle.clock = &clock;
  cycle.compute_script[1] = 700 * us;
  ExecutiveConfig cfg;
  cfg.deadline_ns = 500 * us;
  Executive exec(clock, cycle, cfg);
  exec.start();
  exec.run(4);
  CHECK(exec.stats().late_cycles == 1);
  CHECK(exec.stats().skipped_periods == 0);
  CHECK(exec.stats().max_overrun_ns == 200 * us);
  CHECK(cycle.releases[2] == 3 * ms);
}

TEST_CASE("a wake-up later than the next release counts as late and skips the periods slept through") {
  SimulatedClock clock(0);
  ScriptedCycle cycle;
  cycle.clock = &clock;
  Executive exec(clock, cycle);
  exec.start();
  exec.step();
  clock.wake_latency_ns = 1800 * us;  // the OS wakes the thread 1.8 ms late
  const auto r = exec.step();
  CHECK(r.release_ns == 2 * ms);
  CHECK(r.wake_ns == 3800 * us);
  CHECK(r.late);
  CHECK(r.skipped_periods == 1);  // ends at 3.9 ms: next release 4 ms, 3 ms skipped
  clock.wake_latency_ns = 0;
  CHECK(exec.step().release_ns == 4 * ms);
}

TEST_CASE("three late cycles in a row report exactly one timing fault; a broken streak reports none") {
  SimulatedClock clock(0);
  ScriptedCycle cycle;
  cycle.clock = &clock;
  // Cycles 1, 2 late (streak 2, then broken by cycle 3), then 4, 5, 6, 7 late.
  for (std::size_t k : {1u, 2u, 4u, 5u, 6u, 7u}) cycle.compute_script[k] = 1200 * us;
  Executive exec(clock, cycle);  // default: 3 consecutive misses
  exec.start();
  std::uint64_t fault_cycle = 0;
  for (int k = 0; k < 10; ++k) {
    const auto r = exec.step();
    if (r.timing_fault) fault_cycle = static_cast<std::uint64_t>(k);
  }
  CHECK(cycle.faults == 1);
  CHECK(fault_cycle == 6);
  CHECK(cycle.last_fault.cycle_index == 6);
  CHECK(cycle.last_fault.consecutive_misses == 3);
  CHECK(cycle.last_fault.last_overrun_ns == 200 * us);
  CHECK(exec.stats().late_cycles == 6);
  CHECK(exec.stats().max_consecutive_misses == 4);
  CHECK(exec.stats().timing_faults == 1);
  CHECK(exec.stats().consecutive_misses == 0);  // cycles 8, 9 were on time
  CHECK(exec.stats().skipped_periods == 6);     // each 1.3 ms cycle skips one period
}

TEST_CASE("the phases see how many periods were skipped and how many misses preceded them") {
  SimulatedClock clock(0);
  struct Observer : ScriptedCycle {
    std::array<std::uint32_t, 8> skipped{};
    std::array<std::uint32_t, 8> misses{};
    void estimate(const CycleContext& ctx) {
      skipped[static_cast<std::size_t>(ctx.index)] = ctx.skipped_before;
      misses[static_cast<std::size_t>(ctx.index)] = ctx.consecutive_misses;
    }
  } cycle;
  cycle.clock = &clock;
  cycle.compute_script[2] = 3100 * us;
  Executive exec(clock, cycle);
  exec.run(5);
  CHECK(cycle.skipped[2] == 0);
  CHECK(cycle.skipped[3] == 3);
  CHECK(cycle.misses[3] == 1);
  CHECK(cycle.skipped[4] == 0);
  CHECK(cycle.misses[4] == 0);
}

TEST_CASE("per-phase histograms measure each phase and run() stops when a phase asks") {
  SimulatedClock clock(0);
  struct Stopper : ScriptedCycle {
    void (*stop)(void*) = nullptr;  // the executive's type names Stopper, so reach it through a thunk
    void* exec = nullptr;
    void transmit(const CycleContext& ctx) {
      clock->advance(11 * us);
      if (ctx.index == 4) stop(exec);
    }
  } cycle;
  cycle.clock = &clock;
  cycle.compute_ns = 250 * us;
  cycle.per_phase_ns = 3 * us;
  Executive exec(clock, cycle);
  cycle.exec = &exec;
  cycle.stop = [](void* e) { static_cast<decltype(&exec)>(e)->request_stop(); };
  CHECK(exec.run(100) == 5);
  const auto& s = exec.stats();
  using loom::exec::Phase;
  CHECK(s.phase_time[static_cast<int>(Phase::compute)].max_ns() == 253 * us);
  CHECK(s.phase_time[static_cast<int>(Phase::transmit)].max_ns() == 11 * us);  // overridden: no note()
  CHECK(s.phase_time[static_cast<int>(Phase::receive)].max_ns() == 3 * us);
  CHECK(s.compute_time.max_ns() == (253 + 11 + 5 * 3) * us);
}

TEST_CASE("the statistics printer names every counter, every histogram and every phase") {
  SimulatedClock clock(0);
  ScriptedCycle cycle;
  cycle.clock = &clock;
  cycle.compute_script[1] = 1500 * us;
  Executive exec(clock, cycle);
  exec.run(4);
  std::string out;  // host test: the sink appends into a std::string
  auto sink = [&](const char* s) { out += s; };
  loom::exec::print_stats(sink, exec.stats());
  CHECK(out.find("cycles 4  late 1  skipped periods 1") != std::string::npos);
  for (const char* name :
       {"wake-up latency", "compute (all phases)", "cycle time", "phase receive", "phase transmit", "phase sync",
        "phase estimate", "phase supervise-pre", "phase compute", "phase supervise-post"})
    CHECK(std::string(out.find(name) != std::string::npos ? name : "missing") ==
          name);  // names the missing one
}
