// Linux (host and aarch64) counterpart of cycle_image.cpp for instruction
// counting under QEMU user mode: the whole-cycle run until N cycles of the
// running phase have passed, through the same loom_firmware_controller_cycle
// symbol, so scripts/measure-target can count each call in a
// `qemu-aarch64 -singlestep -d exec,nochain` trace (the last N calls are the
// running ones). Uses stdio (host program).
//   controller_cycle_count [N]   (default 3)
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "whole_cycle.hpp"

int main(int argc, char** argv) {
  if (argc > 1 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::printf("usage: %s [N]\nRuns the whole-cycle run of the Panda controller until N (default 3) cycles of "
                "its running phase\nhave passed, through loom_firmware_controller_cycle, for instruction counting "
                "under QEMU.\n",
                argv[0]);
    return 0;
  }
  const int n = argc > 1 ? std::atoi(argv[1]) : 3;
  if (n <= 0) {
    std::fprintf(stderr, "error: N must be a positive integer, got '%s'\n", argv[1]);
    return 2;
  }
  static loom::firmware::WholeCycleRun run;
  if (run.start() != loom::controller::StartupError::none) {
    std::fprintf(stderr, "error: the controller refused to start\n");
    return 1;
  }
  loom::firmware::ControllerCycleRecord r;
  int running = 0, cycles = 0;
  while (!run.finished() && running < n) {
    run.step(r);
    ++cycles;
    if (run.controller().phase() == loom::controller::Phase::running &&
        run.controller().last_report().motion_cycles > 0)
      ++running;
  }
  std::printf("ran %d cycles, the last %d of them running\n", cycles, running);
  return running == n ? 0 : 1;
}
