// The cubby experiments (see cubbies.hpp). Host-only.
//
// Two plants. sim (the default): the controller of loom-panda
// (platform/controller PandaController) brings seven virtual CiA 402
// drives up and runs the fabric as its trajectory generator against sim's
// simulated arm (rigid-body dynamics, the drives' position loops), all on the
// in-process virtual bus in lockstep (lockstep.hpp), exactly reproducible; success is judged on the arm's true
// state. ideal: the motion generator's output is taken as the arm's state,
// which isolates the fabric's paths from tracking.
#include "loom/sim/paper/cubbies.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <memory>
#include <numbers>
#include <random>

#include "loom/platform/controller/lockstep.hpp"
#include "loom/robots/panda/cubby_fabric_params_by_name.hpp"
#include "loom/robots/panda/motion_generator.hpp"
#include "loom/sim/scene/scene.hpp"
#include "loom/sim/arm/simulated_arm.hpp"

namespace loom::sim::paper {

using panda::dof;

const char* to_string(CubbyPlant p) {
  return p == CubbyPlant::sim ? "sim" : "ideal";
}

std::vector<CubbyBase> paper_bases() {
  constexpr double pi = std::numbers::pi;
  return {
      {"nominal", {0, 0, 0}},
      {"rotated-30ccw", {0, 0, Scalar(pi / 6)}},
      {"(-0.1,+0.1,+pi/6)", {Scalar(-0.1), Scalar(0.1), Scalar(pi / 6)}},
      {"(-0.1,+0.1,-pi/6)", {Scalar(-0.1), Scalar(0.1), Scalar(-pi / 6)}},
      {"(-0.1,-0.1,+pi/6)", {Scalar(-0.1), Scalar(-0.1), Scalar(pi / 6)}},
      {"(-0.1,-0.1,-pi/6)", {Scalar(-0.1), Scalar(-0.1), Scalar(-pi / 6)}},
      {"(-0.1,+0.1,0)", {Scalar(-0.1), Scalar(0.1), 0}},
      {"(-0.1,-0.1,0)", {Scalar(-0.1), Scalar(-0.1), 0}},
  };
}

// ---- Independent contact check ----
namespace {

/// A capsule between two points given in the frames of the kinematic chain.
struct CapsuleSpec {
  const char* name;
  panda::Frame frame_a;
  double a[3];
  panda::Frame frame_b;
  double b[3];
  double radius_m;
};

// Radii from the Panda's outer link dimensions (franka_description meshes are
// roughly 0.12-0.13 m across the upper links, 0.10 m at the forearm and wrist,
// 0.2 x 0.06 m for the Franka Hand); a little inside the hull so that the
// check flags real penetrations, not the envelope. Ours.
constexpr CapsuleSpec capsules[] = {
    {"upper-arm", panda::Frame::link2, {0, 0, 0}, panda::Frame::link3, {0, 0, -0.05}, 0.055},
    {"elbow", panda::Frame::link3, {0, 0, 0}, panda::Frame::link4, {0, 0, 0}, 0.05},
    {"forearm", panda::Frame::link4, {0, 0, 0}, panda::Frame::link5, {0, 0, -0.1}, 0.045},
    {"forearm-lower", panda::Frame::link5, {0, 0.06, -0.18}, panda::Frame::link5, {0, 0.08, -0.05}, 0.03},
    {"wrist", panda::Frame::link5, {0, 0, 0}, panda::Frame::link7, {0, 0, 0}, 0.045},
    {"flange", panda::Frame::link7, {0, 0, 0}, panda::Frame::flange, {0, 0, 0}, 0.04},
    {"hand", panda::Frame::hand, {0, -0.08, 0.04}, panda::Frame::hand, {0, 0.08, 0.04}, 0.025},
    {"left-finger", panda::Frame::hand, {0, 0.045, 0.06}, panda::Frame::hand, {0, 0.045, 0.1}, 0.01},
    {"right-finger", panda::Frame::hand, {0, -0.045, 0.06}, panda::Frame::hand, {0, -0.045, 0.1}, 0.01},
};
constexpr int samples_per_capsule = 9;

Vec<3> point_in_base(const panda::PandaKinematicsData<Scalar>& d, panda::Frame f, const double* p) {
  const int i = panda::frame_index(f);
  return d.position_m[i] + d.rotation[i] * Vec<3>(Scalar(p[0]), Scalar(p[1]), Scalar(p[2]));
}

}  // namespace

int capsule_count() {
  return static_cast<int>(std::size(capsules));
}
const char* capsule_name(int i) {
  return capsules[i].name;
}

double capsule_penetration(const panda::CubbyScene& scene, const Vec<dof>& q, int* which) {
  static const panda::PandaModel model{};
  panda::PandaKinematicsData<Scalar> d;
  if (panda::forward_kinematics(model, d, q) != Status::ok) {  // q not finite: no arm to measure
    if (which) *which = -1;
    return std::numeric_limits<double>::infinity();
  }
  double worst = -1e9;
  int worst_i = -1;
  for (int c = 0; c < capsule_count(); ++c) {
    const Vec<3> a = point_in_base(d, capsules[c].frame_a, capsules[c].a);
    const Vec<3> b = point_in_base(d, capsules[c].frame_b, capsules[c].b);
    for (int s = 0; s < samples_per_capsule; ++s) {
      const Scalar u = Scalar(s) / Scalar(samples_per_capsule - 1);
      const double depth = capsules[c].radius_m - double(scene.distance(a + u * (b - a)).distance);
      if (depth > worst) worst = depth, worst_i = c;
    }
  }
  if (which) *which = worst_i;
  return worst;
}

// ---- Runs ----
namespace {

bool inside_limits(const Vec<dof>& q) {
  for (int j = 0; j < dof; ++j)
    if (q(j) < Scalar(panda::PandaModel::q_min_rad[j]) || q(j) > Scalar(panda::PandaModel::q_max_rad[j]))
      return false;
  return true;
}

panda::CubbyGoal goal_of(const panda::CubbyFabricModel& model, int cubby) {
  return panda::CubbyGoal{model.scene.cubbies[cubby].target, cubby};
}

/// Drives `gen` toward `goal` (a point in cubby goal.cubby) for the time limit, measuring as it goes.
PairResult drive(const panda::CubbyFabricModel& model, panda::CubbyMotionGenerator& gen, int from,
                 const panda::CubbyGoal& goal, const CubbyRunOptions& options, double t0, CubbyTrace* trace) {
  constexpr double dt = 1e-3;
  const int to = goal.cubby;
  PairResult r;
  r.from = from;
  r.to = to;
  r.min_clearance_m = 1e9;
  gen.set_goal(goal);
  const long steps = static_cast<long>(options.time_limit_s / dt + 0.5);
  const Scalar reach_joint_speed =
      Scalar(options.reach_joint_speed_rad_s > 0 ? options.reach_joint_speed_rad_s
                                                 : 0.1 * double(model.params.desired_speed_m_s));
  Vec<3> previous_ee = Vec<3>::Zero();
  bool have_previous = false;
  bool fabric_error = false;
  for (long k = 0; k < steps; ++k) {
    if (!is_usable(gen.step(Scalar(dt)))) fabric_error = true;  // the generator braked instead
    const panda::CubbyFabricData& f = gen.fabric();
    const double t = double(k + 1) * dt;
    r.min_clearance_m = std::min(r.min_clearance_m, double(f.min_clearance_m));
    if (have_previous) r.path_length_m += double((f.end_effector.x - previous_ee).norm());
    previous_ee = f.end_effector.x;
    have_previous = true;
    if (!inside_limits(gen.position())) r.limit_violation = true;
    int capsule = -1;
    const double depth = capsule_penetration(model.scene, gen.position(), &capsule);
    if (depth > 0) {
      ++r.contacts;
      r.max_depth_m = std::max(r.max_depth_m, depth);
    }
    const double error = double(gen.goal_error());
    if (r.time_within_tolerance_s < 0 && error < options.reach_tolerance_m) r.time_within_tolerance_s = t;
    if (r.time_to_target_s < 0 && error < options.reach_tolerance_m && gen.velocity().norm() < reach_joint_speed)
      r.time_to_target_s = t;
    if (trace) {
      trace->t.push_back(t0 + t);
      trace->q.push_back(gen.position());
      trace->ee.push_back(f.end_effector.x);
      trace->speed.push_back(double(f.end_effector.xd.norm()));
      trace->goal.push_back(to);
    }
    if (options.advance_when_reached && r.time_to_target_s >= 0) break;
  }
  r.final_error_m = double(gen.goal_error());
  r.reached = r.final_error_m < options.reach_tolerance_m &&
              panda::nearest_cubby(model.scene, gen.fabric().end_effector.x) == to;
  r.success = r.reached && r.contacts == 0 && !r.limit_violation && !fabric_error;
  if (!r.success)
    r.note = !r.reached ? (r.final_error_m < options.reach_tolerance_m ? "ended outside the target cubby"
                                                                       : "not reached in time")
             : r.contacts > 0     ? "contact"
             : r.limit_violation ? "joint limit"
                                 : "fabric error (the generator braked)";
  return r;
}

/// Ideal plant: the trace's positions are the command; its limit ratios from rest at the first.
void add_ideal_command_ratios(CubbyTrace* trace) {
  if (trace == nullptr || trace->q.empty()) return;
  supervisor::TrajectoryMeter<dof> meter(controller::panda_joint_limits(), Scalar(1e-3));
  auto as_array = [](const Vec<dof>& q) {
    std::array<Scalar, dof> a{};
    for (int j = 0; j < dof; ++j) a[std::size_t(j)] = q(j);
    return a;
  };
  meter.rest_at(as_array(trace->q.front()));
  trace->command.clear();
  for (const Vec<dof>& q : trace->q) {
    (void)meter.sample(as_array(q), 0);
    trace->command.push_back(meter.last());
  }
}

panda::MotionLimits limits_of(const CubbyRunOptions& o) {
  panda::MotionLimits m = panda::MotionLimits::panda(Scalar(0.9));
  if (!o.motion_limits) {
    m.velocity.setConstant(Scalar(1e9));
    m.acceleration.setConstant(Scalar(1e9));
    m.jerk.setConstant(Scalar(1e12));
  }
  return m;
}

panda::CubbyFabricModel with_options(const panda::CubbyFabricModel& base, const CubbyRunOptions& o) {
  panda::CubbyFabricModel m = base;
  for (const auto& [name, value] : o.fabric_params) set_fabric_param(m.params, name, value);
  m.params.layers = o.layers;
  if (o.speed_m_s > 0) m.params.desired_speed_m_s = Scalar(o.speed_m_s);
  return m;
}

}  // namespace

const char* fabric_param_names() {
  static const std::string names = [] {
    std::string s;
    for (const panda::CubbyFabricParamField& f : panda::cubby_fabric_param_fields) {
      if (!s.empty()) s += ' ';
      s += f.name;
    }
    return s;
  }();
  return names.c_str();
}

bool set_fabric_param(panda::CubbyFabricParams& params, const std::string& name, double value) {
  Scalar* field = panda::cubby_fabric_param(params, name.c_str());
  if (field == nullptr) return false;
  *field = Scalar(value);
  return true;
}

// ---- Sim plant: the controller against the simulated arm in lockstep ----
namespace {

using SimLockstep = controller::Lockstep<sim::arm::SimulatedArm, sim::arm::SimulatedArmConfig>;

/// The shelf walls of `scene` for the simulator's contact check. The table is
/// left out: Franka's capsules of link0 and link1 reach below the base plane
/// (the robot is mounted on the table), so they would touch it in every
/// configuration; our capsule check (from link 2 on) covers the table.
sim::scene::Scene sim_scene_of(const panda::CubbyScene& scene) {
  sim::scene::Scene out;
  for (std::size_t i = 0; i + 1 < scene.walls.size(); ++i) {  // the last wall is the table
    const panda::OrientedBox& w = scene.walls[i];
    char name[24];
    std::snprintf(name, sizeof name, "wall%zu", i);
    out.boxes.push_back(sim::scene::SceneBox{name, w.center, w.half_extents, std::atan2(w.sin_yaw, w.cos_yaw)});
  }
  return out;
}

Vec<3> end_effector_at(const panda::CubbyFabricModel& model, const Vec<dof>& q) {
  panda::PandaKinematicsData<Scalar> d;
  if (panda::forward_kinematics(model.kinematics, d, q) != Status::ok)
    return Vec<3>::Constant(std::numeric_limits<Scalar>::quiet_NaN());  // q not finite
  return panda::point_position(d, model.end_effector);
}

std::uint64_t seconds_to_ns(double s) {
  return static_cast<std::uint64_t>(s * 1e9 + 0.5);
}

/// One controller run through `targets` (cubby indices) from configuration
/// q0; per target a PairResult measured on the arm's true state.
std::vector<PairResult> run_sim(const panda::CubbyFabricModel& model, const Vec<dof>& q0,
                                const std::vector<panda::CubbyGoal>& goals, const CubbyRunOptions& options,
                                double t0, CubbyTrace* trace) {
  std::vector<int> targets;
  for (const panda::CubbyGoal& g : goals) targets.push_back(g.cubby);
  controller::ControllerOptions co;
  co.reached_distance_m = Scalar(options.reach_tolerance_m);
  co.target_time_limit_ns = seconds_to_ns(options.time_limit_s);
  co.dwell_ns = seconds_to_ns(options.dwell_s);
  sim::arm::SimulatedArmConfig arm;
  arm.buses = controller::panda_default_config();  // loom-panda's plan: two CAN FD buses
  arm.q0 = q0;
  auto h = std::make_unique<SimLockstep>(model, co, arm.buses, arm);
  std::vector<controller::Target> tour(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    tour[i].goal = goals[i];
    std::snprintf(tour[i].name.data(), tour[i].name.size(), "%s", model.scene.cubbies[targets[i]].name);
  }
  std::vector<PairResult> out(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    out[i].from = i == 0 ? -1 : targets[i - 1];
    out[i].to = targets[i];
    out[i].min_clearance_m = 1e9;
  }
  if (!h->controller().set_targets(tour)) {
    for (PairResult& r : out) r.note = "controller refused the tour";
    return out;
  }
  const sim::scene::Scene walls = sim_scene_of(model.scene);
  h->drives().set_scene(walls);
  if (const controller::StartupError refused = h->start(); refused != controller::StartupError::none) {
    for (PairResult& r : out) r.note = std::string("controller refused to start: ") + controller::to_string(refused);
    return out;
  }
  // Bring-up, every target (its time limit and dwell), the stop: a bound, never reached in practice.
  const std::uint64_t max_cycles =
      10'000 + targets.size() * (seconds_to_ns(options.time_limit_s) + co.dwell_ns) / co.period_ns + 10'000;
  int current = -1;
  std::size_t events_before = 0;
  Vec<3> previous_ee = Vec<3>::Zero();
  const sim::scene::ContactMonitor& monitor = *h->drives().contacts();
  const double period_s = double(co.period_ns) * 1e-9;
  // The simulator's contact events since the current target began go to it.
  auto collect_events = [&]() {
    if (current < 0) return;
    for (std::size_t e = events_before; e < monitor.events().size(); ++e) {
      ++out[current].contacts;
      out[current].max_depth_m = std::max(out[current].max_depth_m, double(monitor.events()[e].depth_m));
    }
    events_before = monitor.events().size();
  };
  std::uint64_t fault_ns = 0;
  int fault_target = -1;
  for (std::uint64_t k = 0; k < max_cycles && !h->controller().finished(); ++k) {
    h->step();
    const Vec<dof>& q = h->drives().state().q;
    const int target = h->controller().current_target();
    for (controller::ControllerEvent e; h->controller().poll_event(e);)
      if (e.kind == controller::EventKind::supervisor_stop && fault_target < 0) {
        fault_ns = e.time_ns;
        fault_target = current;
        if (std::getenv("LOOM_CUBBIES_DEBUG")) {
          const panda::CubbyMotionGenerator& g = h->controller().generator();
          std::fprintf(stderr, "fault at %.3f s: limited 0x%x\n  q  ", double(e.time_ns) * 1e-9, g.limited());
          for (int j = 0; j < dof; ++j) std::fprintf(stderr, " %8.4f", double(g.position()(j)));
          std::fprintf(stderr, "\n  qd ");
          for (int j = 0; j < dof; ++j) std::fprintf(stderr, " %8.4f", double(g.velocity()(j)));
          std::fprintf(stderr, "\n  qdd");
          for (int j = 0; j < dof; ++j) std::fprintf(stderr, " %8.3f", double(g.acceleration()(j)));
          std::fprintf(stderr, "\n  arm");
          for (int j = 0; j < dof; ++j) std::fprintf(stderr, " %8.4f", double(q(j)));
          std::fprintf(stderr, "\n");
        }
      }
    // After the last target the controller stops the arm: that still counts to the last.
    if (target >= 0 && target != current) {
      collect_events();
      events_before = monitor.events().size();
      current = target;
      previous_ee = end_effector_at(model, q);
    }
    if (current < 0) continue;  // bring-up
    PairResult& r = out[current];
    const Vec<3> ee = end_effector_at(model, q);
    const double step_m = double((ee - previous_ee).norm());
    r.path_length_m += step_m;
    previous_ee = ee;
    r.min_clearance_m =
        std::min(r.min_clearance_m, double(h->controller().generator().fabric().min_clearance_m));
    if (!inside_limits(q)) r.limit_violation = true;
    const double depth = capsule_penetration(model.scene, q, nullptr);
    if (depth > 0) {
      ++r.contacts;
      r.max_depth_m = std::max(r.max_depth_m, depth);
    }
    if (trace) {
      trace->t.push_back(t0 + double(h->now_ns()) * 1e-9);
      trace->q.push_back(q);
      trace->ee.push_back(ee);
      trace->speed.push_back(step_m / period_s);
      trace->goal.push_back(targets[std::size_t(current)]);
      trace->command.push_back(h->controller().trajectory_meter().last());
    }
  }
  collect_events();
  const controller::ControllerReport& report = h->controller().report();
  const Vec<3> ee = end_effector_at(model, h->drives().state().q);
  for (std::size_t i = 0; i < targets.size(); ++i) {
    PairResult& r = out[i];
    const controller::TargetResult& tr = report.targets[i];
    if (tr.outcome == controller::TargetOutcome::reached) r.time_to_target_s = double(tr.time_s);
    r.supervisor_fault = report.outcome == controller::Outcome::supervisor_fault;
    // Where the arm truly is: at the end of its dwell there (the next target's start), or at the end.
    r.final_error_m = double(tr.final_error_m);
    bool in_cubby = true;
    if (i + 1 == targets.size()) {
      r.final_error_m = double((ee - goals[i].target).norm());
      in_cubby = panda::nearest_cubby(model.scene, ee) == targets[i];
    }
    r.reached = tr.outcome == controller::TargetOutcome::reached &&
                r.final_error_m < options.reach_tolerance_m && in_cubby;
    r.success = r.reached && r.contacts == 0 && !r.limit_violation && !r.supervisor_fault;
    if (!r.success) {
      if (r.supervisor_fault) {
        char why[200];
        std::snprintf(why, sizeof why, "supervisor: %s, joint %d, at %.3f s (target %d of %zu)",
                      supervisor::to_string(report.supervisor_reason), report.supervisor_joint + 1,
                      double(fault_ns) * 1e-9, fault_target + 1, targets.size());
        r.note = why;
      } else if (tr.outcome != controller::TargetOutcome::reached)
        r.note = "not reached in time";
      else if (!r.reached)
        r.note = "controller reached it, the arm is not there";
      else if (r.contacts)
        r.note = "contact";
      else
        r.note = "joint limit";
    }
  }
  return out;
}

}  // namespace

/// A pair is the problem "from cubby A to cubby B": when the arm never got to
/// A, the move that followed did not solve it, whatever it reached. The way to
/// A is part of the run: a contact or a joint-limit violation on it counts to
/// the pair (the simulator's check does not stop watching while the arm gets
/// into its start posture).
PairResult judged_with_start(PairResult r, const PairResult& start) {
  r.start_reached = start.reached;
  r.contacts += start.contacts;
  r.max_depth_m = std::max(r.max_depth_m, start.max_depth_m);
  r.limit_violation = r.limit_violation || start.limit_violation;
  r.min_clearance_m = std::min(r.min_clearance_m, start.min_clearance_m);
  const char* why = !start.reached          ? "start cubby not reached"
                    : start.contacts > 0    ? "contact on the way to the start cubby"
                    : start.limit_violation ? "joint limit on the way to the start cubby"
                                            : nullptr;
  if (why != nullptr) {
    r.success = false;
    r.note = r.note.empty() ? why : std::string(why) + "; " + r.note;
  }
  return r;
}

PairResult run_pair(const panda::CubbyFabricModel& model, int from, int to, const CubbyRunOptions& options,
                    CubbyTrace* trace) {
  return run_between(model, goal_of(model, from), goal_of(model, to), options, trace);
}

PairResult run_between(const panda::CubbyFabricModel& base_model, const panda::CubbyGoal& start,
                       const panda::CubbyGoal& goal, const CubbyRunOptions& options, CubbyTrace* trace) {
  const panda::CubbyFabricModel model = with_options(base_model, options);
  const Vec<dof> q0 = model.default_configurations[panda::select_default_configuration(model, start.target)];
  if (options.plant == CubbyPlant::sim) {
    const std::vector<PairResult> legs = run_sim(model, q0, {start, goal}, options, 0, trace);
    return judged_with_start(legs[1], legs[0]);
  }
  panda::CubbyMotionGenerator gen(model, limits_of(options));
  gen.reset(q0);
  CubbyRunOptions settle = options;
  settle.time_limit_s = options.settle_s;
  const PairResult first = drive(model, gen, -1, start, settle, 0, nullptr);
  const PairResult move = drive(model, gen, start.cubby, goal, options, 0, trace);
  add_ideal_command_ratios(trace);
  return judged_with_start(move, first);
}

std::vector<PairResult> run_tour(const panda::CubbyFabricModel& base_model, const std::vector<int>& cubbies,
                                 const CubbyRunOptions& options, CubbyTrace* trace) {
  std::vector<PairResult> out;
  if (cubbies.empty()) return out;
  const panda::CubbyFabricModel model = with_options(base_model, options);
  const Vec<dof> q0 = model.default_configurations[panda::select_default_configuration(
      model, model.scene.cubbies[cubbies[0]].target)];
  std::vector<panda::CubbyGoal> goals;
  for (int c : cubbies) goals.push_back(goal_of(model, c));
  if (options.plant == CubbyPlant::sim) return run_sim(model, q0, goals, options, 0, trace);
  panda::CubbyMotionGenerator gen(model, limits_of(options));
  gen.reset(q0);
  double t0 = 0;
  int from = -1;
  for (int c : cubbies) {
    out.push_back(drive(model, gen, from, goal_of(model, c), options, t0, trace));
    t0 = trace && !trace->t.empty() ? trace->t.back() : t0 + options.time_limit_s;
    from = c;
  }
  add_ideal_command_ratios(trace);
  return out;
}

namespace {

/// Smallest clearance of Franka's capsules, by their covering spheres (capsule_cover.hpp: a
/// lower bound within 5 mm), at configuration `q`.
double cover_clearance(const panda::CubbyScene& scene, const panda::PandaKinematicsData<Scalar>& d) {
  static const auto spheres = panda::capsule_cover_spheres<Scalar>();
  double worst = 1e9;
  for (const auto& s : spheres)
    worst = std::min(worst, double(scene.distance(panda::point_position(d, s.center)).distance - s.radius_m));
  return worst;
}

}  // namespace

bool hand_can_hold(const panda::CubbyScene& scene, const Vec<3>& point, double clearance_m, Vec<dof>* q_out) {
  // Levenberg-Marquardt on the stacked residual [TCP - point; w (margin - clearance_k)+ per
  // covering sphere; joint-limit excess], from each default configuration with the hand
  // rolled by 0 and +-pi/2 (joint 7): a point counts as holdable when one of these searches
  // ends with the TCP within 1 mm of it, every joint inside its limits and every covering
  // sphere at least clearance_m from every wall. Independent of the fabric: it asks whether
  // the problem has a solution, not whether the fabric finds it.
  static const panda::PandaModel model{};
  static const auto spheres = panda::capsule_cover_spheres<Scalar>();
  constexpr int n_spheres = int(std::tuple_size_v<std::decay_t<decltype(spheres)>>);
  constexpr int rows = 3 + n_spheres + 2 * dof;
  const panda::PointOnFrame<Scalar> tcp{panda::Frame::tcp, Vec<3>::Zero()};
  const double margin = clearance_m + 0.01;  // push a centimetre beyond what is asked
  const double w = 3.0;                      // weight of the clearance rows against the TCP's
  const auto seeds = panda::cubby_default_configurations();
  const Scalar rolls[] = {0, Scalar(std::numbers::pi / 2), Scalar(-std::numbers::pi / 2)};
  panda::PandaKinematicsData<Scalar> d;
  for (const Vec<dof>& seed : seeds) {
    for (const Scalar roll : rolls) {
      Vec<dof> q = seed;
      q(6) += roll;
      double mu = 1e-2;
      for (int it = 0; it < 60; ++it) {
        if (panda::forward_kinematics(model, d, q, Vec<dof>::Zero()) != Status::ok) break;  // diverged
        Eigen::Matrix<Scalar, rows, 1> r = Eigen::Matrix<Scalar, rows, 1>::Zero();
        Eigen::Matrix<Scalar, rows, dof> J = Eigen::Matrix<Scalar, rows, dof>::Zero();
        TaskState<3, dof> st;
        panda::point_state(d, tcp, st);
        r.template head<3>() = st.x - point;
        J.template topRows<3>() = st.J;
        for (int k = 0; k < n_spheres; ++k) {
          panda::point_state(d, spheres[std::size_t(k)].center, st);
          const panda::BoxDistance b = scene.distance(st.x);
          const double excess = margin - double(b.distance - spheres[std::size_t(k)].radius_m);
          if (excess > 0) {
            r(3 + k) = Scalar(w * excess);
            J.row(3 + k) = Scalar(-w) * b.gradient.transpose() * st.J;
          }
        }
        for (int j = 0; j < dof; ++j) {
          const double lo = panda::PandaModel::q_min_rad[j] + 0.05, hi = panda::PandaModel::q_max_rad[j] - 0.05;
          if (q(j) < lo) r(3 + n_spheres + j) = Scalar(lo - q(j)), J(3 + n_spheres + j, j) = -1;
          if (q(j) > hi) r(3 + n_spheres + dof + j) = Scalar(q(j) - hi), J(3 + n_spheres + dof + j, j) = 1;
        }
        const Mat<dof, dof> H = J.transpose() * J + Scalar(mu) * Mat<dof, dof>::Identity();
        const Vec<dof> step = H.ldlt().solve(J.transpose() * r);
        q -= step;
        if (step.norm() < 1e-7) break;
      }
      if (panda::forward_kinematics(model, d, q, Vec<dof>::Zero()) != Status::ok) continue;  // diverged
      const double error = double((panda::point_position(d, tcp) - point).norm());
      if (error < 1e-3 && inside_limits(q) && cover_clearance(scene, d) >= clearance_m) {
        if (q_out) *q_out = q;
        return true;
      }
    }
  }
  return false;
}

namespace {

/// SplitMix64 (Steele, Lea and Flood 2014): decorrelates the seeds of neighbouring problems.
std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Uniform in [0, 1) from the top 53 bits of one draw.
double unit(std::mt19937_64& rng) {
  return double(rng() >> 11) * 0x1.0p-53;
}

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * unit(rng);
}

/// A point uniform in cubby `c`'s 0.3 m box (robot frame), at least `clearance` from every wall of
/// the scene and behind the opening plane by as much (rejection sampling).
Vec<3> point_in_cubby(const panda::CubbyScene& scene, const panda::Cubby& c, double clearance,
                      double hand_clearance, std::mt19937_64& rng, int& rejected) {
  constexpr double half = double(panda::CubbyLayout::cubby_size) / 2;
  const Vec<3> vertical = Vec<3>::UnitZ();
  const Vec<3> lateral = vertical.cross(c.outward).normalized();
  const Vec<3> center = c.opening_center - Scalar(half) * c.outward;
  for (;;) {
    const Vec<3> p = center + Scalar(uniform(rng, -half, half)) * c.outward +
                     Scalar(uniform(rng, -half, half)) * lateral +
                     Scalar(uniform(rng, -half, half)) * vertical;
    const double depth = -double((p - c.opening_center).dot(c.outward));
    if (depth < clearance || double(scene.distance(p).distance) < clearance) continue;
    if (hand_clearance < 0 || hand_can_hold(scene, p, hand_clearance)) return p;
    ++rejected;
  }
}

}  // namespace

