#pragma once
// The Panda layer-1 fabric the firmware images run: the paper's
// first layer ("Geometric fabrics", section "Planar Manipulator Experiments",
// and the Panda experiments) on the 7-DoF Panda:
//   - end-effector attraction to a fixed target (forcing term, AttractorTerm<3>
//     on x = p_ee(q) - target),
//   - limit avoidance at all 14 joint limits (JointLimitTerm on the distance to
//     each limit, CoordinateLimitMap),
//   - default configuration (DefaultConfigTerm<7> on q - q_0),
//   - execution energy L_ex = qd'qd / v_d and the paper's speed control,
// integrated by explicit Euler at 1 ms (paper, "Execution and algorithms").
// Shared by the host recorder, the host check and the target images, so all
// run exactly this code. Every parameter is set here, not taken from a
// library default, so the recorded reference only changes when the maths does.
#include <array>
#include <utility>

#include "loom/core/core.hpp"
#include "loom/robots/panda/model.hpp"
#include "loom/robots/panda/task_maps.hpp"

namespace loom::firmware {

inline constexpr int panda_dof = panda::dof;
inline constexpr Scalar control_period_s = Scalar(0.001);  ///< 1 kHz

/// Parameters of the layer-1 fabric (tuned on the host so that the arm reaches
/// the target within about a second without touching a joint limit).
struct PandaLayer1Params {
  Vec<3> target = Vec<3>(Scalar(0.45), Scalar(0.25), Scalar(0.45));  ///< base frame [m]
  Vec<panda_dof> q_default = (Vec<panda_dof>() << Scalar(0), Scalar(-0.3), Scalar(0), Scalar(-2.2), Scalar(0),
                              Scalar(2.0), Scalar(0.8))
                                 .finished();  ///< a comfortable configuration, inside every limit [rad]
  AttractorTerm<3>::Params attractor = [] {
    AttractorTerm<3>::Params p;
    p.m_high = Scalar(2);
    p.m_low = Scalar(0.2);
    p.alpha_m = Scalar(0.75);
    p.k = Scalar(5);
    p.alpha_psi = Scalar(10);
    p.form = PolicyForm::lagrangian;
    p.as_forcing_term = true;
    return p;
  }();
  JointLimitTerm::Params limit = [] {
    JointLimitTerm::Params p;
    p.lambda = Scalar(0.25);
    p.alpha_1 = Scalar(0.4);
    p.alpha_2 = Scalar(0.2);
    p.alpha_3 = Scalar(20);
    p.alpha_4 = Scalar(0);
    p.velocity_gated = true;
    p.form = PolicyForm::geometric;
    return p;
  }();
  DefaultConfigTerm<panda_dof>::Params default_config = [] {
    DefaultConfigTerm<panda_dof>::Params p;
    p.lambda_dc = Scalar(0.5);
    p.k = Scalar(1);
    p.alpha_psi = Scalar(5);
    p.form = PolicyForm::geometric;
    return p;
  }();
  Scalar desired_speed = Scalar(1);  ///< v_d of L_ex = qd'qd / v_d [rad/s]
  SpeedControlParams speed = [] {
    SpeedControlParams p;
    p.damping_low = Scalar(0.5);
    p.damping_high = Scalar(6);
    p.alpha_beta = Scalar(10);
    p.radius_r = Scalar(0.25);
    p.alpha_eta = Scalar(4);
    p.alpha_shift = Scalar(0.5);
    p.boost_gain_k = Scalar(4);
    p.epsilon = Scalar(1e-2);
    p.desired_execution_energy = Scalar(1);
    return p;
  }();
};

namespace detail {
template <std::size_t... J>
auto make_panda_layer1(panda::PandaKinematicsCache& cache, const PandaLayer1Params& p, std::index_sequence<J...>) {
  const JointLimitTerm limit{p.limit};
  using LimitMap = CoordinateLimitMap<panda_dof>;
  return make_fabric<panda_dof>(
      attach(compose_maps(OffsetMap<3>{p.target}, panda::end_effector_position_map(cache)),
             AttractorTerm<3>{p.attractor}),
      attach(OffsetMap<panda_dof>{p.q_default}, DefaultConfigTerm<panda_dof>{p.default_config}),
      attach(IdentityMap<panda_dof>{}, ExecutionEnergy<panda_dof>::for_desired_speed(p.desired_speed)),
      attach(LimitMap::lower(static_cast<int>(J), Scalar(panda::PandaModel::q_min_rad[J])), limit)...,
      attach(LimitMap::upper(static_cast<int>(J), Scalar(panda::PandaModel::q_max_rad[J])), limit)...);
}
}  // namespace detail

/// Model (maps, terms, parameters) and Data (kinematics cache, task states,
/// channels) of the layer-1 fabric in one object; its maps point into its own
/// cache, so it is neither copied nor moved (a static object on the target).
class PandaLayer1 {
 public:
  explicit PandaLayer1(const PandaLayer1Params& params = PandaLayer1Params{})
      : params_(params),
        fabric_(detail::make_panda_layer1(cache_, params_, std::make_index_sequence<panda_dof>{})) {}
  PandaLayer1(const PandaLayer1&) = delete;
  PandaLayer1& operator=(const PandaLayer1&) = delete;

  struct Output {
    Vec<panda_dof> qdd = Vec<panda_dof>::Zero();
    Scalar target_distance = Scalar(0);
    Status status = Status::ok;
  };

  /// One control cycle's fabric evaluation: forward pass, backward pass, root
  /// solve with speed control. qdd = 0 with the error status on bad input.
  Output evaluate(const Vec<panda_dof>& q, const Vec<panda_dof>& qd) {
    Output out;
    out.status = loom::evaluate(fabric_, data_, q, qd);
    out.target_distance = std::get<0>(data_.states).x.norm();
    const RootSolveResult<panda_dof> r =
        solve_with_speed_control(data_.channels, qd, out.target_distance, params_.speed);
    out.qdd = r.qdd;
    out.status = worst(out.status, r.status);
    return out;
  }

  const PandaLayer1Params& params() const { return params_; }

 private:
  using FabricType = decltype(detail::make_panda_layer1(std::declval<panda::PandaKinematicsCache&>(),
                                                        std::declval<const PandaLayer1Params&>(),
                                                        std::make_index_sequence<panda_dof>{}));
  PandaLayer1Params params_;
  panda::PandaKinematicsCache cache_{};
  FabricType fabric_;
  typename FabricType::Data data_{};
};

/// The initial state of the recorded run (arm at rest, away from the target).
inline Vec<panda_dof> initial_configuration() {
  return (Vec<panda_dof>() << Scalar(0.3), Scalar(-0.5), Scalar(-0.2), Scalar(-2.0), Scalar(0.1), Scalar(1.7),
          Scalar(0.5))
      .finished();
}

/// One closed-loop step (evaluate, then explicit Euler over control_period_s).
inline PandaLayer1::Output step(PandaLayer1& fabric, Vec<panda_dof>& q, Vec<panda_dof>& qd) {
  const PandaLayer1::Output out = fabric.evaluate(q, qd);
  q += control_period_s * qd;
  qd += control_period_s * out.qdd;
  return out;
}

/// The recorded reference: per cycle the state fed to the fabric and the host's
/// acceleration, little-endian IEEE-754 doubles (panda_layer1_reference.bin).
struct ReferenceRecord {
  double q[panda_dof];
  double qd[panda_dof];
  double qdd[panda_dof];
};
inline constexpr int reference_cycles = 1000;

}  // namespace loom::firmware
