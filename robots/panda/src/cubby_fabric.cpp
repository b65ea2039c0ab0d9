// The Panda cubby fabric (see cubby_fabric.hpp for the layers and sources).
#include "loom/robots/panda/cubby_fabric.hpp"

#include <cmath>
#include <numbers>

#include "loom/core/demand.hpp"
#include "loom/core/numeric.hpp"

namespace loom::panda {

std::array<Vec<dof>, default_configuration_count> cubby_default_configurations() {
  // Hand pointing away from the base at about 0.5 m reach and cubby height
  // (TCP near (0.51, 0, 0.47) for the front one, the approach axis 0.47 rad
  // below horizontal); the other four turn joint 1 by +-pi/4 and +-pi/2.
  // Joint 7 at pi/4 keeps the fingers level. Joint 6 at 3.3 rad keeps 0.45 rad
  // from its upper limit (3.7525) for the near cubbies of the perturbed bases
  // (docs/tuning.md, "Default configurations").
  constexpr Scalar base[dof] = {
      0, Scalar(-0.5), 0, Scalar(-2.7), 0, Scalar(3.3), Scalar(std::numbers::pi / 4)};
  constexpr Scalar turn[default_configuration_count] = {
      Scalar(std::numbers::pi / 2), Scalar(std::numbers::pi / 4), 0, Scalar(-std::numbers::pi / 4),
      Scalar(-std::numbers::pi / 2)};
  std::array<Vec<dof>, default_configuration_count> out{};
  for (int c = 0; c < default_configuration_count; ++c) {
    for (int j = 0; j < dof; ++j) out[c](j) = base[j];
    out[c](0) = turn[c];
  }
  return out;
}

CubbyFabricModel make_cubby_fabric_model(const BasePose& base, const CubbyFabricParams& params) {
  CubbyFabricModel m;
  m.scene = make_cubby_scene(base);
  m.params = params;
  m.default_configurations = cubby_default_configurations();
  PandaKinematicsData<Scalar> d;
  // The candidates are finite constants: forward kinematics fails only on NaN/Inf, a bug here.
  for (int c = 0; c < default_configuration_count; ++c) {
    LOOM_DEMAND(forward_kinematics(m.kinematics, d, m.default_configurations[c]) == Status::ok);
    m.default_end_effector[c] = d.position_m[frame_index(Frame::tcp)];
  }
  const auto fitted = collision_sphere_centers<Scalar>();
  for (int k = 0; k < fitted_point_count; ++k) {
    m.collision_points[k] = fitted[k];
    m.collision_radii[k] = Scalar(PandaModel::collision_spheres[k].radius_m);
  }
  const auto cover = capsule_cover_spheres<Scalar>();
  for (int k = 0; k < cover_point_count; ++k) {
    m.collision_points[fitted_point_count + k] = cover[k].center;
    m.collision_radii[fitted_point_count + k] = cover[k].radius_m;
    m.cover_capsule[k] = cover[k].capsule;
  }
  for (int k = 0; k < collision_point_count; ++k) m.collision_cover[k] = k >= fitted_point_count;
  m.collision_clusters = make_sphere_clusters(m.collision_points);
  // Which candidates the scene leaves free (CubbyFabricParams::default_config_min_clearance_m).
  for (int c = 0; c < default_configuration_count; ++c) {
    LOOM_DEMAND(forward_kinematics(m.kinematics, d, m.default_configurations[c]) == Status::ok);
    Scalar clearance = Scalar(1e30);
    for (int k = fitted_point_count; k < collision_point_count; ++k)
      clearance = std::fmin(clearance, m.scene.distance(point_position(d, m.collision_points[k])).distance -
                                           m.collision_radii[k]);
    m.default_clearance_m[c] = clearance;
  }
  return m;
}

int select_default_configuration(const CubbyFabricModel& model, const Vec<3>& target) {
  int best = -1, best_any = 0;
  Scalar best_d = Scalar(1e30), best_any_d = Scalar(1e30);
  for (int c = 0; c < default_configuration_count; ++c) {
    const Scalar d = (model.default_end_effector[c] - target).squaredNorm();
    if (d < best_any_d) {
      best_any_d = d;
      best_any = c;
    }
    if (default_selectable(model, c) && d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best >= 0 ? best : best_any;
}

int nearest_cubby(const CubbyScene& scene, const Vec<3>& x) {
  // Distance to each cubby's interior box (opening .. opening - 0.3 n, 0.3 wide).
  constexpr Scalar half = CubbyLayout::cubby_size / 2;
  int best = -1;
  Scalar best_d = Scalar(1e30);
  for (std::size_t i = 0; i < scene.cubbies.size(); ++i) {
    const Cubby& c = scene.cubbies[i];
    const Vec<3> d = x - (c.opening_center - half * c.outward);
    const Scalar along = std::fmax(std::fabs(d.dot(c.outward)) - half, Scalar(0));
    const Vec<3> lateral = d - d.dot(c.outward) * c.outward;
    // The lateral box is square (0.3 x 0.3): use the larger of the two
    // in-plane components, measured with the vertical axis and its complement.
    const Scalar vertical = std::fmax(std::fabs(lateral.z()) - half, Scalar(0));
    const Scalar horizontal = std::fmax(
        std::sqrt(std::fmax(lateral.squaredNorm() - lateral.z() * lateral.z(), Scalar(0))) - half, Scalar(0));
    const Scalar dist2 = along * along + vertical * vertical + horizontal * horizontal;
    if (dist2 < best_d) {
      best_d = dist2;
      best = static_cast<int>(i);
    }
  }
  return best;
}

namespace {

void count(CubbyFabricData& data, Status s) {
  if (!is_usable(s)) ++data.term_failures;
}

void joint_limits(const CubbyFabricModel& model, CubbyFabricData& data, const Vec<dof>& q,
                  const Vec<dof>& qd) {
  const JointLimitTerm term{model.params.joint_limit};
  constexpr Scalar floor = Scalar(1e-3);  // rad: beyond the limit the barrier saturates instead of vanishing
  for (int j = 0; j < dof; ++j) {
    for (int side = 0; side < 2; ++side) {
      // J = sign e_j': a coordinate state, pulled back onto the diagonal (no dense J'M J).
      CoordinateTaskState<dof> s;
      const Scalar sign = side == 0 ? Scalar(-1) : Scalar(1);  // upper: q_max - q, lower: q - q_min
      const Scalar distance =
          side == 0 ? Scalar(PandaModel::q_max_rad[j]) - q(j) : q(j) - Scalar(PandaModel::q_min_rad[j]);
      s.x(0) = std::fmax(distance, floor);
      s.xd(0) = sign * qd(j);
      s.index = j;
      s.sign = sign;
      count(data, accumulate(data.channels, s, term));
    }
  }
}

}  // namespace

Status evaluate_cubby_fabric(const CubbyFabricModel& model, CubbyFabricData& data, const CubbyGoal& goal,
                             const Vec<dof>& q, const Vec<dof>& qd) {
  const CubbyFabricParams& p = model.params;
  data.solve = RootSolveResult<dof>{};
  data.term_failures = 0;
  if (!all_finite(q) || !all_finite(qd) || !all_finite(goal.target)) {
    data.solve.status = Status::non_finite_input;
    return data.solve.status;
  }
  if (goal.cubby >= static_cast<int>(model.scene.cubbies.size())) {
    data.solve.status = Status::out_of_range;
    return data.solve.status;
  }
  const Status fk = forward_kinematics(model.kinematics, data.kinematics, q, qd);
  if (fk != Status::ok) {
    data.solve.status = fk;
    return fk;
  }
  point_state(data.kinematics, model.end_effector, data.end_effector);
  const TaskState<3, dof>& ee = data.end_effector;
  RootChannels<dof>& ch = data.channels;
  ch.reset();

  // ---- Layer 1: global navigation ----
  // Time scale of the execution speed (CubbyFabricParams::gain_reference_speed_m_s).
  const Scalar c = p.gain_reference_speed_m_s > Scalar(0) ? p.desired_speed_m_s / p.gain_reference_speed_m_s
                                                          : Scalar(1);
  IsotropicTerm<ObjectiveShape> objective;
  objective.shape = p.objective;
  objective.shape.k *= c * c;
  objective.shape.target = goal.target;
  objective.role_ = TermRole::forcing;
  count(data, accumulate(ch, ee, objective));

  IsotropicTerm<StraightLineShape> straight_line;
  straight_line.shape = p.straight_line;
  straight_line.shape.target = goal.target;
  count(data, accumulate(ch, ee, straight_line));

  joint_limits(model, data, q, qd);

  data.default_configuration = select_default_configuration(model, goal.target);
  {
    IdentityTaskState<dof> s;  // J = I
    s.x = q - model.default_configurations[data.default_configuration];
    s.xd = qd;
    count(data, accumulate(ch, s, DefaultConfigTerm<dof>{p.default_config}));
  }

  const ExecutionEnergy<3> execution = ExecutionEnergy<3>::for_desired_speed(p.desired_speed_m_s);
  count(data, accumulate(ch, ee, execution));
  if (p.joint_execution_weight > Scalar(0)) {
    ExecutionEnergy<dof> joint_execution = ExecutionEnergy<dof>::for_desired_speed(p.desired_speed_m_s);
    joint_execution.params.G *= p.joint_execution_weight;
    IdentityTaskState<dof> s;  // J = I
    s.x = q;
    s.xd = qd;
    count(data, accumulate(ch, s, joint_execution));
  }

  // ---- Layer 2: cubby heuristics ----
  data.current_cubby = nearest_cubby(model.scene, ee.x);
  if (p.layers >= 2 && goal.cubby >= 0) {
    const Cubby& target = model.scene.cubbies[goal.cubby];
    IsotropicTerm<ExtractionShape> extraction;
    extraction.shape = p.extraction;
    extraction.shape.current = model.scene.cubbies[data.current_cubby];
    extraction.shape.target = target;
    extraction.extra_speed2 = p.extraction_joint_length_m * p.extraction_joint_length_m * qd.squaredNorm();
    count(data, accumulate(ch, ee, extraction));

    IsotropicTerm<ColumnGatedAttractorShape> target_cubby;
    target_cubby.shape = p.target_cubby;
    target_cubby.shape.column = target;
    target_cubby.shape.point = goal.target;
    count(data, accumulate(ch, ee, target_cubby));

    IsotropicTerm<ColumnGatedAttractorShape> waypoint;
    waypoint.shape = p.waypoint;
    waypoint.shape.column = target;
    waypoint.shape.point = target.waypoint;
    count(data, accumulate(ch, ee, waypoint));
  }

  // ---- Layer 3: collision avoidance (and the clearance report in every layer) ----
  const CircleRepulsionTerm fitted_barrier{p.collision}, cover_barrier{p.cover_collision};
  const auto barrier_of = [&](std::size_t k) -> const CircleRepulsionTerm* {
    if (p.layers < 3) return nullptr;
    if (k < std::size_t(fitted_point_count)) return &fitted_barrier;
    const bool on = p.cover_barrier ||
                    ((p.cover_barrier_capsules >> model.cover_capsule[k - fitted_point_count]) & 1u) != 0;
    return on ? &cover_barrier : nullptr;
  };
  data.barriers.reset();
  const CollisionReport collisions = add_collision_barriers(
      data.kinematics, model.scene.wall_set(), model.collision_points, model.collision_radii,
      model.collision_cover, model.collision_clusters, barrier_of,
      BarrierClamp{p.collision_margin_m, p.collision_floor_m}, data.barriers, &data.collision_cache);
  data.barriers.add_to(ch);
  data.term_failures += collisions.failures;
  data.min_clearance_m = collisions.min_cover_clearance_m;
  data.closest_point = collisions.closest_cover;
  data.min_fitted_clearance_m = collisions.min_fitted_clearance_m;

  // ---- Objective, damping and speed control ----
  SpeedControlParams speed = p.speed;
  speed.desired_execution_energy = p.desired_speed_m_s;  // L_ex = |yd|^2 / v_d equals v_d at speed v_d
  speed.boost_gain_k = c * p.boost_gain_scale * std::fabs(ee.xd.norm() - p.desired_speed_m_s);
  speed.damping_low *= c;
  speed.damping_high *= c;
  speed.epsilon *= c;
  speed.alpha_eta /= c;
  data.solve = solve_with_speed_control(ch, qd, (ee.x - goal.target).norm(), speed);
  return data.solve.status;
}

}  // namespace loom::panda
