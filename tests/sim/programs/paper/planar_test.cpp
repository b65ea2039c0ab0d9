// The outcomes the paper reports for `loom-paper planar`, asserted on the
// experiment itself (run_planar), plus determinism.
#include "loom/sim/paper/planar.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>

using loom::PolicyForm;
using namespace loom::sim::paper;

namespace {
// The three cases and the full random family (n = 100); the unrestricted
// full-box family is information only and left out here.
const PlanarResult& result() {
  static const PlanarResult r = [] {
    PlanarConfig c;
    c.run_full_box_family = false;
    return run_planar(c);
  }();
  return r;
}
}  // namespace

TEST_CASE("planar: the geometric fabric reaches all three targets within 1 cm") {
  const auto& r = result();
  CHECK(r.cases.size() == 6);
  for (const auto& run : r.cases) {
    if (run.form != PolicyForm::geometric) continue;
    INFO("case " << run.case_id);
    CHECK(run.trajectory.status == loom::Status::ok);
    CHECK(run.final_error_m < 0.01);
    CHECK(run.min_clearance_m > 0);       // never touched the obstacle
    CHECK(run.min_limit_margin_rad > 0);  // never passed a joint limit
  }
  CHECK(r.geometric_reaches_all_cases);
}

TEST_CASE("planar: the Lagrangian fabric of the same terms misses each target by more than 5 cm") {
  const auto& r = result();
  for (const auto& run : r.cases) {
    if (run.form != PolicyForm::lagrangian) continue;
    INFO("case " << run.case_id << " error " << run.final_error_m);
    CHECK(run.final_error_m > 0.05);
  }
  CHECK(r.lagrangian_misses_all_cases);
}

// The goal: >= 99%. The family is the region the default
// configuration covers (PlanarConfig: base within 1 rad of its default, elbows
// bent in the default's sense); measured 99/100 with the committed seed
// (794/800 over seeds 20201 and 1..7). 100 targets x 2 fabrics x 10 s at 5 ms
// RK4: ~5 s in a Release build (also run under ASan and qemu-aarch64).
TEST_CASE(
    "planar: geometric fabric reaches >= 99% of 100 random targets with obstacles and limits, Lagrangian <= "
    "5%") {
  const auto& r = result();
  CHECK(r.random.size() == 100);
  CHECK(r.geometric_success >= 0.99);
  CHECK(r.geometric_random_ok);
  CHECK(r.lagrangian_success <= 0.05);
  CHECK(r.geometric_success > r.lagrangian_success);
}

TEST_CASE("planar: the main random family keeps to the default configuration's region") {
  const PlanarConfig c;
  const auto family = make_random_family(c, true);
  const double margin = c.random_joint_margin_rad;
  for (const auto& s : family) {
    INFO("sample " << s.index);
    CHECK(std::abs(double(s.target_config[0] - c.fabric.default_config[0])) <= c.random_base_span_rad);
    for (int j = 1; j < 3; ++j) {
      CHECK(s.target_config[j] <= 0);  // bent like the default (-pi/2)
      CHECK(double(s.target_config[j]) >= -(double(s.joint_limit) - margin));
    }
    CHECK(s.target.norm() <= c.fabric.arm.reach_m());
  }
}

TEST_CASE("planar: two runs of a case give bit-identical trajectories") {
  const PlanarConfig c;
  for (PolicyForm form : {PolicyForm::geometric, PolicyForm::lagrangian}) {
    const PlanarRun a = run_planar_case(c, c.cases[0], form), b = run_planar_case(c, c.cases[0], form);
    const auto& sa = a.trajectory.samples;
    const auto& sb = b.trajectory.samples;
    CHECK(sa.size() == sb.size());
    bool identical = sa.size() == sb.size();
    for (std::size_t k = 0; identical && k < sa.size(); ++k)
      identical = std::memcmp(sa[k].q.data(), sb[k].q.data(), sizeof(loom::Scalar) * 3) == 0 &&
                  std::memcmp(sa[k].qd.data(), sb[k].qd.data(), sizeof(loom::Scalar) * 3) == 0;
    CHECK(identical);
  }
}

TEST_CASE("planar: the random family is the same for the same seed and differs for another") {
  PlanarConfig c;
  c.random_count = 20;
  const auto a = make_random_family(c, true), b = make_random_family(c, true);
  c.random_seed += 7;
  const auto d = make_random_family(c, true);
  CHECK(a.size() == 20);
  bool same = true, differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    same = same && a[i].target == b[i].target && a[i].obstacle.center == b[i].obstacle.center;
    differs = differs || !(a[i].target == d[i].target);
  }
  CHECK(same);
  CHECK(differs);
}

TEST_CASE("planar JSON summary has the shape scripts/report reads") {
  const std::string j = planar_json(PlanarConfig{}, result());
  CHECK(
      j.rfind("{\"experiment\":\"planar\",\"cases\":[{\"case\":1,\"fabric\":\"geometric\",\"final_error_m\":",
              0) == 0);
  CHECK(j.find("\"random\":{\"n\":100,\"geometric_success\":") != std::string::npos);
  CHECK(j.find("\"lagrangian_success\":") != std::string::npos);
}
