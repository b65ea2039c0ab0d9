// Host check of the recorded Panda references: replaying the recorded states
// through the fabric built on this host gives the recorded accelerations, and on
// the recording build (x86-64 without FMA contraction) the closed-loop run gives
// the files byte for byte. If a fabric's maths changes, even in its rounding, this
// fails and names the command that re-records the reference (the target images
// compare against it).
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "control_cycle.hpp"

namespace {
// Host-only: reads the whole file into a std::vector (tests may allocate).
std::vector<loom::firmware::ReferenceRecord> read_reference(const char* name) {
  std::vector<loom::firmware::ReferenceRecord> records(loom::firmware::reference_cycles);
  const std::string path = std::string(LOOM_SOURCE_DIR "/tests/target/fabric/") + name;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  REQUIRE_MESSAGE(f != nullptr, "missing " << path);
  const std::size_t n = std::fread(records.data(), sizeof(records[0]), records.size(), f);
  std::fclose(f);
  REQUIRE(n == records.size());
  return records;
}

template <typename Fabric>
loom::firmware::FabricIo<Fabric> replay(Fabric& fabric, const loom::firmware::ReferenceRecord& r) {
  loom::firmware::FabricIo<Fabric> io;
  for (int j = 0; j < loom::firmware::panda_dof; ++j) io.q(j) = r.q[j], io.qd(j) = r.qd[j];
  loom::firmware::evaluate_only(fabric, io);
  return io;
}

template <typename Fabric>
double worst_difference(const char* file) {
  using namespace loom::firmware;
  const auto records = read_reference(file);
  static Fabric fabric;
  double worst = 0;
  int worst_cycle = -1;
  for (int c = 0; c < reference_cycles; ++c) {
    const auto io = replay(fabric, records[c]);
    REQUIRE(loom::is_usable(io.out.status));
    for (int j = 0; j < panda_dof; ++j) {
      const double e = std::fabs(io.out.qdd(j) - records[c].qdd[j]) / (1.0 + std::fabs(records[c].qdd[j]));
      if (!(e <= worst)) worst = e, worst_cycle = c;
    }
  }
  MESSAGE(std::string(file) << ": worst scaled difference " << worst << " at cycle " << worst_cycle);
  return worst;
}

/// The first cycle at which the closed-loop run on this build differs from the file in any
/// byte (q, qd or qdd), -1 if none.
template <typename Fabric>
int first_cycle_not_reproduced(const char* file) {
  using namespace loom::firmware;
  const auto records = read_reference(file);
  static Fabric fabric;
  static FabricIo<Fabric> io;
  int differing = -1;
  const int cycles = run_reference(fabric, io, [&](int c, const ReferenceRecord& r, const FabricIo<Fabric>&) {
    if (std::memcmp(&r, &records[static_cast<std::size_t>(c)], sizeof r) != 0) differing = c;
    return differing < 0;
  });
  REQUIRE((cycles == reference_cycles || differing >= 0));
  return differing;
}
}  // namespace

TEST_CASE("the host reproduces the recorded layer-1 accelerations within 1e-9 (1 + |qdd|)") {
  const double worst = worst_difference<loom::firmware::PandaLayer1>("panda_layer1_reference.bin");
  INFO(
      "if the fabric's maths changed on purpose, re-record with `cmake --build build --target "
      "record_fabric_reference` and build/bin/record_fabric_reference layer1 "
      "tests/target/fabric/panda_layer1_reference.bin");
  CHECK(worst <= 1e-9);
}

TEST_CASE("the host reproduces the recorded cubby-fabric accelerations within 1e-9 (1 + |qdd|)") {
  const double worst = worst_difference<loom::firmware::PandaCubby>("panda_cubby_reference.bin");
  INFO(
      "if the cubby fabric or its defaults changed on purpose, re-record with `cmake --build build "
      "--target record_fabric_reference` and build/bin/record_fabric_reference cubby "
      "tests/target/fabric/panda_cubby_reference.bin");
  CHECK(worst <= 1e-9);
}

TEST_CASE("re-recording on this build reproduces both reference files byte for byte") {
#if defined(__x86_64__) && !defined(__FMA__)
  // The files were recorded here (x86-64, SSE2 doubles, no FMA to contract into): the same
  // maths gives the same bits. A change that moves only the last bits still changes what the
  // target images are compared against: re-record then.
  CHECK_MESSAGE(
      first_cycle_not_reproduced<loom::firmware::PandaLayer1>("panda_layer1_reference.bin") == -1,
      "re-record: build/bin/record_fabric_reference layer1 tests/target/fabric/panda_layer1_reference.bin");
  CHECK_MESSAGE(
      first_cycle_not_reproduced<loom::firmware::PandaCubby>("panda_cubby_reference.bin") == -1,
      "re-record: build/bin/record_fabric_reference cubby tests/target/fabric/panda_cubby_reference.bin");
#else
  // Elsewhere the bits may differ from the recording build's (under qemu-aarch64 the layer-1
  // replay is exact, the cubby replay within 2.3e-14 of 1 + |qdd|); the replay above bounds
  // the difference.
  MESSAGE("not the recording build (x86-64 without FMA): byte-for-byte check skipped");
#endif
}

TEST_CASE("the recorded closed-loop runs move the end effector towards the target") {
  using namespace loom::firmware;
  {
    const auto records = read_reference("panda_layer1_reference.bin");
    static PandaLayer1 fabric;
    const double first = replay(fabric, records[0]).out.target_distance;
    const double last = replay(fabric, records[reference_cycles - 1]).out.target_distance;
    // The reference must exercise the fabric (not a robot at rest at the goal).
    CHECK(first > 0.1);
    CHECK(last < 0.5 * first);
  }
  {
    const auto records = read_reference("panda_cubby_reference.bin");
    static PandaCubby fabric;
    double min_clearance = 1e30, first = 0, last = 0, peak_speed = 0;
    for (int c = 0; c < reference_cycles; ++c) {
      const auto io = replay(fabric, records[c]);
      min_clearance = std::fmin(min_clearance, io.out.min_clearance_m);
      if (c == 0) first = io.out.target_distance;
      last = io.out.target_distance;
      double speed2 = 0;
      for (int j = 0; j < panda_dof; ++j) speed2 += records[c].qd[j] * records[c].qd[j];
      peak_speed = std::fmax(peak_speed, std::sqrt(speed2));
    }
    MESSAGE("cubby run: distance " << first << " -> " << last << " m, min clearance " << min_clearance
                                   << " m, peak joint speed " << peak_speed << " rad/s");
    CHECK(first > 0.1);
    CHECK(last < first);
    CHECK(peak_speed > 0.1);     // the arm moves
    CHECK(min_clearance > 0.0);  // and touches no wall
  }
}
