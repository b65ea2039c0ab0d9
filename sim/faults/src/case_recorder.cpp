#include "loom/sim/faults/case_recorder.hpp"

#include <cstdio>

namespace loom::sim::faults {

CaseRecorder::CaseRecorder() : before_(observe_harnesses(this)) {}

CaseRecorder::~CaseRecorder() {
  observe_harnesses(before_);
}

void CaseRecorder::on_created(FaultHarness& h) {
  Run r;
  r.harness = &h;
  r.model = std::make_unique<panda::CubbyFabricModel>(h.model());
  r.recorder = std::make_unique<replay::ReplayRecorder>(*r.model);
  for (const controller::Target& t : h.targets()) {
    replay::ReplayTarget target;
    target.name = t.name.data();
    target.point = t.goal.target;
    if (t.goal.cubby >= 0 && t.goal.cubby < static_cast<int>(r.model->scene.cubbies.size())) {
      target.has_waypoint = true;
      target.waypoint = r.model->scene.cubbies[static_cast<std::size_t>(t.goal.cubby)].waypoint;
    }
    r.recorder->add_target(target);
  }
  runs_.push_back(std::move(r));
}

void CaseRecorder::on_step(FaultHarness& h) {
  if (runs_.empty() || runs_.back().harness != &h) return;  // built before the recorder
  Run& r = runs_.back();
  const double t = double(h.now_ns()) * 1e-9;
  const Vec<panda::dof>& q = h.arm().state().q;
  const bool alive = h.controller_alive();
  const int goal = alive ? h.controller().current_target() : r.goal;
  if (alive != r.alive)
    r.recorder->add_event(t, alive ? "controller restarted" : "controller process killed");
  else if (h.controller_starts() != r.starts && r.starts != 0)
    r.recorder->add_event(t, "controller restarted");
  if (alive && goal != r.goal && goal >= 0 && goal < static_cast<int>(h.targets().size()))
    r.recorder->add_event(t, std::string("goal ") + h.targets()[std::size_t(goal)].name.data());
  r.alive = alive;
  r.starts = h.controller_starts();
  r.goal = goal;
  r.recorder->record(t, q, goal,
                     alive ? h.controller().trajectory_meter().last() : supervisor::TrajectoryRatios{});
  r.t.push_back(t);
  r.q.push_back(q);
}

std::vector<std::string> CaseRecorder::write(const std::string& dir, const CaseResult& result,
                                             std::string& error) const {
  std::vector<std::string> written;
  for (std::size_t i = 0; i < runs_.size(); ++i) {
    const Run& r = runs_[i];
    const std::string stem = dir + "/case_" + result.id + (i == 0 ? "" : "-" + std::to_string(i + 1));
    const std::string csv = stem + ".csv";
    std::FILE* f = std::fopen(csv.c_str(), "w");
    if (f == nullptr) {
      error = "cannot write " + csv;
      return written;
    }
    std::fprintf(f, "t_s,q1,q2,q3,q4,q5,q6,q7\n");
    for (std::size_t k = 0; k < r.t.size(); ++k) {
      std::fprintf(f, "%.6f", r.t[k]);
      for (int j = 0; j < panda::dof; ++j) std::fprintf(f, ",%.9g", double(r.q[k](j)));
      std::fprintf(f, "\n");
    }
    if (std::fclose(f) != 0) {
      error = "cannot write " + csv;
      return written;
    }
    replay::ReplayRunInfo info;
    info.label = result.id + (i == 0 ? "" : " (" + std::to_string(i + 1) + ")");
    info.group = "faults";
    info.order = static_cast<int>(i);
    info.program = "loom-faults --case " + result.id;
    info.csv = csv.substr(csv.find_last_of('/') + 1);
    info.facts = {{"fault", result.fault},
                  {"expected", result.expected},
                  {"outcome", result.outcome},
                  {"injected", result.injected},
                  {"verdict", result.pass() ? "pass" : "FAIL"}};
    if (!result.note.empty()) info.facts.emplace_back("note", result.note);
    replay::ReplayRecorder& rec = *r.recorder;
    rec.set_info(info);
    const std::string json = replay::replay_path_for(csv);
    if (const std::string e = rec.write(json); !e.empty()) {
      error = e;
      return written;
    }
    written.push_back(json);
  }
  return written;
}

}  // namespace loom::sim::faults
