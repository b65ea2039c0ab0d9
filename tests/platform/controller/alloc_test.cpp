// No heap after start-up: a whole lockstep run (bring-up, a two-cubby tour,
// the stop) allocates nothing once the harness is constructed.
#include <doctest/doctest.h>

#include "ideal_drives.hpp"
#include "loom/platform/controller/lockstep.hpp"
#include "loom/test/alloc_counter.hpp"

using namespace loom;
using namespace loom::controller;

TEST_CASE("a full lockstep run from start() to the quick stop allocates nothing") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  test::IdealDrivesConfig dc;
  for (int j = 0; j < 7; ++j) dc.q0[static_cast<std::size_t>(j)] = model.default_configurations[2](j);
  Lockstep<test::IdealDrives, test::IdealDrivesConfig> h(model, ControllerOptions{},
                                                         controller::panda_default_config(), dc);
  std::array<Target, 2> targets{};
  REQUIRE(make_cubby_target(model.scene, "front-mid-left", targets[0]));
  REQUIRE(make_cubby_target(model.scene, "front-low-center", targets[1]));
  REQUIRE(h.controller().set_targets(targets));
  ControllerEvent e;
  std::uint64_t cycles = 0;
  loom::test::AllocationWindow window;
  h.start();
  while (!h.controller().finished() && cycles < 40'000) {
    h.step();
    while (h.controller().poll_event(e)) {
    }
    ++cycles;
  }
  const ControllerReport& r = h.controller().report();
  const auto allocations = window.allocations();
  REQUIRE(h.controller().finished());
  CHECK(r.outcome == Outcome::completed);
  CHECK(r.targets_reached == 2);
  CHECK(cycles > 1000);
  CHECK(allocations == 0);
}
