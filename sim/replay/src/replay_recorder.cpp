#include "loom/sim/replay/replay_recorder.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "loom/robots/panda/kinematics.hpp"
#include "loom/sim/scene/scene.hpp"

namespace loom::replay {

namespace {

/// Appends JSON text: numbers at a fixed number of decimals (non-finite ones as null).
class JsonText {
 public:
  std::string& str() { return s_; }
  void raw(const char* t) { s_ += t; }
  void number(double x, int decimals) {
    if (!std::isfinite(x)) {
      s_ += "null";
      return;
    }
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
    // "-0.0000" reads as 0.
    const char* p = buf;
    if (buf[0] == '-') {
      bool zero = true;
      for (const char* c = buf + 1; *c; ++c) zero = zero && (*c == '0' || *c == '.');
      if (zero) p = buf + 1;
    }
    s_ += p;
  }
  void integer(long long n) { s_ += std::to_string(n); }
  void string(const std::string& t) {
    s_ += '"';
    for (const char c : t) {
      switch (c) {
        case '"':
          s_ += "\\\"";
          break;
        case '\\':
          s_ += "\\\\";
          break;
        case '\n':
          s_ += "\\n";
          break;
        case '\t':
          s_ += "\\t";
          break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
            s_ += buf;
          } else {
            s_ += c;
          }
      }
    }
    s_ += '"';
  }
  template <typename V>
  void vec3(const V& v, int decimals) {
    s_ += '[';
    for (int i = 0; i < 3; ++i) {
      if (i) s_ += ',';
      number(double(v[i]), decimals);
    }
    s_ += ']';
  }
  void key(const char* k) {
    string(k);
    s_ += ':';
  }

