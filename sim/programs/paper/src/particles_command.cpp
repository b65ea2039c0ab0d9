// loom-paper particles (host program entry).
#include <cstdio>

#include "loom/sim/paper/command.hpp"
#include "loom/sim/paper/particles.hpp"

namespace loom::sim::paper {

int particles_command(int argc, char** argv) {
  CommonOptions options;
  if (const int rc = begin_command(
          "particles",
          "usage: loom-paper particles [--out DIR] [--json]\n\n"
          "The paper's appendix \"Controlled Particle Experiments\": 14 particles at rest right of a "
          "circular\n"
          "obstacle, attracted to a point on its left; 15 s of RK4 at 10 ms; L_ex = qd'qd / v_d with speed\n"
          "control; geometric and Lagrangian fabrics, both obstacle metrics, v_d = 2 and 4; then speed "
          "control\n"
          "at v_d = 2.5 against basic damping beta = 4. Parameters: "
          "sim/programs/paper/include/loom/sim/paper/\n"
          "particles.hpp (ParticlesConfig) and robots/point2d (scene, paper term parameters).\n",
          argc, argv, options);
      rc >= 0)
    return rc;
  const ParticlesConfig config;
  const ParticlesResult r = run_particles(config, progress_to_stderr);
  std::printf(
      "path spread across v_d (Hausdorff distance of a particle's two paths, mean / max over particles):\n");
  for (const auto& s : r.spreads)
    std::printf("  %-10s %-14s  %.3f m / %.3f m\n",
                s.form == PolicyForm::geometric ? "geometric" : "lagrangian",
                s.velocity_gated ? "velocity-gated" : "position-only", s.mean_m, s.max_m);
  std::printf(
      "speed control v_d = %.1f: 90%% of v_d after %.2f s (worst particle); from the rise's end (within %.0f%% "
      "of v_d, %.2f s) to the damping region within %.1f%% of v_d\n",
      config.speed_test_v_d, r.speed_control.worst_t_reach_s, 100 * config.rise_end_band,
      r.speed_control.worst_t_rise_end_s, 100 * r.speed_control.worst_hold_band);
  std::printf("basic damping beta = %.0f: 90%% of v_d after %.2f s, band %.1f%%\n", config.basic_damping_beta,
              r.basic_damping.worst_t_reach_s, 100 * r.basic_damping.worst_hold_band);
  std::printf("expected: every geometric run reaches (< 1 cm) without entering the obstacle: %s\n",
              yes_no(r.geometric_all_reach));
  std::printf("expected: geometric path spread smaller than Lagrangian for both metrics: %s\n",
              yes_no(r.geometric_spread_smaller));
  std::printf("expected: speed control reaches 90%% of v_d within 1.5 s: %s; holds +-%.0f%% after the rise: %s\n",
              yes_no(r.speed_control_reaches_in_time), 100 * config.hold_band_limit,
              yes_no(r.speed_control_holds_band));
  if (!options.out_dir.empty()) {
    if (auto e = write_particles_outputs(options.out_dir, config, r); !e.empty()) {
      std::fprintf(stderr, "loom-paper particles: %s\n", e.c_str());
      return 1;
    }
    std::fprintf(stderr, "particles: CSV and PNG written to %s\n", options.out_dir.c_str());
  }
  if (options.json) std::printf("%s\n", particles_json(config, r).c_str());
  return r.all_expected() ? 0 : 1;
}

}  // namespace loom::sim::paper