CubbyProblem random_cubby_problem(std::uint64_t seed, int index, const RandomCubbyFamily& family) {
  std::mt19937_64 rng(splitmix64(seed ^ splitmix64(std::uint64_t(index))));
  CubbyProblem p;
  p.index = index;
  p.base.x = Scalar(uniform(rng, -family.base_xy_m, family.base_xy_m));
  p.base.y = Scalar(uniform(rng, -family.base_xy_m, family.base_xy_m));
  p.base.yaw = Scalar(uniform(rng, -family.base_yaw_rad, family.base_yaw_rad));
  const panda::CubbyScene scene = panda::make_cubby_scene(p.base);
  const auto n = std::uint64_t(panda::reachable_cubby_count);
  const std::uint64_t a = rng() % n;
  const std::uint64_t b = (a + 1 + rng() % (n - 1)) % n;  // uniform among the other nine
  p.start.cubby = scene.reachable(std::size_t(a));
  p.goal.cubby = scene.reachable(std::size_t(b));
  p.start.target = point_in_cubby(scene, scene.cubbies[p.start.cubby], family.wall_clearance_m,
                                  family.hand_clearance_m, rng, p.points_rejected);
  p.goal.target = point_in_cubby(scene, scene.cubbies[p.goal.cubby], family.wall_clearance_m,
                                 family.hand_clearance_m, rng, p.points_rejected);
  return p;
}

