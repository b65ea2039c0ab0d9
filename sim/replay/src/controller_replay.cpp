#include "loom/sim/replay/controller_replay.hpp"

#include <cstdio>

namespace loom::sim::replay {

ControllerReplay::ControllerReplay(const panda::CubbyFabricModel& model,
                                   std::span<const controller::Target> tour, double sample_period_s)
    : recorder_(model, sample_period_s) {
  for (const controller::Target& t : tour) {
    ReplayTarget r;
    r.name = t.name.data();
    r.point = t.goal.target;
    const int c = t.goal.cubby;
    if (c >= 0 && c < static_cast<int>(model.scene.cubbies.size())) {
      r.has_waypoint = true;
      r.waypoint = model.scene.cubbies[static_cast<std::size_t>(c)].waypoint;
    }
    recorder_.add_target(r);
    names_.push_back(r.name);
  }
}

void ControllerReplay::on_cycle(double t_s, const Vec<panda::dof>& arm_q,
                                const controller::PandaController& c) {
  recorder_.record(t_s, arm_q, c.current_target(), c.trajectory_meter().last());
}

void ControllerReplay::on_event(const controller::ControllerEvent& e) {
  const double t = double(e.time_ns) * 1e-9;
  const std::string name =
      e.target >= 0 && e.target < static_cast<int>(names_.size()) ? names_[std::size_t(e.target)] : "";
  char buf[160];
  switch (e.kind) {
    case controller::EventKind::target_reached:
      std::snprintf(buf, sizeof buf, "reached %s (%.2f s, clearance %.3f m)", name.c_str(), double(e.time_s),
                    double(e.clearance_m));
      break;
    case controller::EventKind::target_missed:
      std::snprintf(buf, sizeof buf, "missed %s (%.3f m off)", name.c_str(), double(e.error_m));
      break;
    case controller::EventKind::supervisor_stop:
      std::snprintf(buf, sizeof buf, "supervisor stop: %s", supervisor::to_string(e.reason));
      break;
    case controller::EventKind::startup_failed:
      std::snprintf(buf, sizeof buf, "start-up failed");
      break;
    case controller::EventKind::stop_requested:
      std::snprintf(buf, sizeof buf, "stop requested");
      break;
    default:
      return;
  }
  recorder_.add_event(t, buf);
}

}  // namespace loom::sim::replay
