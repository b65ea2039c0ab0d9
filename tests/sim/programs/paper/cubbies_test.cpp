// The cubby experiment's measurements (sim/programs/paper cubbies.hpp): a
// reduced sweep meets the paper's outcome on both plants (loom-panda's
// controller against the simulated arm in lockstep, and ideal tracking), the
// lockstep run is exactly reproducible, the contact checks and the
// path-consistency metric measure what they claim.
#include "loom/sim/paper/cubbies.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <string>

using loom::Scalar;
using loom::Vec;
namespace paper = loom::sim::paper;
namespace panda = loom::panda;

namespace {
/// One pair of cubbies on one of the paper's bases (paper_bases() names).
struct PairCase {
  const char* base;
  const char* from;
  const char* to;
};
/// The paper base called `name` (a default CubbyBase, empty name, if there is none).
paper::CubbyBase paper_base(const char* name) {
  for (const paper::CubbyBase& b : paper::paper_bases())
    if (b.name == name) return b;
  return {};
}
}  // namespace

TEST_CASE(
    "sim plant: from front-low-left to each of the other 9 cubbies on the nominal base, the simulated arm "
    "ends "
    "within 1 cm inside the target cubby without contact or limit violation") {
  // loom-panda's controller against the simulated arm in lockstep (the default plant).
  paper::CubbyRunOptions options;
  REQUIRE(options.plant == paper::CubbyPlant::sim);
  const paper::SweepSummary s = paper::run_sweep(paper::paper_bases().front(), options, 9, nullptr);
  CHECK(s.n == 9);
  CHECK(s.successes == 9);
  CHECK(s.contacts == 0);
  CHECK(s.limit_violations == 0);
  CHECK(s.min_clearance_m > 0);
  for (const paper::PairResult& r : s.pairs) {
    INFO(r.from << " -> " << r.to << ": " << r.note);
    CHECK(r.final_error_m < 0.01);
    CHECK(r.start_reached);
    CHECK_FALSE(r.supervisor_fault);
    CHECK(r.time_to_target_s > 0);
    CHECK(r.time_to_target_s < options.time_limit_s);
  }
}

TEST_CASE("sim plant: a run in lockstep is exactly reproducible") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  paper::CubbyRunOptions options;
  paper::CubbyTrace a, b;
  const int from = model.scene.find("left-high"), to = model.scene.find("front-mid-right");
  const paper::PairResult ra = paper::run_pair(model, from, to, options, &a);
  const paper::PairResult rb = paper::run_pair(model, from, to, options, &b);
  CHECK(ra.success);
  CHECK(ra.final_error_m == rb.final_error_m);
  CHECK(ra.path_length_m == rb.path_length_m);
  CHECK(ra.time_to_target_s == rb.time_to_target_s);
  REQUIRE(a.q.size() == b.q.size());
  REQUIRE(!a.q.empty());
  CHECK(a.q.back() == b.q.back());
}

TEST_CASE(
    "ideal plant: the first 12 cubby pairs on the nominal base all succeed without contact or limit "
    "violation") {
  paper::CubbyRunOptions options;
  options.plant = paper::CubbyPlant::ideal;
  const paper::SweepSummary s = paper::run_sweep(paper::paper_bases().front(), options, 12, nullptr);
  CHECK(s.n == 12);
  CHECK(s.successes == 12);
  CHECK(s.contacts == 0);
  CHECK(s.limit_violations == 0);
  CHECK(s.min_clearance_m > 0);
  for (const paper::PairResult& r : s.pairs) CHECK(r.final_error_m < 0.01);
}