RandomSweepResult run_random(std::uint64_t seed, int first, int n, const CubbyRunOptions& options,
                             const RandomCubbyFamily& family,
                             const std::function<void(const std::string&)>& progress) {
  RandomSweepResult out;
  out.seed = seed;
  out.min_clearance_m = 1e9;
  double time_sum = 0;
  int timed = 0;
  for (int i = first; i < first + n; ++i) {
    const CubbyProblem problem = random_cubby_problem(seed, i, family);
    const panda::CubbyFabricModel model = panda::make_cubby_fabric_model(problem.base);
    const PairResult r = run_between(model, problem.start, problem.goal, options);
    ++out.n;
    out.successes += r.success ? 1 : 0;
    out.contacts += r.contacts > 0 ? 1 : 0;
    out.limit_violations += r.limit_violation ? 1 : 0;
    out.min_clearance_m = std::min(out.min_clearance_m, r.min_clearance_m);
    if (r.time_to_target_s >= 0) {
      time_sum += r.time_to_target_s;
      ++timed;
    }
    if (progress) {
      char line[320];
      std::snprintf(
          line, sizeof line,
          "  [seed %llu #%d] base (%+.3f, %+.3f, %+.1f deg) %-17s -> %-17s %s  error %.4f m  t %.2f s  "
          "clearance %.3f m%s%s",
          static_cast<unsigned long long>(seed), i, double(problem.base.x), double(problem.base.y),
          double(problem.base.yaw) * 180 / std::numbers::pi, model.scene.cubbies[problem.start.cubby].name,
          model.scene.cubbies[problem.goal.cubby].name, r.success ? "ok  " : "FAIL", r.final_error_m,
          r.time_to_target_s, r.min_clearance_m, r.note.empty() ? "" : "  -- ", r.note.c_str());
      progress(line);
    }
    out.problems.push_back(problem);
    out.results.push_back(r);
  }
  out.mean_time_s = timed > 0 ? time_sum / timed : -1;
  return out;
}

