// Scenes and the arm-vs-scene contact check.
#include "loom/sim/scene/scene.hpp"

#include <doctest/doctest.h>

using namespace loom;
using namespace loom::sim;
using namespace loom::sim::scene;
using namespace loom::sim::dynamics;

TEST_CASE("capsule-box depth equals the analytic value for axis-aligned and rotated boxes (1e-9 m)") {
  SceneBox box{"b", Vec3(1, 0, 0), Vec3(0.1, 0.2, 0.3), 0};
  // Segment parallel to the box's -x face at distance 0.05, radius 0.06: depth 0.01.
  CHECK(capsule_box_depth(Vec3(0.85, -0.1, 0), Vec3(0.85, 0.1, 0), 0.06, box) ==
        doctest::Approx(0.01).epsilon(1e-9));
  // Far away: negative depth = -(distance - r).
  CHECK(capsule_box_depth(Vec3(0, 0, 0), Vec3(0, 0, 1), 0.05, box) ==
        doctest::Approx(-(0.9 - 0.05)).epsilon(1e-9));
  // Rotated by 90 degrees: the x half extent is now 0.2.
  box.yaw = 1.5707963267948966;
  CHECK(capsule_box_depth(Vec3(0.75, -0.1, 0), Vec3(0.75, 0.1, 0), 0.06, box) ==
        doctest::Approx(0.01).epsilon(1e-9));
}

TEST_CASE("scene file: boxes and cubbies parse; errors name the line") {
  Scene s;
  const SceneLoadResult ok =
      parse_scene("# c\nbox table 0.5 0 -0.01 0.5 0.5 0.01\ncubbies c 0.5 0 0 0 3 2 0.3 0.3 0.02\n", s);
  CHECK(ok.ok);
  CHECK(s.boxes.size() == 1 + 1 + 3 + 4);  // table + back + 3 plates + 4 walls
  Scene bad;
  const SceneLoadResult e = parse_scene("box a 0 0 0 1 1 1\nsphere x 1\n", bad);
  CHECK_FALSE(e.ok);
  CHECK(e.line == 2);
}

TEST_CASE("cubby scene: the ready pose is collision-free, reaching through the front shelf's wall is not") {
  Scene s;
  const SceneLoadResult r = load_scene("sim/scenes/cubbies.scene", s);
  CHECK(r.ok);
  CHECK(s.boxes.size() == 9 + 2 * 6);  // front: back, 4 dividers, 4 shelves; sides: back, 2 sides, 3 shelves
  const dynamics::Model model = dynamics::make_model();
  ContactMonitor monitor(s);
  const dynamics::JointVector ready = (dynamics::JointVector() << 0, -0.785, 0, -2.356, 0, 1.571, 0.785).finished();
  CHECK(monitor.check(model, ready, 0) == 0);
  // Stretch the arm forward and down: the hand hits the front shelf.
  const dynamics::JointVector reach = (dynamics::JointVector() << 0, 1.2, 0, -0.3, 0, 1.5, 0.785).finished();
  CHECK(monitor.check(model, reach, 1'000'000) > 0);
  CHECK_FALSE(monitor.events().empty());
  if (!monitor.events().empty()) {
    const ContactEvent& e = monitor.events().front();
    MESSAGE("first contact: " << std::string(panda_link_name(e.link)) << " with " << s.boxes[e.box].name
                              << ", depth " << e.depth_m);
    CHECK(e.time_ns == 1'000'000);
    CHECK(e.depth_m > 0);
  }
  // Staying in contact is not a new event.
  CHECK(monitor.check(model, reach, 2'000'000) == 0);
}
