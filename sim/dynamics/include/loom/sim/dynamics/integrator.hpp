#pragma once
// Time integration of a serial chain: q, qd advanced by substeps inside one
// control cycle (for example 10 substeps of 100 us in a 1 ms cycle), the joint
// torque held constant over the cycle (a zero-order hold, as a drive's current
// loop holds its set-point between bus cycles).
//
// Two methods:
//  - semi_implicit_euler (default): qd += h qdd(q, qd); q += h qd_new. Symplectic
//    for the conservative part, so energy error stays bounded instead of
//    growing; one ABA per substep. The same scheme as MuJoCo's mjINT_EULER
//    (without damping), which makes a step-by-step comparison possible.
//  - rk4: classical 4th-order Runge-Kutta, four ABAs per substep, for accuracy
//    checks (also available in MuJoCo as mjINT_RK4).
#include <cstdint>

#include "loom/sim/dynamics/serial_chain.hpp"

namespace loom::sim::dynamics {

enum class IntegrationMethod : std::uint8_t { semi_implicit_euler, rk4 };

constexpr const char* to_string(IntegrationMethod m) {
  return m == IntegrationMethod::rk4 ? "rk4" : "semi-implicit-euler";
}

template <int N>
struct ChainState {
  Vec<N> q = Vec<N>::Zero();
  Vec<N> qd = Vec<N>::Zero();
};

/// Forward dynamics with friction: qdd = M^-1 (tau_motor - tau_friction(qd) - C qd - g).
template <int N>
const Vec<N>& forward_dynamics(const SerialChainModel<N>& model, SerialChainData<N>& data,
                               const JointVec<N>& q, const JointVec<N>& qd, const JointVec<N>& tau_motor) {
  aba(model, data, q, qd, Vec<N>(tau_motor - friction_torque(model, qd)), true);
  return data.qdd;
}

/// One step of length h.
template <int N>
void integrate_step(const SerialChainModel<N>& model, SerialChainData<N>& data, ChainState<N>& state,
                    const JointVec<N>& tau_motor, Scalar h, IntegrationMethod method) {
  if (method == IntegrationMethod::semi_implicit_euler) {
    state.qd += h * forward_dynamics(model, data, state.q, state.qd, tau_motor);
    state.q += h * state.qd;
    return;
  }
  const Vec<N> q0 = state.q, v0 = state.qd;
  const Vec<N> a1 = forward_dynamics(model, data, q0, v0, tau_motor);
  const Vec<N> v1 = v0;
  const Vec<N> v2 = v0 + Scalar(0.5) * h * a1;
  const Vec<N> a2 = forward_dynamics(model, data, Vec<N>(q0 + Scalar(0.5) * h * v1), v2, tau_motor);
  const Vec<N> v3 = v0 + Scalar(0.5) * h * a2;
  const Vec<N> a3 = forward_dynamics(model, data, Vec<N>(q0 + Scalar(0.5) * h * v2), v3, tau_motor);
  const Vec<N> v4 = v0 + h * a3;
  const Vec<N> a4 = forward_dynamics(model, data, Vec<N>(q0 + h * v3), v4, tau_motor);
  state.q = q0 + (h / 6) * (v1 + 2 * v2 + 2 * v3 + v4);
  state.qd = v0 + (h / 6) * (a1 + 2 * a2 + 2 * a3 + a4);
}

/// `substeps` steps of cycle_s / substeps each, torque held constant.
template <int N>
void integrate_cycle(const SerialChainModel<N>& model, SerialChainData<N>& data, ChainState<N>& state,
                     const JointVec<N>& tau_motor, Scalar cycle_s, int substeps, IntegrationMethod method) {
  const Scalar h = cycle_s / Scalar(substeps);
  for (int s = 0; s < substeps; ++s) integrate_step(model, data, state, tau_motor, h, method);
}

}  // namespace loom::sim::dynamics