SweepSummary run_sweep(const CubbyBase& base, const CubbyRunOptions& options, int max_pairs,
                       const std::function<void(const std::string&)>& progress,
                       const std::function<void(const PairResult&, const CubbyTrace&)>& on_trace) {
  const panda::CubbyFabricModel model = panda::make_cubby_fabric_model(base.pose);
  SweepSummary s;
  s.base = base.name;
  s.plant = to_string(options.plant);
  s.min_clearance_m = 1e9;
  double time_sum = 0, path_sum = 0;
  int timed = 0;
  for (std::size_t a = 0; a < panda::reachable_cubby_count; ++a) {
    for (std::size_t b = 0; b < panda::reachable_cubby_count; ++b) {
      if (a == b) continue;
      if (max_pairs >= 0 && s.n >= max_pairs) break;
      const int from = model.scene.reachable(a), to = model.scene.reachable(b);
      CubbyTrace trace;
      const PairResult r = run_pair(model, from, to, options, on_trace ? &trace : nullptr);
      if (on_trace) on_trace(r, trace);
      ++s.n;
      s.successes += r.success ? 1 : 0;
      s.contacts += r.contacts > 0 ? 1 : 0;
      s.limit_violations += r.limit_violation ? 1 : 0;
      s.min_clearance_m = std::min(s.min_clearance_m, r.min_clearance_m);
      if (r.success) path_sum += r.path_length_m;  // a failed run's path says nothing about the fabric's
      if (r.time_to_target_s >= 0) {
        time_sum += r.time_to_target_s;
        ++timed;
      }
      s.pairs.push_back(r);
      if (progress) {
        char line[256];
        std::snprintf(line, sizeof line,
                      "  [%s %2d] %-17s -> %-17s %s  error %.4f m  t %.2f s  clearance %.3f m%s%s%s",
                      base.name.c_str(), s.n, model.scene.cubbies[from].name, model.scene.cubbies[to].name,
                      r.success ? "ok  " : "FAIL", r.final_error_m, r.time_to_target_s, r.min_clearance_m,
                      r.contacts ? "  CONTACT" : "", r.note.empty() ? "" : "  -- ", r.note.c_str());
        progress(line);
      }
    }
  }
  s.mean_time_s = timed > 0 ? time_sum / timed : -1;
  s.mean_path_length_m = s.successes > 0 ? path_sum / s.successes : 0;
  return s;
}

