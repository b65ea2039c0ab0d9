// The comparison fabric (see comparison_fabric.hpp for its terms and their source).
#include "loom/robots/panda/comparison_fabric.hpp"

#include "loom/core/maps.hpp"

namespace loom::panda {

namespace {

/// x = p_a - p_b - offset over the root: the difference of two point states.
TaskState<3, dof> relative_position(const TaskState<3, dof>& a, const TaskState<3, dof>& b,
                                    const Vec<3>& offset) {
  TaskState<3, dof> s;
  s.x = a.x - b.x - offset;
  s.xd = a.xd - b.xd;
  s.J = a.J - b.J;
  s.Jdot_qd = a.Jdot_qd - b.Jdot_qd;
  return s;
}

AttractorTerm<3> attractor(const ComparisonFabricParams& p, Scalar weight) {
  AttractorTerm<3> t;
  t.params.m_high = p.attractor_metric_high;
  t.params.m_low = p.attractor_metric_low;
  t.params.alpha_m = p.attractor_metric_width;
  t.params.k = p.attractor_gain * weight;
  t.params.alpha_psi = p.attractor_sharpness;
  t.params.form = PolicyForm::lagrangian;
  t.params.as_forcing_term = true;
  return t;
}

}  // namespace

Status evaluate_comparison_fabric(const ComparisonFabricModel& model, ComparisonFabricData& data,
                                  const ComparisonFabricInput& in) {
  const ComparisonFabricParams& p = model.params;
  data.solve = RootSolveResult<dof>{};
  if (!all_finite(in.g0) || !all_finite(in.g1) || !std::isfinite(in.w0) || !std::isfinite(in.w1)) {
    data.solve.status = Status::non_finite_input;
    return data.solve.status;
  }
  const Status fk = forward_kinematics(model.kinematics, data.kinematics, in.q, in.qd);
  if (fk != Status::ok) {
    data.solve.status = fk;
    return fk;
  }
  point_state(data.kinematics, PointOnFrame<Scalar>{Frame::flange, Vec<3>::Zero()}, data.flange);
  point_state(data.kinematics, PointOnFrame<Scalar>{Frame::link7, Vec<3>::Zero()}, data.link7);
  RootChannels<dof>& ch = data.channels;
  ch.reset();

  // Unforced geometry: the base and the 14 limits.
  IdentityTaskState<dof> root;  // J = I
  root.x = in.q;
  root.xd = in.qd;
  DefaultConfigTerm<dof> base;
  base.params.lambda_dc = p.base_metric;
  base.params.k = Scalar(0);
  // Each accumulate() keeps its status in ch.status (worst wins); the root solve below starts
  // from it and returns it, so the single results are not needed.
  (void)accumulate(ch, root, base);

  JointLimitTerm limit;
  limit.params.lambda = p.limit_metric;
  limit.params.alpha_0 = p.limit_geometry;
  limit.params.alpha_1 = Scalar(0);
  limit.params.alpha_2 = Scalar(0);
  limit.params.velocity_gated = true;
  limit.params.form = PolicyForm::geometric;
  for (int j = 0; j < dof; ++j) {
    for (const auto& map : {CoordinateLimitMap<dof>::lower(j, Scalar(PandaModel::q_min_rad[j])),
                            CoordinateLimitMap<dof>::upper(j, Scalar(PandaModel::q_max_rad[j]))}) {
      CoordinateTaskState<dof> s;
      const Status ms = map.evaluate(in.q, in.qd, s);
      if (is_usable(ms))
        (void)accumulate(ch, s, limit);
      else
        ch.status = worst(ch.status, ms);
    }
  }

  // Forcing: the two attractors.
  data.attractor0 = data.flange;
  data.attractor0.x -= in.g0;
  (void)accumulate(ch, data.attractor0, attractor(p, in.w0));
  data.attractor1 = relative_position(data.flange, data.link7, in.g1);
  (void)accumulate(ch, data.attractor1, attractor(p, in.w1));

  // Execution energy |qd|^2 and the root solve.
  ExecutionEnergy<dof> execution;
  execution.params.scale = p.execution_scale;
  (void)accumulate(ch, root, execution);
  data.solve = solve_with_speed_control(ch, in.qd, data.attractor0.x.norm(), p.speed);
  return data.solve.status;
}

}  // namespace loom::panda
