// loom-paper: the paper's experiments (Xie et al., "Geometric Fabrics ..."),
// one subcommand per experiment. Host program.
#include <cstdio>
#include <cstring>

#include "loom/sim/paper/command.hpp"
#include "loom/sim/paper/cubbies.hpp"

namespace {

struct Subcommand {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);
};

// Add new experiments here (one source file each).
constexpr Subcommand subcommands[] = {
    {"planar", "3-DoF planar arm: geometric vs Lagrangian fabric, 3 cases + a seeded random family",
     loom::sim::paper::planar_command},
    {"particles", "14 particles around a circular obstacle: path consistency and speed control",
     loom::sim::paper::particles_command},
    {"cubbies",
     "Franka Panda in the cubbies: 90 pairs on 8 bases, layer ablation; --random N: a random family",
     loom::sim::paper::cubbies_command},
    {"speeds", "Franka Panda path consistency across 5 execution speeds", loom::sim::paper::speeds_command},
    {"params", "the cubby fabric's parameters --set can change, with their defaults",
     loom::sim::paper::params_command},
};

void print_usage(std::FILE* to) {
  std::fprintf(to, "usage: loom-paper <experiment> [--out DIR] [--json] [--help]\n\nexperiments:\n");
  for (const auto& s : subcommands) std::fprintf(to, "  %-10s %s\n", s.name, s.summary);
  std::fprintf(to, "\n%s", loom::sim::paper::common_options_help());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    print_usage(stderr);
    return 2;
  }
  if (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    print_usage(stdout);
    return 0;
  }
  for (const auto& s : subcommands)
    if (!std::strcmp(argv[1], s.name)) return s.run(argc - 1, argv + 1);
  std::fprintf(stderr, "loom-paper: unknown experiment '%s'\n\n", argv[1]);
  print_usage(stderr);
  return 2;
}
