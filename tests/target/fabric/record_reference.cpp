// Host program: runs a Panda fabric closed-loop for 1,000 cycles and records,
// per cycle, the state fed to it and the acceleration it returned. The
// Cortex-M7 images replay those states and compare their accelerations with
// these. Host-only (uses stdio), built by name; rerun it when a fabric's maths changes
// (test_target_fabric_reference_on_host says so: on x86-64 a re-run must give the
// committed file byte for byte):
//   cmake --build build --target record_fabric_reference
//   build/bin/record_fabric_reference layer1 tests/target/fabric/panda_layer1_reference.bin
//   build/bin/record_fabric_reference cubby tests/target/fabric/panda_cubby_reference.bin
#include <cstdio>
#include <cstring>

#include "control_cycle.hpp"

namespace {
template <typename Fabric>
int record(const char* path) {
  using namespace loom::firmware;
  std::FILE* out = std::fopen(path, "wb");
  if (out == nullptr) {
    std::fprintf(stderr, "error: cannot open %s for writing\n", path);
    return 1;
  }
  static Fabric fabric;
  static FabricIo<Fabric> io;
  double first_distance = 0, last_distance = 0;
  bool written = true;
  const int cycles =
      run_reference(fabric, io, [&](int cycle, const ReferenceRecord& r, const FabricIo<Fabric>& now) {
        written = std::fwrite(&r, sizeof r, 1, out) == 1;
        if (cycle == 0) first_distance = now.out.target_distance;
        last_distance = now.out.target_distance;
        if (cycle % 250 == 0) std::printf("cycle %d: distance to target %.4f m\n", cycle, last_distance);
        return written;
      });
  std::fclose(out);
  if (!written) {
    std::fprintf(stderr, "error: write to %s failed\n", path);
    return 1;
  }
  if (cycles < reference_cycles) {
    std::fprintf(stderr, "error: cycle %d: fabric status %s\n", cycles, loom::to_string(io.out.status));
    return 1;
  }
  std::printf("recorded %d cycles to %s: end-effector distance to target %.4f m -> %.4f m\n",
              reference_cycles, path, first_distance, last_distance);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  const bool help = argc > 1 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0);
  if (help || argc != 3) {
    std::printf(
        "usage: %s layer1|cubby OUTPUT.bin\n"
        "Runs the Panda layer-1 fabric (tests/target/fabric/panda_layer1_fabric.hpp) or the full\n"
        "cubby fabric (panda_cubby_fabric.hpp) closed-loop for %d cycles at 1 kHz and writes per\n"
        "cycle q, qd, qdd (7 little-endian doubles each).\n",
        argv[0], loom::firmware::reference_cycles);
    return help ? 0 : 2;
  }
  static_assert(sizeof(loom::Scalar) == sizeof(double), "record with the double build");
  if (std::strcmp(argv[1], "layer1") == 0) return record<loom::firmware::PandaLayer1>(argv[2]);
  if (std::strcmp(argv[1], "cubby") == 0) return record<loom::firmware::PandaCubby>(argv[2]);
  std::fprintf(stderr, "error: unknown fabric '%s' (layer1 or cubby)\n", argv[1]);
  return 2;
}
