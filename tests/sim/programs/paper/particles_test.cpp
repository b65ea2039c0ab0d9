// The outcomes the paper reports for `loom-paper particles`, asserted on the
// experiment itself (run_particles), plus determinism.
#include "loom/sim/paper/particles.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>

using loom::PolicyForm;
using namespace loom::sim::paper;

namespace {
// One full run of the experiment shared by the test cases (about 1 s of CPU).
const ParticlesResult& result() {
  static const ParticlesResult r = run_particles(ParticlesConfig{});
  return r;
}
}  // namespace

TEST_CASE("particles: every geometric run reaches the target within 1 cm and never enters the obstacle") {
  const auto& r = result();
  CHECK(r.runs.size() == 2u * 2u * 2u * 14u);
  int geometric = 0;
  for (const auto& run : r.runs) {
    if (run.form != PolicyForm::geometric) continue;
    ++geometric;
    INFO("particle " << run.particle << " gated " << run.velocity_gated << " v_d " << run.desired_speed);
    CHECK(run.trajectory.status == loom::Status::ok);
    CHECK(run.final_error_m < 0.01);
    CHECK(run.min_clearance_m > 0);
  }
  CHECK(geometric == 56);
  CHECK(r.geometric_all_reach);
}

TEST_CASE("particles: paths spread less across v_d = 2 and 4 with geometric than with Lagrangian fabrics") {
  const auto& r = result();
  CHECK(r.spreads.size() == 4);
  for (bool gated : {false, true}) {
    double geometric = -1, lagrangian = -1;
    for (const auto& s : r.spreads) {
      if (s.velocity_gated != gated) continue;
      (s.form == PolicyForm::geometric ? geometric : lagrangian) = s.mean_m;
    }
    INFO("gated " << gated << ": geometric " << geometric << " m, lagrangian " << lagrangian << " m");
    CHECK(geometric >= 0);
    CHECK(geometric < lagrangian);
  }
  CHECK(r.geometric_spread_smaller);
}

TEST_CASE(
    "particles: speed control reaches 90% of v_d = 2.5 within 1.5 s and, after the rise, holds +-10% until "
    "the damping region") {
  const auto& r = result();
  const ParticlesConfig c;
  CHECK(r.speed_control.t_reach_s.size() == 14);
  CHECK(r.speed_control.worst_t_reach_s <= 1.5);
  // The hold is measured from the rise's end (the speed first within 2 % of v_d), so the 10 % band
  // is a bound the speed can break anywhere in the window, not the window's own floor (at the
  // 90 % crossing the deviation is 10 % by definition).
  CHECK(r.speed_control.worst_t_rise_end_s >= r.speed_control.worst_t_reach_s);
  CHECK(r.speed_control.worst_t_rise_end_s <= 1.5);
  CHECK(r.speed_control.worst_hold_band <= c.hold_band_limit);
  CHECK(r.speed_control_holds_band);
  CHECK(r.speed_control.all_reached_target);
  // Basic damping (beta = 4) does not hold v_d: its speed never comes within 2 % of it, and the same
  // measure fails it.
  CHECK_FALSE(r.basic_damping.worst_hold_band <= c.hold_band_limit);
}

TEST_CASE("particles: two runs of the same particle give bit-identical trajectories") {
  ParticlesConfig c;
  c.desired_speeds = {4};
  c.duration_s = 3;
  const ParticlesResult a = run_particles(c), b = run_particles(c);
  CHECK(a.runs.size() == b.runs.size());
  for (std::size_t i = 0; i < a.runs.size() && i < b.runs.size(); ++i) {
    const auto& sa = a.runs[i].trajectory.samples;
    const auto& sb = b.runs[i].trajectory.samples;
    CHECK(sa.size() == sb.size());
    bool identical = sa.size() == sb.size();
    for (std::size_t k = 0; identical && k < sa.size(); ++k)
      identical = std::memcmp(sa[k].q.data(), sb[k].q.data(), sizeof(loom::Scalar) * 2) == 0 &&
                  std::memcmp(sa[k].qd.data(), sb[k].qd.data(), sizeof(loom::Scalar) * 2) == 0;
    CHECK(identical);
  }
  CHECK(particles_json(c, a) == particles_json(c, b));
}

TEST_CASE("particles JSON summary carries the keys scripts/report reads") {
  const std::string j = particles_json(ParticlesConfig{}, result());
  CHECK(j.rfind("{\"experiment\":\"particles\",\"runs\":[", 0) == 0);
  CHECK(j.find("\"speed_control\":{") != std::string::npos);
  CHECK(j.find("\"t_reach_s\":") != std::string::npos);
  CHECK(j.find("\"hold_band\":") != std::string::npos);
  CHECK(j.find("\"t_rise_end_s\":") != std::string::npos);
  CHECK(j.find('\n') == std::string::npos);
}
