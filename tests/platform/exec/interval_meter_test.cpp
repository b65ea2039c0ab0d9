// exec::IntervalMeter: the intervals of a periodic event, their deviation from the period, the
// longest send, exact on hand-made timestamps.
#include "loom/platform/exec/interval_meter.hpp"

#include <doctest/doctest.h>

using loom::exec::IntervalMeter;

TEST_CASE("an interval meter measures each interval and its deviation from the period exactly") {
  IntervalMeter m(1'000'000);
  CHECK(m.intervals() == 0);
  CHECK(m.max_deviation_ns() == 0);
  m.record(5'000'000, 10'000);
  CHECK(m.events() == 1);
  CHECK(m.intervals() == 0);   // one event: no interval yet
  m.record(6'000'000, 20'000);  // on time
  m.record(7'030'000, 5'000);   // 30 us late
  m.record(7'990'000, 7'000);   // 40 us early
  m.record(10'000'000, 1'000);  // a skipped period: 2.01 ms
  CHECK(m.events() == 5);
  CHECK(m.intervals() == 4);
  CHECK(m.min_interval_ns() == 960'000);
  CHECK(m.max_interval_ns() == 2'010'000);
  CHECK(m.mean_interval_ns() == 5'000'000 / 4);
  CHECK(m.max_deviation_ns() == 1'010'000);
  CHECK(m.mean_deviation_ns() == (0 + 30'000 + 40'000 + 1'010'000) / 4);
  CHECK(m.max_send_ns() == 20'000);
  // Conservative percentile: at or above the true one, within one bucket (1.6 %).
  const std::uint64_t p50 = m.deviation_percentile_ns(loom::exec::p50_ppm);
  CHECK(p50 >= 30'000);
  CHECK(p50 <= 30'000 + 30'000 / 60);
}
