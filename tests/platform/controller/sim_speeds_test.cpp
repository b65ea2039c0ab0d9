// loom-panda's default tour at every speed it accepts, in lockstep against
// sim's simulated arm with the simulator's contact check: six tours of about
// 25 s of robot time each (42 s in the release build), so label "experiment"
// (release build only; scripts/test --extended everywhere).
#include <doctest/doctest.h>

#include <array>
#include <memory>
#include <string>

#include "sim_harness.hpp"

using namespace loom;
using namespace loom::controller;
using loom::controller::test::arm_config;
using loom::controller::test::SimHarness;

TEST_CASE(
    "against the simulated arm: loom-panda's default tour has no contact with the walls at any speed it "
    "accepts, inside the limits") {
  // loom-panda --virtual --speed V (0.01 .. 2.5 m/s): the same controller, arm and contact check.
  constexpr double speeds[] = {0.5, 0.6, 1.0, 1.5, 2.0, 2.5};
  constexpr const char* tour[] = {"front-mid-left", "left-high", "front-low-center", "front-mid-center",
                                  "left-low"};
  for (const double v : speeds) {
    panda::CubbyFabricParams params;
    params.desired_speed_m_s = Scalar(v);
    const panda::CubbyFabricModel model = panda::make_cubby_fabric_model({}, params);
    auto h = std::make_unique<SimHarness>(model, ControllerOptions{}, controller::panda_default_config(),
                                          arm_config(model));
    std::array<Target, 5> targets{};
    for (std::size_t i = 0; i < targets.size(); ++i)
      REQUIRE(make_cubby_target(model.scene, tour[i], targets[i]));
    REQUIRE(h->controller().set_targets(targets));
    const sim::scene::Scene scene = sim::scene::scene_from_cubbies(model.scene);
    h->drives().set_scene(scene);
    h->start();
    h->run(130'000);  // 5 targets x (20 s limit + 0.2 s dwell) + bring-up and stop, at 1 kHz
    const ControllerReport& r = h->controller().report();
    INFO("speed " << v << " m/s: outcome " << std::string(to_string(r.outcome)) << ", reached "
                  << r.targets_reached << ", supervisor "
                  << std::string(supervisor::to_string(r.supervisor_reason)));
    REQUIRE(h->controller().finished());
    CHECK(r.outcome == Outcome::completed);
    // The simulator's own check (Franka's capsules vs the walls): no contact at all.
    REQUIRE(h->drives().contacts() != nullptr);
    CHECK(h->drives().contacts()->events().empty());
    CHECK(h->drives().contacts()->max_depth() == 0.0);
    // The fabric's covering spheres, which contain the capsules and lie at most
    // capsule_cover_inflation_m (5 mm) outside them, stay clear of the walls.
    CHECK(r.min_clearance_m > 0.0);
    // Inside the Panda's limits (the generator's 90 % box; the supervisor enforces 100 %).
    CHECK(r.max_velocity_ratio <= 1.0);
    CHECK(r.max_acceleration_ratio <= 1.0);
    CHECK(r.max_jerk_ratio <= 1.0);
    // Every target reached within its 20 s limit.
    CHECK(r.targets_reached == 5u);
  }
}
