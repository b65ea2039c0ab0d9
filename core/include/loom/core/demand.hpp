#pragma once
// Programming errors: LOOM_DEMAND(condition), an always-on check of a precondition that only a
// bug in the calling code can break (an index within its array, a size within its capacity), in
// the way Drake's DRAKE_DEMAND is. Unlike assert() it stays in release builds; unlike a Status it
// is not for bad data (NaN, a malformed frame, an unreachable target: those return a status and
// take a safe action). A failed demand calls the handler installed with set_demand_handler (if
// any), then stops the program with __builtin_trap(), a trapping instruction, so the same
// failure ends the same way on every build: SIGILL on x86-64 Linux (ud2), SIGTRAP on aarch64
// Linux (brk), a HardFault on a Cortex-M (udf; UsageFault escalated unless enabled). No
// exception, no heap, no OS call.
// Policy: core/README.md, "Errors".

namespace loom {

/// Called with the failed condition's text, file and line before the trap. It must not return
/// into the code that failed (if it returns, the trap follows). Not thread-safe to change while
/// another thread may fail a demand: install it once, at start-up.
using DemandHandler = void (*)(const char* condition, const char* file, int line);

/// Install `handler` (nullptr: none, the default); returns the one installed before.
DemandHandler set_demand_handler(DemandHandler handler);

namespace detail {
[[noreturn]] void demand_failed(const char* condition, const char* file, int line);
}  // namespace detail

}  // namespace loom

/// Always on: if `condition` is false, loom::detail::demand_failed (handler, then trap).
#define LOOM_DEMAND(condition) \
  ((condition) ? static_cast<void>(0) : ::loom::detail::demand_failed(#condition, __FILE__, __LINE__))
