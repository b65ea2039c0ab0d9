// Path consistency across execution speeds (sim/programs/paper cubbies.hpp,
// run_speeds; paper, "Experiment Results", Table config_path_diff): the
// paper's average arc-length integral measures paths and not their timing,
// and the experiment meets the paper's claims about its table.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "loom/sim/paper/cubbies.hpp"

using loom::Scalar;
using loom::Vec;
namespace paper = loom::sim::paper;
namespace panda = loom::panda;

namespace {

/// A point of a unit circle in the (q1, q2) plane, q3 rising with it (a helix).
Vec<panda::dof> helix(double u) {
  Vec<panda::dof> q = Vec<panda::dof>::Zero();
  q(0) = Scalar(std::cos(2 * std::numbers::pi * u));
  q(1) = Scalar(std::sin(2 * std::numbers::pi * u));
  q(2) = Scalar(0.5 * u);
  return q;
}

}  // namespace

TEST_CASE("the arc-length integral compares paths, not how fast they are traversed") {
  // The same helix at constant speed (1001 samples) and at a speed growing
  // from zero (u = s^2, 337 samples): as paths they coincide.
  std::vector<Vec<panda::dof>> a, b;
  for (int i = 0; i <= 1000; ++i) a.push_back(helix(i / 1000.0));
  for (int i = 0; i <= 336; ++i) b.push_back(helix((i / 336.0) * (i / 336.0)));
  // Left of the nearest polyline point only the chords' sagitta, r (1 - cos(pi/n))
  // for the coarsest steps n ~ 170 at the end of b: 1.7e-4 rad. The distance to b's vertices
  // alone would be about a quarter of a step on average (~5e-3 rad).
  CHECK(paper::arc_length_integral(a, b) < 2e-4);
  CHECK(paper::arc_length_integral(b, a) < 2e-4);
  CHECK(paper::arc_length_integral(a, a) == 0.0);
  // Not symmetric: the first half of a lies on a, but a's second half is far from it.
  const std::vector<Vec<panda::dof>> half(a.begin(), a.begin() + 501);
  CHECK(paper::arc_length_integral(half, a) == 0.0);
  CHECK(paper::arc_length_integral(a, half) > 0.3);
  // Weighted by arc length, not by samples: a path that lingers (repeated
  // samples) at a point far from the other counts that point once per metre.
  std::vector<Vec<3>> line, stalled, offset;
  for (int i = 0; i <= 100; ++i) {
    line.push_back(Vec<3>(Scalar(i * 0.01), 0, 0));
    offset.push_back(Vec<3>(Scalar(i * 0.01), Scalar(0.02), 0));
  }
  stalled = offset;
  stalled.insert(stalled.begin() + 50, 200, offset[50]);
  CHECK(paper::arc_length_integral(offset, line) == doctest::Approx(0.02).epsilon(1e-9));
  CHECK(paper::arc_length_integral(stalled, line) == doctest::Approx(0.02).epsilon(1e-9));
}

namespace {
/// The paper's task on the ideal plant, run once for the test cases below (about 45 s of CPU).
const paper::SpeedsResult& paper_task() {
  static const paper::SpeedsResult result =
      paper::run_speeds(panda::make_cubby_fabric_model(), paper::SpeedsOptions{});
  return result;
}
}  // namespace