namespace {

/// Squared distance from p to the segment [a, b].
template <int N>
double segment_distance2(const Vec<N>& p, const Vec<N>& a, const Vec<N>& b) {
  const Vec<N> ab = b - a;
  const double len2 = double(ab.squaredNorm());
  double u = len2 > 0 ? double((p - a).dot(ab)) / len2 : 0;
  u = std::clamp(u, 0.0, 1.0);
  return double((p - a - Scalar(u) * ab).squaredNorm());
}

/// Paper, "Experiment Results" (definition above Table config_path_diff):
/// L = (sum |qd_t| dt)^-1 sum c(q_t, Q) |qd_t| dt, c the minimum distance from
/// q_t to the path Q (here: to Q's polyline).
template <int N>
double arc_length_integral_of(const std::vector<Vec<N>>& a, const std::vector<Vec<N>>& b) {
  if (a.size() < 2 || b.empty()) return 0;
  double weighted = 0, length = 0;
  for (std::size_t i = 1; i < a.size(); ++i) {
    const double ds = double((a[i] - a[i - 1]).norm());  // |qd_t| dt
    if (ds == 0) continue;
    double nearest = double((a[i] - b[0]).squaredNorm());
    for (std::size_t k = 1; k < b.size(); ++k)
      nearest = std::min(nearest, segment_distance2<N>(a[i], b[k - 1], b[k]));
    weighted += std::sqrt(nearest) * ds;
    length += ds;
  }
  return length > 0 ? weighted / length : 0;
}

template <int N>
double polyline_length(const std::vector<Vec<N>>& a) {
  double l = 0;
  for (std::size_t i = 1; i < a.size(); ++i) l += double((a[i] - a[i - 1]).norm());
  return l;
}

}  // namespace

