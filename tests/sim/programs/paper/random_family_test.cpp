// The random cubby family of loom-paper cubbies --random (sim/programs/paper cubbies.hpp): the
// problems are what the family promises -- reproducible per seed, bases in the paper's box of
// perturbations, start and target inside two different reachable cubbies and clear of every wall;
// a seeded subset runs and is judged as the named pairs.
// Cheap (the sampler alone, and three problems on the ideal plant): part of the normal suite.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>

#include "loom/sim/paper/cubbies.hpp"

namespace paper = loom::sim::paper;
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

TEST_CASE(
    "a seeded subset of the random family runs on the ideal plant, judged as the pairs and the same on a "
    "second run") {
  // Problems 0-2 of the training seed (docs/tuning.md): about 3 s of CPU in release.
  paper::CubbyRunOptions options;
  options.plant = paper::CubbyPlant::ideal;
  const paper::RandomSweepResult a = paper::run_random(1, 0, 3, options);
  const paper::RandomSweepResult b = paper::run_random(1, 0, 3, options);
  REQUIRE(a.n == 3);
  REQUIRE(a.results.size() == 3);
  int successes = 0;
  for (std::size_t i = 0; i < a.results.size(); ++i) {
    const paper::PairResult& r = a.results[i];
    INFO("problem " << a.problems[i].index << ": " << r.note);
    CHECK(r.to == a.problems[i].goal.cubby);
    CHECK(r.success == (r.reached && r.start_reached && r.contacts == 0 && !r.limit_violation));
    CHECK(r.success == r.note.empty());
    if (r.reached) CHECK(r.final_error_m < 0.01);
    successes += r.success ? 1 : 0;
    CHECK(r.final_error_m == b.results[i].final_error_m);
    CHECK(r.time_to_target_s == b.results[i].time_to_target_s);
    CHECK(r.path_length_m == b.results[i].path_length_m);
  }
  CHECK(a.successes == successes);
  CHECK(a.success_rate() == doctest::Approx(successes / 3.0));
}
