// sim/replay: the recorder keeps a sample per interval with the largest limit
// ratios in it; what a replay page draws (frame poses, Franka's
// capsules on them, each covering sphere's clearance, the end effector) equals
// what the simulator's own kinematics and capsule-box distance give.
#include "loom/sim/replay/replay_recorder.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "loom/sim/scene/scene.hpp"

using namespace loom;

namespace {

Vec<7> random_configuration(std::mt19937& rng) {
  Vec<7> q;
  for (int j = 0; j < 7; ++j) {
    const double lo = panda::PandaModel::q_min_rad[j], hi = panda::PandaModel::q_max_rad[j];
    q(j) = Scalar(std::uniform_real_distribution<double>(lo + 0.1, hi - 0.1)(rng));
  }
  return q;
}

}  // namespace

TEST_CASE(
    "the recorder keeps the first cycle, one per sample period and the last, with the largest ratios since") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  sim::replay::ReplayRecorder rec(model, 0.02);
  const Vec<7> q = model.default_configurations[2];
  for (int k = 0; k <= 105; ++k) {  // 1 kHz, 0 .. 0.105 s
    supervisor::TrajectoryRatios r;
    r.velocity_ratio = Scalar(k == 33 ? 0.9 : 0.1);
    rec.record(k * 1e-3, q, 0, r);
  }
  const std::vector<sim::replay::ReplaySample> s = rec.evaluate();
  REQUIRE(s.size() == 7);  // 0, 0.02, ..., 0.1, then 0.105
  for (int i = 0; i < 6; ++i) CHECK(s[std::size_t(i)].t_s == doctest::Approx(0.02 * i));
  CHECK(s[6].t_s == doctest::Approx(0.105));
  // The spike at 0.033 s shows in the sample at 0.04 s, which covers 0.021 .. 0.040 s, and only there.
  for (std::size_t i = 0; i < s.size(); ++i)
    CHECK(double(s[i].ratios.velocity_ratio) == doctest::Approx(i == 2 ? 0.9 : 0.1));
  CHECK(rec.sample_count() == 7);
}

TEST_CASE("a replay sample draws Franka's capsules where the simulator's kinematics put them") {
  const panda::CubbyFabricModel model =
      panda::make_cubby_fabric_model({Scalar(-0.1), Scalar(0.1), Scalar(0.5)});
  const sim::dynamics::Model sim_model = sim::dynamics::make_model();
  sim::dynamics::Data sim_data;
  std::mt19937 rng(20231);
  sim::replay::ReplayRecorder rec(model, 0.001);
  std::vector<Vec<7>> qs;
  for (int k = 0; k < 200; ++k) {
    qs.push_back(random_configuration(rng));
    rec.record(k * 1e-3, qs.back(), -1);
  }
  const std::vector<sim::replay::ReplaySample> samples = rec.evaluate();
  REQUIRE(samples.size() == qs.size());
  double worst = 0;
  for (std::size_t k = 0; k < qs.size(); ++k) {
    sim::dynamics::JointVector q;
    for (int j = 0; j < 7; ++j) q(j) = qs[k](j);
    sim::dynamics::update_kinematics(sim_model, sim_data, q);
    const sim::dynamics::RigidTransform h = sim::dynamics::link7_to_hand();
    const sim::dynamics::RigidTransform& l7 = sim_data.link_pose[6];
    const sim::dynamics::RigidTransform hand{l7.rotation * h.rotation, l7.translation + l7.rotation * h.translation};
    for (const sim::scene::ArmCapsule& c : sim::scene::panda_capsules()) {
      sim::dynamics::RigidTransform pose;  // link0: the base itself
      if (c.link >= 1 && c.link <= 7) pose = sim_data.link_pose[std::size_t(c.link - 1)];
      if (c.link == 8) pose = hand;
      // The page: the capsule's end points in its frame, posed by the sample (frame index = link).
      const sim::replay::FramePose& f = samples[k].poses[std::size_t(c.link)];
      for (const sim::dynamics::Vec3& end : {c.a, c.b}) {
        const Vec<3> page = f.position_m + f.rotation * Vec<3>(end.x(), end.y(), end.z());
        const sim::dynamics::Vec3 ref = pose.translation + pose.rotation * end;
        worst = std::max(worst, double((page - Vec<3>(ref.x(), ref.y(), ref.z())).norm()));
      }
    }
  }
  CHECK(worst < 1e-9);
}

