#include "loom/sim/replay/replay_recorder.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include "loom/robots/panda/kinematics.hpp"
#include "loom/sim/scene/scene.hpp"

namespace loom::sim::replay {

namespace {

/// Writes JSON text: values in objects take a key, values in arrays none; the
/// commas come by themselves. Numbers at a fixed number of decimals (-0 as 0,
/// non-finite ones as null).
class JsonWriter {
 public:
  std::string& str() { return s_; }
  JsonWriter& begin_object(const char* key = nullptr) { return open(key, '{'); }
  JsonWriter& end_object() { return close('}'); }
  JsonWriter& begin_array(const char* key = nullptr) { return open(key, '['); }
  JsonWriter& end_array() { return close(']'); }
  JsonWriter& number(const char* key, double x, int decimals) {
    item(key);
    if (!std::isfinite(x)) {
      s_ += "null";
      return *this;
    }
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
    const char* p = buf;
    if (buf[0] == '-' && std::strspn(buf + 1, "0.") == std::strlen(buf + 1)) ++p;  // "-0.000" is 0
    s_ += p;
    return *this;
  }
  JsonWriter& number(double x, int decimals) { return number(nullptr, x, decimals); }
  JsonWriter& integer(const char* key, long long n) {
    item(key);
    s_ += std::to_string(n);
    return *this;
  }
  JsonWriter& boolean(const char* key, bool b) {
    item(key);
    s_ += b ? "true" : "false";
    return *this;
  }
  JsonWriter& null(const char* key) {
    item(key);
    s_ += "null";
    return *this;
  }
  JsonWriter& string(const char* key, const std::string& t) {
    item(key);
    quoted(t);
    return *this;
  }
  JsonWriter& string(const std::string& t) { return string(nullptr, t); }
  template <typename V>
  JsonWriter& vec3(const char* key, const V& v, int decimals) {
    begin_array(key);
    for (int i = 0; i < 3; ++i) number(double(v[i]), decimals);
    return end_array();
  }

