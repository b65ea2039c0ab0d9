// The random cubby family of loom-paper cubbies --random (sim/programs/paper cubbies.hpp): the
// problems are what the family promises -- reproducible per seed, bases in the paper's box of
// perturbations, start and target inside two different reachable cubbies and clear of every wall.
// Cheap (no motion is run): part of the normal suite.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>

#include "loom/sim/paper/cubbies.hpp"

namespace paper = loom::paper;
namespace panda = loom::panda;

TEST_CASE(
    "the random cubby family: the same problems for the same seed, bases in the box, start and target in two "
    "different reachable cubbies, every point at least 3 cm from every wall and behind the opening") {
  const paper::RandomCubbyFamily family;
  int in_each[panda::cubby_count] = {};
  for (std::uint64_t seed : {1ull, 2ull}) {
    for (int i = 0; i < 200; ++i) {
      const paper::CubbyProblem p = paper::random_cubby_problem(seed, i, family);
      const paper::CubbyProblem again = paper::random_cubby_problem(seed, i, family);
      CHECK(p.index == i);
      CHECK(p.base.x == again.base.x);
      CHECK(p.base.yaw == again.base.yaw);
      CHECK(p.goal.target == again.goal.target);
      CHECK(std::fabs(double(p.base.x)) <= family.base_xy_m);
      CHECK(std::fabs(double(p.base.y)) <= family.base_xy_m);
      CHECK(std::fabs(double(p.base.yaw)) <= family.base_yaw_rad);
      CHECK(p.start.cubby != p.goal.cubby);
      const panda::CubbyScene scene = panda::make_cubby_scene(p.base);
      for (const panda::CubbyGoal& g : {p.start, p.goal}) {
        REQUIRE(g.cubby >= 0);
        const panda::Cubby& c = scene.cubbies[g.cubby];
        CHECK(c.reachable);
        ++in_each[g.cubby];
        CHECK(double(scene.distance(g.target).distance) >= family.wall_clearance_m);
        const double depth = -double((g.target - c.opening_center).dot(c.outward));
        CHECK(depth >= family.wall_clearance_m);
        CHECK(depth <= double(panda::CubbyLayout::cubby_size));
        CHECK(panda::nearest_cubby(scene, g.target) == g.cubby);  // the sweep's "inside the target cubby"
      }
    }
    // Another seed, other problems.
    CHECK(paper::random_cubby_problem(1, 0, family).goal.target !=
          paper::random_cubby_problem(2, 0, family).goal.target);
  }
  // Every reachable cubby is drawn, the top row of the front shelf never (800 points, 10 cubbies).
  const panda::CubbyScene nominal = panda::make_cubby_scene();
  for (std::size_t c = 0; c < panda::cubby_count; ++c) {
    INFO(nominal.cubbies[c].name);
    if (nominal.cubbies[c].reachable)
      CHECK(in_each[c] > 40);
    else
      CHECK(in_each[c] == 0);
  }
}