TEST_CASE("a pair whose start cubby was never reached is not a success, whatever the move after it reached") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  const int from = model.scene.find("front-low-left"), to = model.scene.find("front-mid-right");
  paper::CubbyRunOptions options;
  options.plant = paper::CubbyPlant::ideal;
  const paper::PairResult posed = paper::run_pair(model, from, to, options);
  CHECK(posed.start_reached);
  CHECK(posed.success);
  options.settle_s = 0.05;  // 50 ms: the arm is still at its default posture when the goal changes
  const paper::PairResult unposed = paper::run_pair(model, from, to, options);
  CHECK_FALSE(unposed.start_reached);
  CHECK_FALSE(unposed.success);
  CHECK(unposed.note.rfind("start cubby not reached", 0) == 0);
}

TEST_CASE(
    "sim plant: on the bases shifted toward a side shelf the pairs from its cubbies start clear of it and "
    "succeed") {
  // The default configuration pointing at the nearer side shelf is 41 mm into its side wall there
  // (Franka's capsules); the pair used to start in it and never leave: 10,007 contact cycles and
  // "start cubby not reached" for right-low -> front-low-left on (-0.1,-0.1,0).
  for (const PairCase c : {PairCase{"(-0.1,-0.1,0)", "right-low", "front-low-left"},
                           PairCase{"(-0.1,+0.1,0)", "left-low", "front-low-right"}}) {
    INFO(c.base << " " << c.from << " -> " << c.to);
    const paper::CubbyBase base = paper_base(c.base);
    REQUIRE(base.name == c.base);
    const panda::CubbyFabricModel model = panda::make_cubby_fabric_model(base.pose);
    const int from = model.scene.find(c.from);
    const int start = panda::select_default_configuration(model, model.scene.cubbies[from].target);
    CHECK(paper::capsule_penetration(model.scene, model.default_configurations[start], nullptr) < 0);
    const paper::PairResult r =
        paper::run_pair(model, from, model.scene.find(c.to), paper::CubbyRunOptions{});
    INFO(r.note);
    CHECK(r.start_reached);
    CHECK(r.success);
    CHECK(r.contacts == 0);
    CHECK(r.min_clearance_m > 0);
  }
}

TEST_CASE(
    "sim plant: pairs whose hand crept under a shelf board reach their target; with the paper's extraction "
    "factor and the earlier barrier, objective and speed they do not") {
  // These two were among the 8 of 720 pairs not reached within 10 s: the hand crawled under the
  // board between two cubbies, 0.005-0.05 m/s, while the joints moved at 0.4-2.3 rad/s
  // (CubbyFabricParams::extraction_joint_length_m and the collision metric's k_b say why).
  for (const PairCase c : {PairCase{"rotated-30ccw", "front-low-left", "front-mid-left"},
                           PairCase{"(-0.1,-0.1,-pi/6)", "front-mid-center", "front-mid-right"}}) {
    INFO(c.base << " " << c.from << " -> " << c.to);
    const paper::CubbyBase base = paper_base(c.base);
    REQUIRE(base.name == c.base);
    const panda::CubbyFabricModel model = panda::make_cubby_fabric_model(base.pose);
    const int from = model.scene.find(c.from), to = model.scene.find(c.to);
    const paper::PairResult r = paper::run_pair(model, from, to, paper::CubbyRunOptions{});
    INFO(r.note);
    CHECK(r.success);
    CHECK(r.time_to_target_s < 6.0);  // of the 10 s limit; simulated time, not wall-clock
    CHECK(r.contacts == 0);

    panda::CubbyFabricParams before = model.params;
    before.extraction_joint_length_m = 0;  // the paper's |xd|^2
    before.collision.k_b = Scalar(0.02);   // the barrier metric of the earlier tuning
    before.objective.m_high = Scalar(2);   // and its objective metric: 2 within about 0.1 m,
    before.objective.alpha_m = Scalar(10);  // which by itself also lets the hand out from under
    before.objective.radius = Scalar(0.1);  // the board now (docs/tuning.md),
    before.collision.alpha_b = Scalar(2e-9);  // the barrier potential of the earlier tuning
    before.desired_speed_m_s = Scalar(0.5);   // and its execution speed
    const paper::PairResult old = paper::run_pair(panda::make_cubby_fabric_model(base.pose, before), from, to,
                                                  paper::CubbyRunOptions{});
    INFO("before: " << old.note << ", " << old.time_to_target_s << " s");
    // On the rotated base the earlier parameters still leave the hand under the board. (On the
    // other, with the speed-scaled gains, they reach it too: there the pair shows only that the
    // defaults do.)
    if (c.base == std::string("rotated-30ccw")) {
      CHECK_FALSE(old.success);
      CHECK(old.note == "not reached in time");
    }
  }
}

