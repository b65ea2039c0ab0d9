#include "loom/sim/faults/invariants.hpp"

#include <cmath>

namespace loom::sim::faults {

const char* to_string(Invariant i) {
  switch (i) {
    case Invariant::command_position:
      return "command position";
    case Invariant::command_velocity:
      return "command velocity";
    case Invariant::command_acceleration:
      return "command acceleration";
    case Invariant::command_jerk:
      return "command jerk";
    case Invariant::arm_position:
      return "arm position";
    case Invariant::arm_velocity:
      return "arm velocity";
    case Invariant::contact:
      return "contact";
    case Invariant::finite:
      return "NaN";
  }
  return "?";
}

InvariantSet Invariants::violated(Scalar tolerance) const {
  InvariantSet s;
  // Written so that a NaN worst value counts as a violation too.
  if (!(command_position_margin_rad >= 0)) s.add(Invariant::command_position);
  if (!(command_velocity_ratio <= 1 + tolerance)) s.add(Invariant::command_velocity);
  if (!(command_acceleration_ratio <= 1 + tolerance)) s.add(Invariant::command_acceleration);
  if (!(command_jerk_ratio <= 1 + tolerance)) s.add(Invariant::command_jerk);
  if (!(sim_position_margin_rad >= 0)) s.add(Invariant::arm_position);
  if (!(sim_velocity_ratio <= 1 + tolerance)) s.add(Invariant::arm_velocity);
  if (contacts != 0) s.add(Invariant::contact);
  if (non_finite != 0) s.add(Invariant::finite);
  return s;
}

Scalar Invariants::worst_ratio() const {
  Scalar w = std::fmax(std::fmax(command_velocity_ratio, command_acceleration_ratio),
                       std::fmax(command_jerk_ratio, sim_velocity_ratio));
  if (command_position_margin_rad < 0 || sim_position_margin_rad < 0)
    w = std::fmax(w, Scalar(1) + Scalar(1e-6));
  return w;
}

std::string describe(InvariantSet s) {
  std::string out;
  for (int i = 0; i < invariant_count; ++i) {
    const auto inv = static_cast<Invariant>(i);
    if (!s.has(inv)) continue;
    if (!out.empty()) out += ", ";
    out += to_string(inv);
  }
  return out;
}

void InvariantChecker::observe_arm(const Joints& q, const Joints& qd) {
  for (int j = 0; j < invariant_joints; ++j) {
    if (!std::isfinite(q[j]) || !std::isfinite(qd[j])) {
      bad_this_cycle_ = true;
      continue;
    }
    inv_.sim_position_margin_rad = std::fmin(
        inv_.sim_position_margin_rad, std::fmin(q[j] - limits_.position_min[j], limits_.position_max[j] - q[j]));
    inv_.sim_velocity_ratio = std::fmax(inv_.sim_velocity_ratio, std::fabs(qd[j]) / limits_.velocity_max[j]);
  }
}

void InvariantChecker::observe_contacts(std::uint64_t events, Scalar max_depth_m) {
  inv_.contacts = events;
  inv_.contact_depth_m = max_depth_m;
}

void InvariantChecker::observe_command(bool judged, const Joints& sent, const Joints& measured,
                                       const Joints& origin, std::uint64_t now_ns) {
  if (!judged) {
    judging_ = false;
    return;
  }
  ++inv_.judged_cycles;
  if (!judging_) {
    // Running starts at the measured position, at rest (the supervisor's rule): the first
    // judged command is differenced against it.
    meter_.rest_at(origin);
    judging_ = true;
  } else {
    for (int j = 0; j < invariant_joints; ++j)
      if (std::isfinite(measured[j]) && std::isfinite(previous_sent_[j]))
        inv_.tracking_gap_rad = std::fmax(inv_.tracking_gap_rad, std::fabs(measured[j] - previous_sent_[j]));
  }
  const std::uint64_t non_finite_before = meter_.extremes().non_finite;
  (void)meter_.sample(sent, now_ns);
  const supervisor::TrajectoryExtremes& x = meter_.extremes();
  if (x.non_finite != non_finite_before) bad_this_cycle_ = true;
  inv_.command_position_margin_rad = x.position_margin_rad;
  inv_.command_velocity_ratio = x.velocity_ratio;
  inv_.command_acceleration_ratio = x.acceleration_ratio;
  inv_.command_jerk_ratio = x.jerk_ratio;
  for (int j = 0; j < invariant_joints; ++j)
    if (std::isfinite(sent[j])) previous_sent_[j] = sent[j];
}

void InvariantChecker::end_cycle() {
  if (bad_this_cycle_) ++inv_.non_finite;
  bad_this_cycle_ = false;
}

}  // namespace loom::sim::faults
