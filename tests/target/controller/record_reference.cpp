// Host tool: runs the whole-cycle run (whole_cycle.hpp) and writes its cycle
// records, the reference the Cortex-M7 image and the aarch64 test compare with.
//   record_controller_reference OUT.bin
// Re-record (and commit) when the controller's behaviour changes on purpose;
// test_target_controller_reference_on_host fails until then, naming this tool.
#include <cstdio>
#include <cstring>

#include "whole_cycle.hpp"

int main(int argc, char** argv) {
  if (argc != 2 || std::strcmp(argv[1], "--help") == 0) {
    std::printf("usage: %s OUT.bin\nRecords the whole-cycle run of the Panda controller (start-up, enable, a tour "
                "to one cubby, quick stop) on ideal drives, one 40-byte record per cycle.\n",
                argv[0]);
    return argc == 2 ? 0 : 2;
  }
  static loom::firmware::WholeCycleRun run;
  if (run.start() != loom::controller::StartupError::none) {
    std::fprintf(stderr, "error: the controller refused to start\n");
    return 1;
  }
  std::FILE* out = std::fopen(argv[1], "wb");
  if (out == nullptr) {
    std::fprintf(stderr, "error: cannot write %s\n", argv[1]);
    return 1;
  }
  std::size_t cycles = 0;
  loom::firmware::ControllerCycleRecord r;
  while (!run.finished() && cycles < 100000) {
    run.step(r);
    std::fwrite(&r, sizeof r, 1, out);
    ++cycles;
  }
  std::fclose(out);
  const auto& rep = run.controller().report();
  std::printf("%zu cycles, outcome %s, %zu/%zu reached, wrote %s\n", cycles, loom::controller::to_string(rep.outcome),
              rep.targets_reached, rep.target_count, argv[1]);
  return run.finished() && rep.outcome == loom::controller::Outcome::completed ? 0 : 1;
}
