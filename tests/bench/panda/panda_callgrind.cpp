// Instruction count per call of one benchmark case: runs N calls between
// callgrind's start/stop markers, so
//   valgrind --tool=callgrind --instr-atstart=no loom_callgrind_panda --case C --calls N
// reports exactly N calls' instructions (scripts/bench-panda divides by N).
// Outside valgrind the markers are no-ops and it just runs.
#include <valgrind/callgrind.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "panda_bench_cases.hpp"

namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: loom_callgrind_panda --case CASE [--calls N] | --check\n"
               "  CASE: loom-flange | kdl-flange | loom-spheres | loom-spheres6 | kdl-spheres\n"
               "  N:    calls inside the instrumented window (default 1000)\n"
               "  --check: loom-spheres6 and kdl-spheres compute the same positions, Jacobians and\n"
               "           Jdot*qd over every input (within 1e-9); exit 1 if not\n"
               "Run under: valgrind --tool=callgrind --instr-atstart=no\n");
}

template <typename Case>
int measure(long calls) {
  Case c;
  c.run(0);  // warm-up outside the window (first-touch, lazy binding)
  // With --instr-atstart=no nothing before START is counted, so the totals
  // of the output file are the N calls alone (plus the two marker requests).
  CALLGRIND_START_INSTRUMENTATION;
  for (long i = 0; i < calls; ++i) c.run(static_cast<int>(i));
  CALLGRIND_STOP_INSTRUMENTATION;
  std::printf("ran %ld calls (checksum %.6f)\n", calls, c.sink);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string which;
  long calls = 1000;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h")) {
      usage(stdout);
      return 0;
    } else if (!std::strcmp(argv[i], "--check")) {
      const loom::bench::SphereDifference d = loom::bench::compare_sphere_cases();
      std::printf("loom vs KDL, %d spheres x %d inputs: max |dx| %.2e m, |dJ| %.2e, |d(Jdot qd)| %.2e\n",
                  loom::bench::kSpheres, loom::bench::kInputs, d.position, d.jacobian, d.bias);
      return d.position < 1e-9 && d.jacobian < 1e-9 && d.bias < 1e-9 ? 0 : 1;
    } else if (!std::strcmp(argv[i], "--case") && i + 1 < argc) {
      which = argv[++i];
    } else if (!std::strcmp(argv[i], "--calls") && i + 1 < argc) {
      calls = std::strtol(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "error: unknown argument '%s'\n", argv[i]);
      usage(stderr);
      return 2;
    }
  }
  if (calls <= 0) {
    std::fprintf(stderr, "error: --calls must be a positive integer\n");
    return 2;
  }
  if (which == "loom-flange") return measure<loom::bench::LoomFlange>(calls);
  if (which == "kdl-flange") return measure<loom::bench::KdlFlange>(calls);
  if (which == "loom-spheres") return measure<loom::bench::LoomSpheres>(calls);
  if (which == "loom-spheres6") return measure<loom::bench::LoomSpheres6>(calls);
  if (which == "kdl-spheres") return measure<loom::bench::KdlSpheres>(calls);
  std::fprintf(stderr, "error: --case is required and must be one of the listed cases\n");
  usage(stderr);
  return 2;
}