TEST_CASE(
    "the paper's path-consistency task at 0.5-2 m/s: five distinct speeds, every target reached, the table "
    "a symmetric distance with a zero diagonal") {
  const paper::SpeedsOptions options;  // the paper's five speeds, a tour through 7 cubbies, ideal plant
  REQUIRE(options.speeds_m_s.size() == 5);
  REQUIRE(options.tour.size() == 7);
  const paper::SpeedsResult& r = paper_task();
  REQUIRE(r.runs.size() == 5);
  REQUIRE(r.table.size() == 5);
  for (const paper::SpeedRun& run : r.runs) {
    INFO("speed " << run.speed_m_s << " m/s: " << run.note);
    CHECK(run.reached == run.targets);  // within 1 cm of each of the 7 targets within 10 s
    // Speed control reaches the commanded speed and holds it (+-10 %), so the five runs are five
    // speeds and the table compares paths traversed at different speeds.
    CHECK(run.peak_ee_speed_m_s > 0.9 * run.speed_m_s);
    CHECK(run.peak_ee_speed_m_s < 1.1 * run.speed_m_s);
  }
  for (std::size_t i = 0; i < 5; ++i) {
    REQUIRE(r.table[i].size() == 5);
    CHECK(r.table[i][i] == 0.0);
    for (std::size_t j = 0; j < 5; ++j) {
      INFO(options.speeds_m_s[i] << " vs " << options.speeds_m_s[j] << " m/s: " << r.table[i][j] << " rad, "
                                 << r.ee_table[i][j] << " m");
      CHECK(std::isfinite(r.table[i][j]));
      CHECK(r.table[i][j] == r.table[j][i]);
      CHECK(r.table[i][j] >= 0.0);
      if (i != j) CHECK(r.directed[i][j] > 0.0);  // different speeds: not the very same samples
    }
  }
}

// The paper's claims about this table ("Experiment Results"), as properties: the configuration-space
// paths of the five speeds within twice the paper's cell (it reports 0.027-0.119 rad), the fastest
// pair nearly coincident, the difference growing with the speed difference, and up to 1 m/s a path
// the Panda can follow at the speed asked (the fabric's own joint speeds within the limits).
TEST_CASE("the paper's claims on its path-consistency task hold") {
  const paper::SpeedsOptions options;
  const paper::SpeedsResult& r = paper_task();
  REQUIRE(r.table.size() == 5);
  for (std::size_t i = 0; i < 5; ++i) {
    const paper::SpeedRun& run = r.runs[i];
    INFO("speed " << run.speed_m_s << " m/s: " << run.note);
    CHECK(run.reached == run.targets);  // every target at every speed
    if (run.speed_m_s <= 1.0) CHECK(run.max_peak_joint_speed_ratio() <= 1.0);
    std::size_t farthest = 0;
    for (std::size_t j = 0; j < 5; ++j) {
      INFO(options.speeds_m_s[i] << " vs " << options.speeds_m_s[j] << " m/s: " << r.table[i][j] << " rad");
      if (i != j) CHECK(r.table[i][j] <= 2 * paper::paper_path_table[i][j]);
      if (std::fabs(options.speeds_m_s[j] - options.speeds_m_s[i]) >
          std::fabs(options.speeds_m_s[farthest] - options.speeds_m_s[i]))
        farthest = j;
    }
    // In each row the farthest speed differs most.
    for (std::size_t j = 0; j < 5; ++j) CHECK(r.table[i][farthest] >= r.table[i][j]);
  }
  CHECK(r.table[3][4] <= 0.05);  // 1.5 vs 2.0 m/s
}

TEST_CASE("--set changes the named fabric parameter and refuses unknown names") {
  panda::CubbyFabricParams p;
  REQUIRE(p.boost_gain_scale != Scalar(0.25));
  CHECK(paper::set_fabric_param(p, "boost_gain_scale", 0.25));
  CHECK(p.boost_gain_scale == Scalar(0.25));
  CHECK(paper::set_fabric_param(p, "default_config.lambda_dc", 0.5));
  CHECK(p.default_config.lambda_dc == Scalar(0.5));
  CHECK(paper::set_fabric_param(p, "extraction.alpha_2", 3));
  CHECK(p.extraction.alpha_2 == Scalar(3));
  CHECK(paper::set_fabric_param(p, "waypoint.k", 7));
  CHECK(p.waypoint.k == Scalar(7));
  CHECK(paper::set_fabric_param(p, "extraction_joint_length_m", 0));
  CHECK(p.extraction_joint_length_m == Scalar(0));
  CHECK(paper::set_fabric_param(p, "collision.k_b", 0.02));
  CHECK(p.collision.k_b == Scalar(0.02));
  CHECK(paper::set_fabric_param(p, "collision.alpha_b", 4e-9));
  CHECK(p.collision.alpha_b == Scalar(4e-9));
  CHECK_FALSE(paper::set_fabric_param(p, "no_such_parameter", 1));
  CHECK_FALSE(paper::set_fabric_param(p, "", 1));
}