double arc_length_integral(const std::vector<Vec<dof>>& a, const std::vector<Vec<dof>>& b) {
  return arc_length_integral_of<dof>(a, b);
}
double arc_length_integral(const std::vector<Vec<3>>& a, const std::vector<Vec<3>>& b) {
  return arc_length_integral_of<3>(a, b);
}

SpeedsResult run_speeds(const panda::CubbyFabricModel& model, const SpeedsOptions& options,
                        const std::function<void(const std::string&)>& progress) {
  SpeedsResult out;
  std::vector<int> tour;
  for (const std::string& n : options.tour) tour.push_back(model.scene.find(n.c_str()));
  const std::size_t step = static_cast<std::size_t>(std::max(options.subsample, 1));
  for (double v : options.speeds_m_s) {
    CubbyRunOptions run;
    run.plant = options.plant;
    run.speed_m_s = v;
    // Ideal plant: each leg runs until the arm stops at its target (up to twice the limit), so
    // every speed's path ends where the others' do; a leg counts as reached, as in the cubby sweep,
    // when the end effector is within the tolerance by the time limit.
    run.time_limit_s = options.plant == CubbyPlant::ideal ? 2 * options.time_limit_s : options.time_limit_s;
    run.motion_limits = false;  // the fabric's own paths (ideal plant; the sim plant always limits)
    run.advance_when_reached = true;
    run.reach_joint_speed_rad_s = 0;  // stopped relative to the speed: the same point of every run's path
    run.fabric_params = options.fabric_params;
    SpeedRun r;
    r.speed_m_s = v;
    const std::vector<PairResult> legs = run_tour(model, tour, run, &r.trace);
    r.targets = static_cast<int>(legs.size());
    for (const PairResult& l : legs) {
      const bool late = options.plant == CubbyPlant::ideal &&
                        (l.time_within_tolerance_s < 0 || l.time_within_tolerance_s > options.time_limit_s);
      r.reached += l.success && !late ? 1 : 0;
      if (l.success && late && r.note.empty()) r.note = "reached after the time limit";
      if (!l.success && r.note.empty())
        r.note = l.note.empty() ? (l.reached ? "contact or joint limit" : "not reached in time") : l.note;
    }
    r.duration_s = r.trace.t.empty() ? 0 : r.trace.t.back();
    for (std::size_t k = 0; k < r.trace.q.size(); k += step) {
      r.q.push_back(r.trace.q[k]);
      r.ee.push_back(r.trace.ee[k]);
    }
    if (!r.trace.q.empty() && (r.trace.q.size() - 1) % step != 0) {  // keep the end point
      r.q.push_back(r.trace.q.back());
      r.ee.push_back(r.trace.ee.back());
    }
    for (double sp : r.trace.speed) r.peak_ee_speed_m_s = std::max(r.peak_ee_speed_m_s, sp);
    for (std::size_t k = 1; k < r.trace.q.size(); ++k) {
      const double dt = r.trace.t[k] - r.trace.t[k - 1];
      if (!(dt > 0)) continue;  // the joints of two legs meet at one instant
      for (int j = 0; j < dof; ++j)
        r.peak_joint_speed_ratio[j] =
            std::max(r.peak_joint_speed_ratio[j], std::fabs(double(r.trace.q[k](j) - r.trace.q[k - 1](j))) /
                                                      dt / panda::PandaModel::qd_max_rad_s[j]);
    }
    for (std::size_t k = 1; k < r.q.size(); ++k)
      r.peak_joint_speed_rad_s =
          std::max(r.peak_joint_speed_rad_s, double((r.q[k] - r.q[k - 1]).norm()) / (1e-3 * double(step)));
    r.joint_path_rad = polyline_length<dof>(r.q);
    r.ee_path_m = polyline_length<3>(r.ee);
    if (progress) {
      char line[512];
      std::snprintf(line, sizeof line,
                    "  %.2f m/s: %d of %d targets reached without contact, %.2f s, joint path %.2f rad, "
                    "end-effector path %.2f m, peak speed %.2f m/s, %.2f rad/s%s%s",
                    v, r.reached, r.targets, r.duration_s, r.joint_path_rad, r.ee_path_m, r.peak_ee_speed_m_s,
                    r.peak_joint_speed_rad_s, r.note.empty() ? "" : "; first failure: ", r.note.c_str());
      progress(line);
    }
    out.runs.push_back(std::move(r));
  }
  const std::size_t n = out.runs.size();
  out.table.assign(n, std::vector<double>(n, 0.0));
  out.directed = out.table;
  out.ee_table = out.table;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (i != j) out.directed[i][j] = arc_length_integral(out.runs[i].q, out.runs[j].q);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (i != j) {
        out.table[i][j] = 0.5 * (out.directed[i][j] + out.directed[j][i]);
        out.ee_table[i][j] = 0.5 * (arc_length_integral(out.runs[i].ee, out.runs[j].ee) +
                                    arc_length_integral(out.runs[j].ee, out.runs[i].ee));
      }
  return out;
}

}  // namespace loom::sim::paper
