// The real-time setup reports every step clearly and never crashes, with or
// without privileges. Each scenario runs in a forked child so that the test
// process itself keeps its normal scheduling and unlocked memory. No time is
// asserted (the clock is only checked to move forward).
#include "loom/platform/rt/rt_setup.hpp"

#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "loom/platform/rt/monotonic_clock.hpp"

namespace {

using loom::rt::RtOptions;
using loom::rt::RtSetup;
using loom::rt::RtStep;
using loom::rt::StepReport;

// A report is clear if it has text, and a failure carries an errno or a reason.
bool clear_report(const StepReport& r) {
  if (std::strlen(r.detail) == 0) return false;
  if (!r.requested) return !r.ok && std::strcmp(r.detail, "not requested") == 0;
  if (r.ok) return r.error == 0;
  return r.error != 0;
}

// Runs f in a child; returns its exit status (0 = all checks in the child held).
template <typename F>
int in_child(F f) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int rc = f();
    std::fflush(stdout);  // _exit does not flush stdio
    _exit(rc);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status);
}

int check_all_steps(const RtOptions& o, bool print) {
  RtSetup setup;
  setup.apply(o);
  if (print) {
    auto sink = [](const char* s) { std::fputs(s, stdout); };
    setup.print(sink);
  }
  for (std::size_t i = 0; i < loom::rt::rt_step_count; ++i)
    if (!clear_report(setup.report(static_cast<RtStep>(i)))) return 1;
  // The loop runs either way: the clock works and sleeps return.
  loom::rt::MonotonicClock clock;
  const std::uint64_t t0 = clock.now_ns();
  clock.sleep_until(t0 + 100'000);
  if (clock.now_ns() < t0 + 100'000) return 2;
  return 0;
}

}  // namespace

TEST_CASE("every real-time step reports success or the reason it failed, as the current user") {
  RtOptions o;
  o.cpu = 0;
  CHECK(in_child([&] { return check_all_steps(o, true); }) == 0);
}

TEST_CASE("without privileges every step still reports clearly and nothing crashes") {
  RtOptions o;
  o.cpu = 0;
  const int rc = in_child([&] {
    if (geteuid() == 0) {
      // Drop to nobody (65534): no CAP_SYS_NICE, no CAP_IPC_LOCK, no access to /dev/cpu_dma_latency.
      if (setgid(65534) != 0 || setuid(65534) != 0) return 3;
    }
    RtSetup setup;
    setup.apply(o);
    auto sink = [](const char* s) { std::fputs(s, stdout); };
    setup.print(sink);
    for (std::size_t i = 0; i < loom::rt::rt_step_count; ++i)
      if (!clear_report(setup.report(static_cast<RtStep>(i)))) return 1;
    // Unprivileged, SCHED_FIFO needs RLIMIT_RTPRIO, which is 0 by default: a reason must be given.
    const StepReport& fifo = setup.report(RtStep::fifo_priority);
    if (!fifo.ok && std::strstr(fifo.detail, "CAP_SYS_NICE") == nullptr) return 4;
    return 0;
  });
  CHECK(rc == 0);
}

TEST_CASE("an impossible request (CPU 4000, priority 150) is reported as such, not applied") {
  RtOptions o;
  o.lock_memory = false;
  o.dma_latency = false;
  o.cpu = 4000;
  o.fifo_priority = 150;
  const int rc = in_child([&] {
    RtSetup setup;
    if (setup.apply(o)) return 1;  // must report failure
    const StepReport& cpu = setup.report(RtStep::cpu_affinity);
    const StepReport& fifo = setup.report(RtStep::fifo_priority);
    if (cpu.ok || cpu.error == 0 || std::strstr(cpu.detail, "4000") == nullptr) return 2;
    if (fifo.ok || std::strstr(fifo.detail, "150") == nullptr) return 3;
    if (setup.report(RtStep::lock_memory).requested) return 4;
    // apply_and_print: the same result, a heading, one line per step, and the warning.
    RtSetup printed;
    static char text[4096];
    static std::size_t used = 0;
    auto to_text = [](const char* s) {
      const std::size_t n = std::strlen(s);
      if (used + n < sizeof text) {
        std::memcpy(text + used, s, n);
        used += n;
      }
    };
    if (printed.apply_and_print(o, to_text)) return 5;
    if (std::strncmp(text, "real-time setup:\n", 17) != 0) return 6;
    if (std::strstr(text, "[FAIL] CPU affinity") == nullptr) return 7;
    if (std::strstr(text, "runs without the failed steps") == nullptr) return 8;
    return 0;
  });
  CHECK(rc == 0);
}

TEST_CASE("the monotonic clock never goes backwards and sleep_until returns at or after its target") {
  loom::rt::MonotonicClock clock;
  std::uint64_t previous = clock.now_ns();
  for (int i = 0; i < 20; ++i) {
    const std::uint64_t target = previous + 50'000;
    clock.sleep_until(target);
    const std::uint64_t now = clock.now_ns();
    CHECK(now >= target);
    previous = now;
  }
  clock.sleep_until(0);  // a time in the past returns at once (no hang)
}
