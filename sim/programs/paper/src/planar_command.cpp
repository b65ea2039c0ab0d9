// loom-paper planar (host program entry).
#include <cstdio>

#include "loom/sim/paper/command.hpp"
#include "loom/sim/paper/planar.hpp"

namespace loom::sim::paper {

int planar_command(int argc, char** argv) {
  CommonOptions options;
  if (const int rc = begin_command(
          "planar",
          "usage: loom-paper planar [--out DIR] [--json]\n\n"
          "The paper's section \"Planar Manipulator Experiments\": a 3-DoF planar arm (links 0.5, 0.4, 0.3 "
          "m)\n"
          "from the default configuration [pi/2, -pi/2, -pi/2] reaches (1) a target next to an obstacle,\n"
          "(2) an awkward target, (3) an extreme target with limits +-(pi/2 + 0.01) (+-pi in 1 and 2), with "
          "the\n"
          "geometric and with the Lagrangian fabric of the same terms (RK4 at 5 ms, speed control). Then a\n"
          "seeded family of random reachable targets with a random obstacle each, in the region the default\n"
          "configuration covers (base within 1 rad of it, elbows bent like it), and over the full joint box\n"
          "(information only). Every number:\n"
          "sim/programs/paper/include/loom/sim/paper/planar.hpp (PlanarConfig) and src/planar.cpp.\n",
          argc, argv, options);
      rc >= 0)
    return rc;
  const PlanarConfig config;
  const PlanarResult r = run_planar(config, progress_to_stderr);
  std::printf("case  fabric      final end-effector error\n");
  for (const auto& run : r.cases)
    std::printf("%4d  %-10s  %.4f m\n", run.case_id,
                run.form == PolicyForm::geometric ? "geometric" : "lagrangian", run.final_error_m);
  std::printf("random family (n = %zu, seed %u): geometric %.1f%% reached (< 1 cm), lagrangian %.1f%%\n",
              r.random.size(), config.random_seed, 100 * r.geometric_success, 100 * r.lagrangian_success);
  std::printf(
      "full-box family (n = %zu, base joint unrestricted, information only): geometric %.1f%%, "
      "lagrangian %.1f%%\n",
      r.random_full_box.size(), 100 * r.full_box_geometric_success, 100 * r.full_box_lagrangian_success);
  std::printf("expected: geometric reaches every case (< 1 cm): %s\n", yes_no(r.geometric_reaches_all_cases));
  std::printf("expected: Lagrangian misses every case (> 5 cm): %s\n", yes_no(r.lagrangian_misses_all_cases));
  std::printf("expected: geometric reaches >= 99%% of the random family: %s\n",
              yes_no(r.geometric_random_ok));
  if (!options.out_dir.empty()) {
    if (auto e = write_planar_outputs(options.out_dir, config, r); !e.empty()) {
      std::fprintf(stderr, "loom-paper planar: %s\n", e.c_str());
      return 1;
    }
    std::fprintf(stderr, "planar: CSV and PNG written to %s\n", options.out_dir.c_str());
  }
  if (options.json) std::printf("%s\n", planar_json(config, r).c_str());
  return r.all_expected() ? 0 : 1;
}

}  // namespace loom::sim::paper