TEST_CASE(
    "each covering sphere's clearance is its distance to the nearest wall (the simulator's box distance)") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  std::vector<sim::scene::SceneBox> walls;  // every wall, the table included (the fabric's clearance includes it)
  for (const panda::OrientedBox& w : model.scene.walls)
    walls.push_back(sim::scene::SceneBox{"wall", w.center, w.half_extents, std::atan2(w.sin_yaw, w.cos_yaw)});
  std::mt19937 rng(7);
  sim::replay::ReplayRecorder rec(model, 0.001);
  for (int k = 0; k < 100; ++k) rec.record(k * 1e-3, random_configuration(rng), -1);
  const std::vector<sim::replay::ReplaySample> samples = rec.evaluate();
  const auto spheres = panda::capsule_cover_spheres<Scalar>();
  double worst = 0;
  int inside = 0;
  for (const sim::replay::ReplaySample& s : samples) {
    double smallest = 1e9;
    for (std::size_t k = 0; k < spheres.size(); ++k) {
      const sim::replay::FramePose& f = [&]() -> const sim::replay::FramePose& {
        for (std::size_t i = 0; i < sim::replay::replay_frames.size(); ++i)
          if (sim::replay::replay_frames[i] == spheres[k].center.frame) return s.poses[i];
        FAIL("a covering sphere on a frame the samples do not pose");
        return s.poses[0];
      }();
      const Vec<3> c = f.position_m + f.rotation * spheres[k].center.offset_m;
      const sim::dynamics::Vec3 p(c.x(), c.y(), c.z());
      double clearance = 1e9;
      for (const sim::scene::SceneBox& b : walls)
        clearance = std::min(clearance, -double(sim::scene::capsule_box_depth(p, p, spheres[k].radius_m, b)));
      worst = std::max(worst, std::fabs(clearance - s.clearance[k]));
      smallest = std::min(smallest, clearance);
      inside += clearance < 0 ? 1 : 0;
    }
    CHECK(s.min_clearance_m == doctest::Approx(smallest).epsilon(1e-9));
  }
  CHECK(worst < 1e-9);
  CHECK(inside > 0);  // random configurations reach into the shelves: the sign is exercised
}

TEST_CASE("the end effector is the fabric's TCP point and its speed the mean over each sample interval") {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model();
  sim::replay::ReplayRecorder rec(model, 0.02);
  Vec<7> q = model.default_configurations[1];
  for (int k = 0; k <= 100; ++k) {
    q(0) = Scalar(0.5 * std::sin(k * 1e-2));
    rec.record(k * 1e-3, q, -1);
  }
  const std::vector<sim::replay::ReplaySample> s = rec.evaluate();
  panda::PandaKinematicsData<Scalar> d;
  for (std::size_t i = 0; i < s.size(); ++i) {
    REQUIRE(panda::forward_kinematics(model.kinematics, d, s[i].q) == loom::Status::ok);
    CHECK(double((s[i].end_effector - panda::point_position(d, model.end_effector)).norm()) < 1e-12);
    if (i > 0) {
      const double mean =
          double((s[i].end_effector - s[i - 1].end_effector).norm()) / (s[i].t_s - s[i - 1].t_s);
      CHECK(s[i].speed_m_s == doctest::Approx(mean));
      CHECK(s[i].speed_m_s > 0);
    }
  }
  const std::string json = rec.to_json();
  CHECK(json.rfind("{\"format\":\"loom-replay\",\"version\":1,", 0) == 0);
  CHECK(json.find("\"count\":6,") != std::string::npos);
}

TEST_CASE("replay data goes beside its CSV") {
  CHECK(sim::replay::replay_path_for("out/demo/arm.csv") == "out/demo/arm.replay.json");
  CHECK(sim::replay::replay_path_for("trace") == "trace.replay.json");
}
