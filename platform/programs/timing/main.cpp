// loom-timing: runs loom's cyclic executive at 1 kHz on CLOCK_MONOTONIC for a
// given time with a given workload per cycle and prints its wake-up latency
// (p50/p99/p99.9/max). With --vs-cyclictest it alternates with Debian's
// cyclictest (same period, priority, memory locking and CPU) in the same run
// and prints both distributions and their ratio, which is what to report:
// these machines are virtual and not real-time, so absolute numbers vary run
// to run (MACHINE_NOTES.md, "Timing").
//
// Host program: allocates freely (argument parsing with CLI11, JSON with nlohmann-json, the
// histograms, popen).
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <string>

#include "cyclictest.hpp"
#include "latency_histogram.hpp"
#include "loom/platform/exec/executive.hpp"
#include "loom/platform/exec/report.hpp"
#include "loom/platform/programs/command_line.hpp"
#include "loom/platform/rt/monotonic_clock.hpp"
#include "loom/platform/rt/rt_setup.hpp"
#include "workloads.hpp"

namespace {

using namespace loom;

struct Options {
  double duration_s = 10;
  int period_us = 1000;
  int priority = 80;
  int cpu = -1;
  timing::Workload workload = timing::Workload::none;
  std::uint32_t synthetic_iterations = 2000;
  bool vs_cyclictest = false;
  int rounds = 10;
  int histogram_us = 4000;
  bool json = false;
  bool rt_setup = true;
  std::string cyclictest = "cyclictest";
};

void print_help() {
  std::printf(
      "Usage: loom-timing [options]\n"
      "Runs loom's cyclic executive on CLOCK_MONOTONIC (clock_nanosleep, TIMER_ABSTIME) and prints its\n"
      "wake-up latency: p50, p99, p99.9 and max over all cycles.\n"
      "\n"
      "  --duration S             seconds of executive cycles (default 10); with --vs-cyclictest\n"
      "                           cyclictest runs as long again, so the run takes about 2*S\n"
      "  --period-us N            period in microseconds (default 1000: 1 kHz)\n"
      "  --priority P             SCHED_FIFO priority for both tools, 0 = normal scheduler (default 80)\n"
      "  --cpu N                  pin both tools to CPU N (default: not pinned)\n"
      "  --workload W             compute phase per cycle: none | synthetic | fabric (default none)\n"
      "                           synthetic: fixed 7x7 arithmetic; fabric: the paper's 14-particle\n"
      "                           fabric step (core's fabric API)%s\n"
      "  --synthetic-iterations N rounds of the synthetic workload per cycle (default 2000)\n"
      "  --vs-cyclictest          alternate with cyclictest (rt-tests) in the same run, print both and\n"
      "                           the ratio loom/cyclictest\n"
      "  --rounds R               alternations of the two (default 10: each runs R segments of S/R;\n"
      "                           finer alternation cancels drifts in the machine's load)\n"
      "  --histogram-us N         histogram range of both tools in us (cyclictest -h, default 4000)\n"
      "  --cyclictest PATH        the cyclictest binary (default: cyclictest from PATH)\n"
      "  --no-rt                  skip the real-time setup (mlockall, SCHED_FIFO, affinity, ...)\n"
      "  --json                   end with one JSON line:\n"
      "                           {\"loom\":{\"p50_us\":..,\"p99_us\":..,\"p999_us\":..,\"max_us\":..},\n"
      "                            \"cyclictest\":{...},\"ratio_p99\":..}\n"
      "  -h, --help               this text\n"
      "\n"
      "Example: loom-timing --duration 10 --vs-cyclictest --json\n"
      "A benchmark with a report, never a test: on a VM the numbers vary run to run; compare ratios.\n",
      timing::fabric_available() ? "" : " -- not in this build");
}

int usage_error(const std::string& message) {
  std::fprintf(stderr, "loom-timing: %s (see --help)\n", message.c_str());
  return 2;
}

// The cycle loom-timing runs: the fixed phases with only the compute phase
// doing work, so that the measurement is the executive's own overhead plus
// the chosen workload.
struct TimingCycle {
  timing::Workload workload = timing::Workload::none;
  std::uint32_t synthetic_iterations = 0;
  volatile double sink = 0;  // keeps the workload from being optimised away
  std::uint64_t timing_faults = 0;

