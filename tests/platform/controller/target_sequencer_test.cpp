// The tour sequencer alone, with a made-up client: targets reached after their
// dwell, given up after their time limit, refused at once, and the events in
// the order they happen. Time is simulated (1 ms steps).
#include "loom/platform/controller/target_sequencer.hpp"

#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <vector>

namespace {

using namespace loom;
using namespace loom::controller;
constexpr std::uint64_t ms = 1'000'000;

struct Goal {
  int id = 0;
  bool reachable = true;
};
enum class Why : std::uint8_t { none, unreachable };

struct Client {
  std::vector<std::pair<TourEvent, int>> events;
  std::vector<int> goals;
  Why refusal_of(const Goal& g) const { return g.reachable ? Why::none : Why::unreachable; }
  void start_goal(const Goal& g) { goals.push_back(g.id); }
  void on_tour_event(TourEvent e, int index) { events.emplace_back(e, index); }
};

using Sequencer = TargetSequencer<Goal, Why, 8>;

}  // namespace

TEST_CASE("reached, refused and missed targets: outcomes, times, counts and events in order") {
  Sequencer::Record record;
  TourOptions o;
  o.reached_distance_m = Scalar(0.01);
  o.reached_speed_m_s = Scalar(0.02);
  o.dwell_ns = 5 * ms;
  o.time_limit_ns = 50 * ms;
  Sequencer seq(record, o);
  const std::array<Goal, 3> tour{{{1, true}, {2, false}, {3, true}}};
  REQUIRE(seq.set_targets(tour));
  Client c;
  std::uint64_t t = 100 * ms;
  seq.begin(t, c);
  REQUIRE(seq.current() == 0);
  CHECK(c.goals == std::vector<int>{1});

  // Target 0: 10 steps of 1 mm toward it at 1 m/s, then within 1 cm and still (k = 10..15).
  TourProgress p;
  for (int k = 0; k <= 15; ++k) {
    t += ms;
    p.position = Vec<3>(Scalar(0.001) * Scalar(k < 10 ? k : 10), 0, 0);
    p.error_m = k < 10 ? Scalar(0.1) : Scalar(0.005);
    p.speed_m_s = k < 10 ? Scalar(1) : Scalar(0);
    p.clearance_m = Scalar(0.05) - Scalar(0.001) * Scalar(k < 10 ? k : 10);
    seq.track(p, t, c);
  }
  // Reached at k = 10 (t = 111 ms, 11 ms after the start), then 5 ms of dwell: target 1 is
  // refused at once and target 2 started at k = 15.
  const auto& r0 = record.targets[0];
  CHECK(r0.outcome == TargetOutcome::reached);
  CHECK(r0.time_s == doctest::Approx(0.011));
  CHECK(r0.final_error_m == doctest::Approx(0.005));
  CHECK(r0.path_length_m == doctest::Approx(0.010));  // from the first tracked point: 10 steps of 1 mm
  CHECK(r0.min_clearance_m == doctest::Approx(0.04));
  CHECK(record.targets[1].outcome == TargetOutcome::missed);
  CHECK(record.targets[1].refusal == Why::unreachable);
  CHECK(std::isnan(record.targets[1].final_error_m));
  CHECK(c.goals == std::vector<int>{1, 3});
  REQUIRE(seq.current() == 2);

  // Target 2 is never reached: given up after its 50 ms, and the tour is done.
  p.error_m = Scalar(0.2);
  for (int k = 0; k < 60; ++k) {
    t += ms;
    seq.track(p, t, c);
  }
  CHECK(record.targets[2].outcome == TargetOutcome::missed);
  CHECK(record.targets[2].refusal == Why::none);
  CHECK(record.targets[2].time_s == doctest::Approx(0.051));  // first step past the 50 ms limit
  CHECK(seq.current() == -1);
  CHECK(record.targets_reached == 1);
  CHECK(record.targets_missed == 2);
  CHECK(record.targets_refused == 1);
  CHECK(record.min_clearance_m == doctest::Approx(0.04));
  const std::vector<std::pair<TourEvent, int>> expected{
      {TourEvent::target_started, 0}, {TourEvent::target_reached, 0}, {TourEvent::target_missed, 1},
      {TourEvent::target_started, 2}, {TourEvent::target_missed, 2},  {TourEvent::tour_done, -1}};
  CHECK(c.events == expected);
}

TEST_CASE("a tour of refused targets only ends at once, with no goal set") {
  Sequencer::Record record;
  Sequencer seq(record, TourOptions{});
  const std::array<Goal, 2> tour{{{1, false}, {2, false}}};
  REQUIRE(seq.set_targets(tour));
  Client c;
  seq.begin(0, c);
  CHECK(c.goals.empty());
  CHECK(record.targets_refused == 2);
  CHECK(seq.current() == -1);
  REQUIRE(c.events.size() == 3);
  CHECK(c.events.back().first == TourEvent::tour_done);
}

TEST_CASE("more targets than the capacity are refused as a whole") {
  Sequencer::Record record;
  Sequencer seq(record, TourOptions{});
  std::array<Goal, 9> tour{};
  CHECK_FALSE(seq.set_targets(tour));
  CHECK(record.target_count == 0);
}