 private:
  std::string s_;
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

void ReplayRecorder::record(double t_s, const Vec<panda::dof>& q, int goal, const CommandRatios& ratios) {
  since_ = std::isnan(ratios.velocity) ? ratios : max_of(since_, ratios);  // NaN: not known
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
    panda::forward_kinematics(m.kinematics, kin, r.q);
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
  JsonText j;
  j.raw("{");
  j.key("format");
  j.string("loom-replay");
  j.raw(",");
  j.key("version");
  j.integer(1);
  j.raw(",");
  j.key("run");
  j.raw("{");
  j.key("label");
  j.string(info_.label);
  j.raw(",");
  j.key("group");
  j.string(info_.group);
  j.raw(",");
  j.key("order");
  j.integer(info_.order);
  j.raw(",");
  j.key("program");
  j.string(info_.program);
  j.raw(",");
  j.key("csv");
  j.string(info_.csv);
  j.raw(",");
  j.key("facts");
  j.raw("[");
  for (std::size_t i = 0; i < info_.facts.size(); ++i) {
    if (i) j.raw(",");
    j.raw("[");
    j.string(info_.facts[i].first);
    j.raw(",");
    j.string(info_.facts[i].second);
    j.raw("]");
  }
  j.raw("]},");
  j.key("sample_period_s");
  j.number(sample_period_s_, 4);
  j.raw(",");
  j.key("base");
  j.raw("{");
  j.key("x");
  j.number(double(m.scene.base.x), position_decimals);
  j.raw(",");
  j.key("y");
  j.number(double(m.scene.base.y), position_decimals);
  j.raw(",");
  j.key("yaw");
  j.number(double(m.scene.base.yaw), unit_decimals);
  j.raw("},");

  // The collision model.
  j.key("frames");
  j.raw("[");
  static const char* frame_names[] = {"link0", "link1", "link2", "link3", "link4",
                                      "link5", "link6", "link7", "hand"};
  for (std::size_t i = 0; i < replay_frames.size(); ++i) {
    if (i) j.raw(",");
    j.string(frame_names[i]);
  }
  j.raw("],");
  j.key("capsules");
  j.raw("[");
  const auto& caps = sim::panda_capsules();
  for (std::size_t i = 0; i < caps.size(); ++i) {
    if (i) j.raw(",");
    j.raw("{");
    j.key("frame");
    j.integer(caps[i].link);  // sim/scene's link index: 0..7 = link0..link7, 8 = hand (= replay_frames)
    j.raw(",");
    j.key("a");
    j.vec3(caps[i].a, position_decimals);
    j.raw(",");
    j.key("b");
    j.vec3(caps[i].b, position_decimals);
    j.raw(",");
    j.key("radius");
    j.number(double(caps[i].radius), position_decimals);
    j.raw("}");
  }
  j.raw("],");
  j.key("spheres");
  j.raw("[");
  for (int k = 0; k < panda::cover_point_count; ++k) {
    const panda::PointOnFrame<Scalar>& p = m.collision_points[panda::fitted_point_count + k];
    if (k) j.raw(",");
    j.raw("{");
    j.key("frame");
    j.integer(frame_slot(p.frame));
    j.raw(",");
    j.key("center");
    j.vec3(p.offset_m, position_decimals);
    j.raw(",");
    j.key("radius");
    j.number(double(m.collision_radii[panda::fitted_point_count + k]), position_decimals);
    j.raw(",");
    j.key("capsule");
    j.integer(m.cover_capsule[k]);
    j.raw("}");
  }
  j.raw("],");

  // The scene.
  j.key("walls");
  j.raw("[");
  for (std::size_t i = 0; i < m.scene.walls.size(); ++i) {
    const panda::OrientedBox& w = m.scene.walls[i];
    if (i) j.raw(",");
    j.raw("{");
    j.key("center");
    j.vec3(w.center, position_decimals);
    j.raw(",");
    j.key("half_extents");
    j.vec3(w.half_extents, position_decimals);
    j.raw(",");
    j.key("yaw");
    j.number(std::atan2(double(w.sin_yaw), double(w.cos_yaw)), unit_decimals);
    j.raw(",");
    j.key("kind");
    j.string(i + 1 == m.scene.walls.size() ? "table" : "shelf");  // make_cubby_scene: the table is last
    j.raw("}");
  }
  j.raw("],");
  j.key("cubbies");
  j.raw("[");
  for (std::size_t i = 0; i < m.scene.cubbies.size(); ++i) {
    const panda::Cubby& c = m.scene.cubbies[i];
    if (i) j.raw(",");
    j.raw("{");
    j.key("name");
    j.string(c.name);
    j.raw(",");
    j.key("target");
    j.vec3(c.target, position_decimals);
    j.raw(",");
    j.key("waypoint");
    j.vec3(c.waypoint, position_decimals);
    j.raw(",");
    j.key("opening");
    j.vec3(c.opening_center, position_decimals);
    j.raw(",");
    j.key("reachable");
    j.raw(c.reachable ? "true" : "false");
    j.raw("}");
  }
  j.raw("],");
  j.key("targets");
  j.raw("[");
  for (std::size_t i = 0; i < targets_.size(); ++i) {
    if (i) j.raw(",");
    j.raw("{");
    j.key("name");
    j.string(targets_[i].name);
    j.raw(",");
    j.key("point");
    j.vec3(targets_[i].point, position_decimals);
    j.raw(",");
    j.key("waypoint");
    if (targets_[i].has_waypoint)
      j.vec3(targets_[i].waypoint, position_decimals);
    else
      j.raw("null");
    j.raw("}");
  }
  j.raw("],");
  j.key("events");
  j.raw("[");
  for (std::size_t i = 0; i < events_.size(); ++i) {
    if (i) j.raw(",");
    j.raw("{");
    j.key("t");
    j.number(events_[i].first, 3);
    j.raw(",");
    j.key("text");
    j.string(events_[i].second);
    j.raw("}");
  }
  j.raw("],");

  // The samples, one array per quantity.
  auto series = [&](const char* name, auto value, int decimals) {
    j.key(name);
    j.raw("[");
    for (std::size_t s = 0; s < samples.size(); ++s) {
      if (s) j.raw(",");
      j.number(double(value(samples[s])), decimals);
    }
    j.raw("]");
  };
  auto rows = [&](const char* name, auto row) {
    j.key(name);
    j.raw("[");
    for (std::size_t s = 0; s < samples.size(); ++s) {
      if (s) j.raw(",");
      j.raw("[");
      row(samples[s]);
      j.raw("]");
    }
    j.raw("]");
  };
  j.key("samples");
  j.raw("{");
  j.key("count");
  j.integer(static_cast<long long>(samples.size()));
  j.raw(",");
  series(
      "t", [](const ReplaySample& r) { return r.t_s; }, 3);
  j.raw(",");
  series(
      "goal", [](const ReplaySample& r) { return r.goal; }, 0);
  j.raw(",");
  rows("q", [&](const ReplaySample& r) {
    for (int k = 0; k < panda::dof; ++k) {
      if (k) j.raw(",");
      j.number(double(r.q(k)), unit_decimals);
    }
  });
  j.raw(",");
  // Per frame of replay_frames: position x, y, z (m), then the rotation as a
  // unit quaternion x, y, z, w.
  rows("pose", [&](const ReplaySample& r) {
    for (std::size_t f = 0; f < replay_frames.size(); ++f) {
      const FramePose& p = r.poses[f];
      const double values[7] = {double(p.position_m(0)), double(p.position_m(1)), double(p.position_m(2)),
                                double(p.rotation.x()),  double(p.rotation.y()),  double(p.rotation.z()),
                                double(p.rotation.w())};
      for (int i = 0; i < 7; ++i) {
        if (f || i) j.raw(",");
        j.number(values[i], i < 3 ? position_decimals : unit_decimals);
      }
    }
  });
  j.raw(",");
  rows("clearance", [&](const ReplaySample& r) {
    for (std::size_t k = 0; k < r.clearance.size(); ++k) {
      if (k) j.raw(",");
      j.number(r.clearance[k], position_decimals);
    }
  });
  j.raw(",");
  series(
      "min_clearance", [](const ReplaySample& r) { return r.min_clearance_m; }, position_decimals);
  j.raw(",");
  rows("ee", [&](const ReplaySample& r) {
    for (int i = 0; i < 3; ++i) {
      if (i) j.raw(",");
      j.number(double(r.end_effector(i)), position_decimals);
    }
  });
  j.raw(",");
  series(
      "speed", [](const ReplaySample& r) { return r.speed_m_s; }, ratio_decimals);
  j.raw(",");
  series(
      "velocity_ratio", [](const ReplaySample& r) { return r.ratios.velocity; }, ratio_decimals);
  j.raw(",");
  series(
      "acceleration_ratio", [](const ReplaySample& r) { return r.ratios.acceleration; }, ratio_decimals);
  j.raw(",");
  series(
      "jerk_ratio", [](const ReplaySample& r) { return r.ratios.jerk; }, ratio_decimals);
  j.raw("}}\n");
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

}  // namespace loom::replay