  void receive(const exec::CycleContext&) {}
  void estimate(const exec::CycleContext&) {}
  void supervise_pre(const exec::CycleContext&) {}
  void compute(const exec::CycleContext&) {
    switch (workload) {
      case timing::Workload::none:
        break;
      case timing::Workload::synthetic:
        sink = timing::synthetic_work(synthetic_iterations);
        break;
      case timing::Workload::fabric:
        sink = timing::fabric_work();
        break;
    }
  }
  void supervise_post(const exec::CycleContext&) {}
  void transmit(const exec::CycleContext&) {}
  void sync(const exec::CycleContext&) {}
  void on_timing_fault(const exec::TimingFault&) { ++timing_faults; }
};

void print_summary_row(const char* name, const timing::LatencySummary& s) {
  std::printf("  %-22s %9llu %8.0f %8.0f %8.0f %8.0f %8.1f\n", name,
              static_cast<unsigned long long>(s.samples), s.p50_us, s.p99_us, s.p999_us, s.max_us, s.mean_us);
}

/// {"p50_us":...,"p99_us":...,"p999_us":...,"max_us":... (whole us),"mean_us":... (0.1 us),"samples":...}
nlohmann::ordered_json json_summary(const timing::LatencySummary& s) {
  return {{"p50_us", std::llround(s.p50_us)},          {"p99_us", std::llround(s.p99_us)},
          {"p999_us", std::llround(s.p999_us)},        {"max_us", std::llround(s.max_us)},
          {"mean_us", std::round(s.mean_us * 10) / 10}, {"samples", static_cast<unsigned long long>(s.samples)}};
}

double ratio(double a, double b) {
  return b > 0 ? a / b : NAN;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  std::string workload = "none";
  CLI::App app{"loom-timing"};
  loom::programs::configure(app);
  CLI::Option* duration = app.add_option("--duration", o.duration_s);
  CLI::Option* period = app.add_option("--period-us", o.period_us);
  CLI::Option* priority = app.add_option("--priority", o.priority);
  CLI::Option* cpu = app.add_option("--cpu", o.cpu);
  app.add_option("--workload", workload);
  CLI::Option* iterations = app.add_option("--synthetic-iterations", o.synthetic_iterations);
  app.add_flag("--vs-cyclictest", o.vs_cyclictest);
  CLI::Option* rounds_option = app.add_option("--rounds", o.rounds);
  CLI::Option* histogram = app.add_option("--histogram-us", o.histogram_us);
  app.add_option("--cyclictest", o.cyclictest);
  bool no_rt = false;
  app.add_flag("--no-rt", no_rt);
  app.add_flag("--json", o.json);
  if (const int status = loom::programs::parse(app, argc, argv, [] { print_help(); }, 2); status >= 0)
    return status;
  o.rt_setup = !no_rt;
  auto given = [](const CLI::Option* option) { return option->count() > 0; };
  if (given(duration) && !(o.duration_s > 0 && o.duration_s <= 86400))
    return usage_error("--duration needs a number of seconds in (0, 86400]");
  if (given(period) && !(o.period_us >= 50 && o.period_us <= 1'000'000))
    return usage_error("--period-us needs an integer in [50, 1000000]");
  if (given(priority) && !(o.priority >= 0 && o.priority <= 99))
    return usage_error("--priority needs an integer in [0, 99]");
  if (given(cpu) && !(o.cpu >= 0 && o.cpu <= 4095)) return usage_error("--cpu needs a CPU number");
  if (!timing::parse_workload(workload.c_str(), o.workload))
    return usage_error("--workload must be none, synthetic or fabric");
  if (o.workload == timing::Workload::fabric && !timing::fabric_available())
    return usage_error("this build has no fabric workload (robots/point2d was not built)");
  if (given(iterations) && !(o.synthetic_iterations >= 1 && o.synthetic_iterations <= 100'000'000))
    return usage_error("--synthetic-iterations needs a positive integer");
  if (given(rounds_option) && !(o.rounds >= 1 && o.rounds <= 1000))
    return usage_error("--rounds needs an integer in [1, 1000]");
  if (given(histogram) && !(o.histogram_us >= 10 && o.histogram_us <= 1'000'000))
    return usage_error("--histogram-us needs an integer in [10, 1000000]");

  const std::uint64_t period_ns = static_cast<std::uint64_t>(o.period_us) * 1000;
  const long total_cycles = std::lround(o.duration_s * 1e9 / static_cast<double>(period_ns));
  if (total_cycles < o.rounds) return usage_error("--duration too short for that many rounds");
  const int rounds = o.vs_cyclictest ? o.rounds : 1;

  std::printf("loom-timing: period %d us for %.1f s%s, workload %s, %s, %d round%s\n", o.period_us,
              o.duration_s, o.vs_cyclictest ? " per tool (alternating with cyclictest)" : "",
              timing::to_string(o.workload),
              o.priority > 0 ? ("SCHED_FIFO " + std::to_string(o.priority)).c_str() : "normal scheduler",
              rounds, rounds == 1 ? "" : "s");

  rt::RtSetup setup;
  auto stdout_sink = [](const char* s) { std::fputs(s, stdout); };
  if (o.rt_setup) {
    rt::RtOptions ro;
    ro.fifo_priority = o.priority;
    ro.cpu = o.cpu;
    setup.apply_and_print(ro, stdout_sink);
  } else {
    std::printf("real-time setup skipped (--no-rt)\n");
  }
  std::fflush(stdout);

  static rt::MonotonicClock clock;
  static TimingCycle cycle;
  cycle.workload = o.workload;
  cycle.synthetic_iterations = o.synthetic_iterations;
  exec::ExecutiveConfig cfg;
  cfg.period_ns = period_ns;
  static exec::Executive<rt::MonotonicClock, TimingCycle> executive(clock, cycle, cfg);

  timing::LinearHistogramUs loom_hist(static_cast<std::uint32_t>(o.histogram_us));
  timing::LinearHistogramUs cyclictest_hist(static_cast<std::uint32_t>(o.histogram_us));
  timing::CyclictestOptions co;
  co.program = o.cyclictest;
  co.priority = o.priority;
  co.interval_us = o.period_us;
  co.histogram_us = o.histogram_us;
  co.cpu = o.cpu;
  co.lock_memory = o.rt_setup;
  co.loops = total_cycles / rounds;
  if (o.vs_cyclictest)
    std::printf("cyclictest command (per round): %s\n", timing::cyclictest_command(co).c_str());

  // Segments in the order A B B A A B ...: each tool goes first in half the
  // rounds, so neither is always the one starting right after the other ended.
  for (int r = 0; r < rounds; ++r) {
    const long cycles = total_cycles / rounds + (r < total_cycles % rounds ? 1 : 0);
    const bool cyclictest_first = o.vs_cyclictest && r % 2 == 1;
    for (int part = 0; part < 2; ++part) {
      const bool run_cyclictest = o.vs_cyclictest && (part == 0) == cyclictest_first;
      if (run_cyclictest) {
        co.loops = cycles;
        std::fprintf(stderr, "[loom-timing] round %d/%d: cyclictest, %ld loops\n", r + 1, rounds, cycles);
        std::string error;
        if (!timing::run_cyclictest(co, cyclictest_hist, error)) {
          std::fprintf(stderr, "loom-timing: cyclictest failed: %s\n", error.c_str());
          return 3;
        }
      } else if (part == 0 || o.vs_cyclictest) {
        std::fprintf(stderr, "[loom-timing] round %d/%d: executive, %ld cycles (%.1f s)\n", r + 1, rounds,
                     cycles, static_cast<double>(cycles) * static_cast<double>(period_ns) * 1e-9);
        executive.start();
        for (long k = 0; k < cycles; ++k) {
          const exec::CycleReport rep = executive.step();
          loom_hist.record_ns(rep.wake_ns > rep.release_ns ? rep.wake_ns - rep.release_ns : 0);
        }
      }
    }
  }

  const timing::LatencySummary ls = loom_hist.summary();
  std::printf("\nwake-up latency, us (1 us bins, the same summary code for both tools)\n");
  std::printf("  %-22s %9s %8s %8s %8s %8s %8s\n", "", "samples", "p50", "p99", "p99.9", "max", "mean");
  print_summary_row("loom executive", ls);
  timing::LatencySummary cs;
  if (o.vs_cyclictest) {
    cs = cyclictest_hist.summary();
    if (cs.samples == 0) {
      std::fprintf(stderr, "loom-timing: cyclictest reported no samples: nothing to compare with\n");
      return 3;
    }
    print_summary_row("cyclictest", cs);
    std::printf("  %-22s %9s %8.2f %8.2f %8.2f %8.2f %8.2f\n", "ratio loom/cyclictest", "",
                ratio(ls.p50_us, cs.p50_us), ratio(ls.p99_us, cs.p99_us), ratio(ls.p999_us, cs.p999_us),
                ratio(ls.max_us, cs.max_us), ratio(ls.mean_us, cs.mean_us));
  }
  if (ls.overflows || cs.overflows)
    std::printf("  (samples above %d us: loom %llu, cyclictest %llu; quantiles there are taken at the max)\n",
                o.histogram_us, static_cast<unsigned long long>(ls.overflows),
                static_cast<unsigned long long>(cs.overflows));
  std::printf("\nexecutive report (log-linear histograms, <= 1.6 %% bucket width):\n");
  exec::print_stats(stdout_sink, executive.stats());

  if (o.json) {
    nlohmann::ordered_json line{{"loom", json_summary(ls)}};
    if (o.vs_cyclictest) {
      const double r99 = ratio(ls.p99_us, cs.p99_us);
      line["cyclictest"] = json_summary(cs);
      line["ratio_p99"] = std::isfinite(r99) ? nlohmann::ordered_json(std::round(r99 * 1000) / 1000) : nullptr;
    } else {
      line["cyclictest"] = nullptr;
      line["ratio_p99"] = nullptr;
    }
    line["period_us"] = o.period_us;
    line["workload"] = timing::to_string(o.workload);
    line["late_cycles"] = static_cast<unsigned long long>(executive.stats().late_cycles);
    std::printf("%s\n", line.dump().c_str());
  }
  return 0;
}