 private:
  JsonWriter& open(const char* key, char bracket) {
    item(key);
    s_ += bracket;
    first_.push_back(true);
    return *this;
  }
  JsonWriter& close(char bracket) {
    s_ += bracket;
    first_.pop_back();
    return *this;
  }
  void item(const char* key) {
    if (!first_.empty()) {
      if (!first_.back()) s_ += ',';
      first_.back() = false;
    }
    if (key != nullptr) {
      quoted(key);
      s_ += ':';
    }
  }
  void quoted(const std::string& t) {
    s_ += '"';
    for (const char c : t) {
      if (c == '"' || c == '\\') {
        s_ += '\\';
        s_ += c;
      } else if (static_cast<unsigned char>(c) < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
        s_ += buf;
      } else {
        s_ += c;
      }
    }
    s_ += '"';
  }
  std::string s_;
  std::vector<bool> first_;  ///< per open object or array: nothing written in it yet
};

constexpr int position_decimals = 4;  // 0.1 mm
constexpr int unit_decimals = 5;      // quaternions, directions
constexpr int ratio_decimals = 4;

int frame_slot(panda::Frame f) {
  for (std::size_t i = 0; i < replay_frames.size(); ++i)
    if (replay_frames[i] == f) return static_cast<int>(i);
  return -1;
}

}  // namespace

ReplayRecorder::ReplayRecorder(const panda::CubbyFabricModel& model, double sample_period_s)
    : model_(&model), sample_period_s_(sample_period_s > 0 ? sample_period_s : 0.02) {}

void ReplayRecorder::add_cubby_target(int cubby) {
  if (cubby < 0 || cubby >= static_cast<int>(model_->scene.cubbies.size())) return;
  const panda::Cubby& c = model_->scene.cubbies[static_cast<std::size_t>(cubby)];
  targets_.push_back(ReplayTarget{c.name, c.target, true, c.waypoint});
}

void ReplayRecorder::record(double t_s, const Vec<panda::dof>& q, int goal,
                            const supervisor::TrajectoryRatios& ratios) {
  if (std::isnan(ratios.velocity_ratio)) {
    since_ = ratios;  // not known
  } else {
    since_.velocity_ratio = std::fmax(since_.velocity_ratio, ratios.velocity_ratio);
    since_.acceleration_ratio = std::fmax(since_.acceleration_ratio, ratios.acceleration_ratio);
    since_.jerk_ratio = std::fmax(since_.jerk_ratio, ratios.jerk_ratio);
  }
  last_ = Sample{t_s, q, goal, since_};
  pending_ = true;
  if (samples_.empty() || t_s >= next_sample_t_ - 1e-9) {
    samples_.push_back(last_);
    pending_ = false;
    since_ = {};
    next_sample_t_ = t_s + sample_period_s_;
  }
}

std::vector<ReplaySample> ReplayRecorder::evaluate() const {
  std::vector<Sample> kept = samples_;
  if (pending_) kept.push_back(last_);
  const panda::CubbyFabricModel& m = *model_;
  std::vector<ReplaySample> out(kept.size());
  panda::PandaKinematicsData<Scalar> kin;
  for (std::size_t s = 0; s < kept.size(); ++s) {
    ReplaySample& r = out[s];
    r.t_s = kept[s].t_s;
    r.q = kept[s].q;
    r.goal = kept[s].goal;
    r.ratios = kept[s].ratios;
    if (panda::forward_kinematics(m.kinematics, kin, r.q) != Status::ok) {
      // A sample with a non-finite q has no arm: NaN everywhere (null in the JSON), no speed.
      constexpr double nan = std::numeric_limits<double>::quiet_NaN();
      for (FramePose& p : r.poses) p.position_m.setConstant(Scalar(nan));
      r.clearance.fill(nan);
      r.min_clearance_m = nan;
      r.end_effector.setConstant(Scalar(nan));
      continue;
    }
    for (std::size_t f = 0; f < replay_frames.size(); ++f) {
      const int fi = panda::frame_index(replay_frames[f]);
      r.poses[f].position_m = kin.position_m[fi];
      r.poses[f].rotation = Eigen::Quaternion<Scalar>(kin.rotation[fi]).normalized();
    }
    r.min_clearance_m = 1e30;
    for (int k = 0; k < panda::cover_point_count; ++k) {
      const int i = panda::fitted_point_count + k;
      const Vec<3> c = panda::point_position(kin, m.collision_points[i]);
      r.clearance[std::size_t(k)] = double(m.scene.distance(c).distance - m.collision_radii[i]);
      r.min_clearance_m = std::min(r.min_clearance_m, r.clearance[std::size_t(k)]);
    }
    r.end_effector = panda::point_position(kin, m.end_effector);
    if (s > 0) {
      const double dt = r.t_s - out[s - 1].t_s;
      r.speed_m_s = dt > 0 ? double((r.end_effector - out[s - 1].end_effector).norm()) / dt : 0.0;
    }
  }
  return out;
}

std::string ReplayRecorder::to_json() const {
  const std::vector<ReplaySample> samples = evaluate();
  const panda::CubbyFabricModel& m = *model_;
  JsonWriter j;
  j.begin_object().string("format", "loom-replay").integer("version", 1);
  j.begin_object("run")
      .string("label", info_.label)
      .string("group", info_.group)
      .integer("order", info_.order)
      .string("program", info_.program)
      .string("csv", info_.csv)
      .begin_array("facts");
  for (const auto& [name, value] : info_.facts) j.begin_array().string(name).string(value).end_array();
  j.end_array().end_object();
  j.number("sample_period_s", sample_period_s_, 4);
  j.begin_object("base")
      .number("x", double(m.scene.base.x), position_decimals)
      .number("y", double(m.scene.base.y), position_decimals)
      .number("yaw", double(m.scene.base.yaw), unit_decimals)
      .end_object();

  // The collision model.
  static const char* frame_names[] = {"link0", "link1", "link2", "link3", "link4",
                                      "link5", "link6", "link7", "hand"};
  static_assert(std::size(frame_names) == replay_frames.size());
  j.begin_array("frames");
  for (const char* name : frame_names) j.string(name);
  j.end_array();
  j.begin_array("capsules");
  for (const sim::scene::ArmCapsule& c : sim::scene::panda_capsules())
    j.begin_object()
        .integer("frame", c.link)  // sim/scene's link index: 0..7 = link0..link7, 8 = hand (= replay_frames)
        .vec3("a", c.a, position_decimals)
        .vec3("b", c.b, position_decimals)
        .number("radius", double(c.radius), position_decimals)
        .end_object();
  j.end_array();
  j.begin_array("spheres");
  for (int k = 0; k < panda::cover_point_count; ++k) {
    const panda::PointOnFrame<Scalar>& p = m.collision_points[panda::fitted_point_count + k];
    j.begin_object()
        .integer("frame", frame_slot(p.frame))
        .vec3("center", p.offset_m, position_decimals)
        .number("radius", double(m.collision_radii[panda::fitted_point_count + k]), position_decimals)
        .integer("capsule", m.cover_capsule[k])
        .end_object();
  }
  j.end_array();

  // The scene.
  j.begin_array("walls");
  for (std::size_t i = 0; i < m.scene.walls.size(); ++i) {
    const panda::OrientedBox& w = m.scene.walls[i];
    j.begin_object()
        .vec3("center", w.center, position_decimals)
        .vec3("half_extents", w.half_extents, position_decimals)
        .number("yaw", std::atan2(double(w.sin_yaw), double(w.cos_yaw)), unit_decimals)
        // make_cubby_scene: the table is the last wall.
        .string("kind", i + 1 == m.scene.walls.size() ? "table" : "shelf")
        .end_object();
  }
  j.end_array();
  j.begin_array("cubbies");
  for (const panda::Cubby& c : m.scene.cubbies)
    j.begin_object()
        .string("name", c.name)
        .vec3("target", c.target, position_decimals)
        .vec3("waypoint", c.waypoint, position_decimals)
        .vec3("opening", c.opening_center, position_decimals)
        .boolean("reachable", c.reachable)
        .end_object();
  j.end_array();
  j.begin_array("targets");
  for (const ReplayTarget& t : targets_) {
    j.begin_object().string("name", t.name).vec3("point", t.point, position_decimals);
    if (t.has_waypoint)
      j.vec3("waypoint", t.waypoint, position_decimals);
    else
      j.null("waypoint");
    j.end_object();
  }
  j.end_array();
  j.begin_array("events");
  for (const auto& [t, text] : events_) j.begin_object().number("t", t, 3).string("text", text).end_object();
  j.end_array();

  // The samples, one array per quantity.
  auto series = [&](const char* name, int decimals, auto value) {
    j.begin_array(name);
    for (const ReplaySample& r : samples) j.number(double(value(r)), decimals);
    j.end_array();
  };
  auto rows = [&](const char* name, auto row) {
    j.begin_array(name);
    for (const ReplaySample& r : samples) {
      j.begin_array();
      row(r);
      j.end_array();
    }
    j.end_array();
  };
  j.begin_object("samples").integer("count", static_cast<long long>(samples.size()));
  series("t", 3, [](const ReplaySample& r) { return r.t_s; });
  series("goal", 0, [](const ReplaySample& r) { return r.goal; });
  rows("q", [&](const ReplaySample& r) {
    for (int k = 0; k < panda::dof; ++k) j.number(double(r.q(k)), unit_decimals);
  });
  // Per frame of replay_frames: position x, y, z (m), then the rotation as a
  // unit quaternion x, y, z, w.
  rows("pose", [&](const ReplaySample& r) {
    for (const FramePose& p : r.poses) {
      for (int i = 0; i < 3; ++i) j.number(double(p.position_m(i)), position_decimals);
      for (const Scalar c : {p.rotation.x(), p.rotation.y(), p.rotation.z(), p.rotation.w()})
        j.number(double(c), unit_decimals);
    }
  });
  rows("clearance", [&](const ReplaySample& r) {
    for (const double c : r.clearance) j.number(c, position_decimals);
  });
  series("min_clearance", position_decimals, [](const ReplaySample& r) { return r.min_clearance_m; });
  rows("ee", [&](const ReplaySample& r) {
    for (int i = 0; i < 3; ++i) j.number(double(r.end_effector(i)), position_decimals);
  });
  series("speed", ratio_decimals, [](const ReplaySample& r) { return r.speed_m_s; });
  series("velocity_ratio", ratio_decimals, [](const ReplaySample& r) { return r.ratios.velocity_ratio; });
  series("acceleration_ratio", ratio_decimals,
         [](const ReplaySample& r) { return r.ratios.acceleration_ratio; });
  series("jerk_ratio", ratio_decimals, [](const ReplaySample& r) { return r.ratios.jerk_ratio; });
  j.end_object().end_object();
  j.str() += '\n';
  return std::move(j.str());
}

std::string ReplayRecorder::write(const std::string& path) const {
  std::ofstream f(path, std::ios::binary);
  if (!f) return "cannot write " + path;
  f << to_json();
  f.close();
  if (!f) return "cannot write " + path;
  return "";
}

std::string replay_path_for(const std::string& csv_path) {
  const std::string ext = ".csv";
  if (csv_path.size() >= ext.size() && csv_path.compare(csv_path.size() - ext.size(), ext.size(), ext) == 0)
    return csv_path.substr(0, csv_path.size() - ext.size()) + ".replay.json";
  return csv_path + ".replay.json";
}

}  // namespace loom::sim::replay
