// How much of a long sampled or simulated check a test runs.
//
// Under the sanitizers (ASan + UBSan) and under emulation (qemu-aarch64,
// QEMU mps2-an500) the same code runs 30-70 times slower than natively: the
// 20,000-configuration clearance check takes 53 s under ASan against 1.6 s in
// the release build (measured 2026-12-17). What those builds check is that
// the code paths are free of memory errors, undefined behaviour and
// target-specific arithmetic faults, which a tenth of the samples exercises
// just the same. So a test scales its sample count or simulated duration by
// `effort_divisor`, and the native builds (release, float) run the full count.
#pragma once

namespace loom::test {

#if defined(LOOM_TEST_REDUCED_EFFORT)
inline constexpr int effort_divisor = 10;
#else
inline constexpr int effort_divisor = 1;
#endif

/// `full` in the native builds, `full / effort_divisor` (at least 1) elsewhere.
constexpr int scaled_count(int full) {
  return full / effort_divisor > 0 ? full / effort_divisor : 1;
}

}  // namespace loom::test
