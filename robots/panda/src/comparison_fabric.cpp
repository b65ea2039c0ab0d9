// The comparison fabric (see comparison_fabric.hpp for its terms and their source).
#include "loom/robots/panda/comparison_fabric.hpp"

#include <utility>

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

Status evaluate_comparison_fabric_by_parts(const ComparisonFabricModel& model,
                                           ComparisonFabricPartsData& data, const ComparisonFabricInput& in) {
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

namespace {

/// What one attractor adds at the root, from its 3-D state: M += g J'J,
/// f += J'(f_x + g Jdot qd), forcing += J'(g pi) (AttractorTerm::evaluate in
/// forcing form, pulled back as pull_back() does for an isotropic metric).
struct AttractorAtRoot {
  Scalar g = Scalar(0);  ///< metric scale g(x): M_x = g I
  Vec<3> f{};            ///< f_x + g Jdot qd, to pull back with J'
  Vec<3> Mpi{};          ///< g pi, to pull back with J'
};

AttractorAtRoot attractor_at_root(const ComparisonFabricParams& p, Scalar weight, const Vec<3>& x,
                                  const Vec<3>& xd, const Vec<3>& Jdot_qd, Scalar r2, Scalar r) {
  AttractorAtRoot a;
  // g = (m_high - m_low) exp(-(alpha_m |x|)^2) + m_low, grad g = -2 alpha_m^2 (g - m_low) x.
  const Scalar a2 = p.attractor_metric_width * p.attractor_metric_width;
  const Scalar bump = (p.attractor_metric_high - p.attractor_metric_low) * std::exp(-a2 * r2);
  a.g = bump + p.attractor_metric_low;
  const Vec<3> grad_g = (Scalar(-2) * a2 * bump) * x;
  // f_x = (grad g . xd) xd - 1/2 |xd|^2 grad g.
  a.f = grad_g.dot(xd) * xd - Scalar(0.5) * xd.squaredNorm() * grad_g + a.g * Jdot_qd;
  // pi = -k tanh(alpha_psi |x|) x / |x|, k = gain w.
  const Vec<3> pi = -(p.attractor_gain * weight) * tanh_over_r(p.attractor_sharpness, r) * x;
  a.Mpi = a.g * pi;
  return a;
}

/// out += J'v for a 3x7 J.
LOOM_INLINE void add_transposed(Vec<dof>& out, const Mat<3, dof>& J, const Vec<3>& v) {
#pragma GCC unroll 8
  for (int j = 0; j < dof; ++j) out(j) += J(0, j) * v(0) + J(1, j) * v(1) + J(2, j) * v(2);
}

/// Whether every number of the input is finite, in one pass (all_finite's v * 0 test).
LOOM_INLINE bool input_finite(const ComparisonFabricInput& in) {
  Scalar zero = in.w0 * Scalar(0) + in.w1 * Scalar(0);
#pragma GCC unroll 8
  for (int j = 0; j < dof; ++j) zero += in.q(j) * Scalar(0) + in.qd(j) * Scalar(0);
#pragma GCC unroll 4
  for (int i = 0; i < 3; ++i) zero += in.g0(i) * Scalar(0) + in.g1(i) * Scalar(0);
  return zero == Scalar(0);
}

/// Whether every entry of a, b and c is finite (all_finite of the three in one pass).
LOOM_INLINE bool all_three_finite(const Vec<dof>& a, const Vec<dof>& b, const Vec<dof>& c) {
  Scalar zero = Scalar(0);  // v * 0 is 0 for finite v, NaN for NaN and Inf
#pragma GCC unroll 8
  for (int j = 0; j < dof; ++j) zero += a(j) * Scalar(0) + b(j) * Scalar(0) + c(j) * Scalar(0);
  return zero == Scalar(0);
}

}  // namespace

Status evaluate_comparison_fabric(const ComparisonFabricModel& model, ComparisonFabricData& data,
                                  const ComparisonFabricInput& in) {
  const ComparisonFabricParams& p = model.params;
  RootSolveResult<dof>& r = data.solve;
  r = RootSolveResult<dof>{};
  // The pass of forward_kinematics() over the joint frames link1..link7 only:
  // the flange follows below from link 7, the hand and TCP frames are not needed.
  (void)model.kinematics;  // all of the Panda's parameters are compile-time constants
  PandaKinematicsData<Scalar>& k = data.kinematics;
  if (!input_finite(in)) {
    k.status = Status::non_finite_input;
    k.has_velocities = false;
    r.status = Status::non_finite_input;
    return r.status;
  }
  detail::propagate_chain<true>(k, in.q, in.qd, std::make_index_sequence<dof>{});
  k.has_velocities = true;
  k.status = Status::ok;
  constexpr int link7 = frame_index(Frame::link7);

  // The two points: the flange is p_7 + d z_7 (d = flange_d_m), fixed on link 7,
  // so J_0 = J(flange) and J_1 = J(flange) - J(link 7) have the columns
  // z_j x (p_flange - p_j) and z_j x (p_flange - p_7) (zero for j = 7), and
  // x_1 = p_flange - p_7 - g1 moves with link 7's angular velocity alone:
  // xd_1 = w_7 x r, Jdot_1 qd = al_7 x r + w_7 x (w_7 x r), r = p_flange - p_7,
  // while xd_0 = v_7 + xd_1, Jdot_0 qd = a_7 + Jdot_1 qd.
  const Vec<3> offset = Scalar(PandaModel::flange_d_m) * k.rotation[link7].col(2);
  const Vec<3> p_flange = k.position_m[link7] + offset;
  Mat<3, dof> J0, J1;
#pragma GCC unroll 8
  for (int j = 0; j < dof; ++j) {
    const Vec<3> z = k.rotation[j + 1].col(2);
    J0.col(j) = z.cross(p_flange - k.position_m[j + 1]);
    J1.col(j) = z.cross(offset);
  }
  const Vec<3>& w7 = k.angular_velocity_rad_s[link7];
  const Vec<3> xd1 = w7.cross(offset);
  const Vec<3> bias1 = k.angular_bias_rad_s2[link7].cross(offset) + w7.cross(xd1);
  const Vec<3> xd0 = k.linear_velocity_m_s[link7] + xd1;
  const Vec<3> bias0 = k.linear_bias_m_s2[link7] + bias1;
  const Vec<3> x0 = p_flange - in.g0;
  const Vec<3> x1 = offset - in.g1;
  const Scalar r0_2 = x0.squaredNorm(), r1_2 = x1.squaredNorm();
  const Scalar r0 = std::sqrt(r0_2), r1 = std::sqrt(r1_2);
  const AttractorAtRoot a0 = attractor_at_root(p, in.w0, x0, xd0, bias0, r0_2, r0);
  const AttractorAtRoot a1 = attractor_at_root(p, in.w1, x1, xd1, bias1, r1_2, r1);
  data.target_distance = r0;

  // M = base I + g_0 J_0'J_0 + g_1 J_1'J_1 + the limits' diagonal.
  Mat<dof, dof>& M = data.metric;
#pragma GCC unroll 8
  for (int j = 0; j < dof; ++j) {
    const Vec<3> g0J = a0.g * J0.col(j);
    const Vec<3> g1J = a1.g * J1.col(j);
    M(j, j) = p.base_metric + g0J.dot(J0.col(j)) + g1J.dot(J1.col(j));
#pragma GCC unroll 8
    for (int i = j + 1; i < dof; ++i) {
      const Scalar v = g0J.dot(J0.col(i)) + g1J.dot(J1.col(i));
      M(i, j) = v;
      M(j, i) = v;
    }
  }
  Vec<dof>& f = data.curvature;
  Vec<dof>& geometry = data.geometry_Mpi;
  Vec<dof>& forcing = data.forcing_Mpi;
  f.setZero();
  geometry.setZero();
  forcing.setZero();
  add_transposed(f, J0, a0.f);
  add_transposed(f, J1, a1.f);
  add_transposed(forcing, J0, a0.Mpi);
  add_transposed(forcing, J1, a1.Mpi);

  // The 14 limits, x = q - q_min (J = e_j, xd = qd) and x = q_max - q (J = -e_j,
  // xd = -qd): with the gate s(xd) = 1 iff xd < 0, at most one of the two is on,
  // adding M_jj += 0.2 / x, f_j += J (-0.1 xd^2 / x^2), geometry_j += J (0.2 / x) (0.1 xd^2 / x).
  bool in_domain = true;  // every x > 0 (JointLimitTerm: out_of_range on or past a limit)
#pragma GCC unroll 8
  for (int j = 0; j < dof; ++j) {
    const Scalar lower = in.q(j) - Scalar(PandaModel::q_min_rad[j]);
    const Scalar upper = -(in.q(j) - Scalar(PandaModel::q_max_rad[j]));
    in_domain &= (lower > Scalar(0)) & (upper > Scalar(0));
    const Scalar v = in.qd(j);
    if (v == Scalar(0)) continue;
    const Scalar sign = v < Scalar(0) ? Scalar(1) : Scalar(-1);
    const Scalar inv_x = Scalar(1) / (v < Scalar(0) ? lower : upper);
    const Scalar m = p.limit_metric * inv_x;
    const Scalar v2 = v * v;
    M(j, j) += m;
    f(j) += sign * (Scalar(-0.5) * m * inv_x * v2);
    geometry(j) += sign * (m * (v2 * (p.limit_geometry * inv_x)));
  }
  Status status = in_domain ? Status::ok : Status::out_of_range;
  if (in_domain && !all_three_finite(f, geometry, forcing)) status = Status::non_finite_output;
  if (!is_usable(status)) {
    r.status = status;
    return status;
  }

  // The root solve (solve_with_speed_control): pi_0 = M^-1 geometry, pi_psi = M^-1 (geometry + forcing).
  MetricFactorization<dof> factorization;
  status = factorization.compute(M);
  Vec<dof> pi_0, pi_psi;
  status = worst(status, factorization.solve(geometry, pi_0));
  status = worst(status, factorization.solve(Vec<dof>(geometry + forcing), pi_psi));
  if (!is_usable(status)) {
    r.status = status;
    return status;
  }
  // Execution energy L_ex = 1/2 qd'(I / scale) qd, f_ex = 0 (ExecutionEnergy): M_ex qd = qd / scale.
  const Vec<dof>& qd = in.qd;
  const Scalar inverse_scale = Scalar(1) / p.execution_scale;
  const Vec<dof> Mqd_ex = inverse_scale * qd;
  const Scalar qd_M_qd_ex = qd.dot(Mqd_ex);
  const Scalar L_ex = Scalar(0.5) * qd_M_qd_ex;
  const EnergyAtVelocity<dof> execution(Mqd_ex, qd_M_qd_ex, Scalar(0), std::fabs(inverse_scale));
  r.alpha_ex0 = execution.alpha(pi_0, status);
  r.alpha_ex_psi = execution.alpha(pi_psi, status);
  // The fabric energy (M, f): M qd with M symmetric, its size its largest diagonal entry.
  const Vec<dof> Mqd = multiply(M, qd);
  r.alpha_Le = EnergyAtVelocity<dof>(Mqd, qd.dot(Mqd), qd.dot(f), metric_size(M)).alpha(pi_0, status);
  const SpeedControlParams& sp = p.speed;
  r.s_beta = Scalar(0.5) * (std::tanh(-sp.alpha_beta * (r0 - sp.radius_r)) + Scalar(1));
  r.eta = Scalar(0.5) *
          (std::tanh(-sp.alpha_eta * (L_ex - sp.desired_execution_energy) - sp.alpha_shift) + Scalar(1));
  r.alpha_ex_eta = r.eta * r.alpha_ex0 + (Scalar(1) - r.eta) * r.alpha_ex_psi;
  r.beta_reg =
      r.s_beta * sp.damping_high + sp.damping_low + std::fmax(Scalar(0), r.alpha_ex_eta - r.alpha_Le);
  r.alpha_boost = sp.boost_gain_k * r.eta * (Scalar(1) - r.s_beta) / (qd.norm() + sp.epsilon);
  r.alpha_reg = r.alpha_ex_eta - r.beta_reg + r.alpha_boost;
  r.qdd = pi_psi + r.alpha_reg * qd;
  r.status = status;
  loom::detail::finish(r);  // never a non-finite acceleration
  return r.status;
}

}  // namespace loom::panda
