// The scene file loom-sim checks contacts against in the demo
// (sim/scenes/cubbies.scene) describes the same world as the fabric's cubby
// scene (robots/panda make_cubby_scene, through the fault harness's
// scene_from_cubbies): box for box, centres, half extents and yaw within
// 1e-9 m / rad (the file prints 4 decimals of values that are multiples of
// 0.01 m). If either drifts, the simulator's independent contact check would
// judge the fabric against a world the fabric never saw.
#include <doctest/doctest.h>

#include <cmath>

#include "loom/sim/faults/harness.hpp"
#include "loom/sim/scene/scene.hpp"

using namespace loom;

TEST_CASE("sim/scenes/cubbies.scene holds exactly the fabric's cubby walls") {
  sim::scene::Scene file;
  const sim::scene::SceneLoadResult r = sim::scene::load_scene("sim/scenes/cubbies.scene", file);
  REQUIRE_MESSAGE(r.ok, r.message);
  const sim::scene::Scene fabric = sim::faults::scene_from_cubbies(panda::make_cubby_scene());
  REQUIRE(file.boxes.size() == fabric.boxes.size());
  constexpr double tolerance = 1e-9;
  for (std::size_t i = 0; i < file.boxes.size(); ++i) {
    const sim::scene::SceneBox& a = file.boxes[i];
    const sim::scene::SceneBox& b = fabric.boxes[i];
    INFO("box " << i << " (" << a.name << ")");
    CHECK((a.centre - b.centre).cwiseAbs().maxCoeff() < tolerance);
    CHECK((a.half_extents - b.half_extents).cwiseAbs().maxCoeff() < tolerance);
    CHECK(std::fabs(std::remainder(a.yaw - b.yaw, 2 * M_PI)) < tolerance);
  }
}