TEST_CASE("a contact or a limit violation on the way to the start cubby fails the pair and counts to it") {
  paper::PairResult move;  // a clean, successful second leg
  move.reached = move.success = true;
  move.min_clearance_m = 0.02;
  paper::PairResult start = move;  // a clean first leg
  const paper::PairResult clean = paper::judged_with_start(move, start);
  CHECK(clean.success);
  CHECK(clean.contacts == 0);
  CHECK(clean.note.empty());

  start.contacts = 3;  // the simulator saw the arm in a wall on its way to the start cubby
  start.max_depth_m = 0.041;
  start.min_clearance_m = -0.046;
  const paper::PairResult touched = paper::judged_with_start(move, start);
  CHECK_FALSE(touched.success);
  CHECK(touched.start_reached);
  CHECK(touched.contacts == 3);
  CHECK(touched.max_depth_m == doctest::Approx(0.041));
  CHECK(touched.min_clearance_m == doctest::Approx(-0.046));
  CHECK(touched.note == "contact on the way to the start cubby");

  start = move;
  start.limit_violation = true;
  const paper::PairResult limited = paper::judged_with_start(move, start);
  CHECK_FALSE(limited.success);
  CHECK(limited.limit_violation);
  CHECK(limited.note == "joint limit on the way to the start cubby");
}

TEST_CASE("without the collision layer the same fabric hits the cubbies (the contact checks can fail)") {
  // front-low-left -> front-mid-right crosses the divider walls when nothing avoids them.
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  for (const paper::CubbyPlant plant : {paper::CubbyPlant::sim, paper::CubbyPlant::ideal}) {
    INFO("plant " << paper::to_string(plant));
    paper::CubbyRunOptions options;
    options.plant = plant;
    options.layers = 1;
    const paper::PairResult r = paper::run_pair(model, model.scene.find("front-low-left"),
                                                model.scene.find("front-mid-right"), options);
    CHECK(r.contacts > 0);
    CHECK(r.max_depth_m > 0);
    CHECK_FALSE(r.success);
  }
}

TEST_CASE("the capsule check sees a wall through the hand and none at the default posture") {
  const Vec<panda::dof> q = panda::cubby_default_configurations()[2];  // front, hand at x ~ 0.51 m
  const panda::CubbyScene nominal = panda::make_cubby_scene();
  CHECK(paper::capsule_penetration(nominal, q, nullptr) < 0);
  // Move the robot 0.35 m toward the shelf: its back panel (world x 0.85..0.87) is now at 0.50..0.52 m.
  const panda::CubbyScene moved = panda::make_cubby_scene(panda::BasePose{Scalar(0.35), 0, 0});
  int capsule = -1;
  CHECK(paper::capsule_penetration(moved, q, &capsule) > 0);
  CHECK(capsule >= 0);
}

TEST_CASE("the arc-length integral is zero for a path against itself and the offset for a shifted copy") {
  std::vector<Vec<panda::dof>> a, b;
  for (int i = 0; i <= 100; ++i) {
    Vec<panda::dof> q = Vec<panda::dof>::Zero();
    q(0) = Scalar(i) * Scalar(0.01);
    a.push_back(q);
    q(1) = Scalar(0.05);
    b.push_back(q);
  }
  CHECK(paper::arc_length_integral(a, a) == doctest::Approx(0.0));
  CHECK(paper::arc_length_integral(a, b) == doctest::Approx(0.05).epsilon(1e-9));
}
