#pragma once
// Integrating a fabric over time (host side: the trajectory is a std::vector).
// The acceleration at (q, qd) is one fabric evaluation (forward + backward
// pass) followed by a root solve chosen by the caller; RK4 (paper: 10 ms) or
// Euler (1 ms) from core/integrators.hpp advance the state.
#include <vector>

#include "loom/core/fabric.hpp"
#include "loom/core/integrators.hpp"
#include "loom/core/speed_control.hpp"

namespace loom::sim::paper {

template <int D>
struct Sample {
  double t = 0;
  Vec<D> q = Vec<D>::Zero();
  Vec<D> qd = Vec<D>::Zero();
  Scalar eta = 0, s_beta = 0, alpha_reg = 0;  ///< speed-control internals at this state
};

template <int D>
struct Trajectory {
  std::vector<Sample<D>> samples;
  /// ok, or the first unusable status met (the run stopped there: e.g. a point
  /// reached an obstacle, where the barrier term is outside its domain).
  Status status = Status::ok;
  double stopped_at_s = -1;  ///< time of the failure, -1 if none
};

enum class Integrator { rk4, euler };

/// Runs `duration_s` of qdd = solve(channels, q, qd).qdd from (q0, qd0).
/// `solve(const RootChannels<D>&, const Vec<D>& q, const Vec<D>& qd)` returns a
/// RootSolveResult<D>. Records every step (and the start). Stops early at the
/// first unusable status. Deterministic: fixed order, no threads.
template <typename FabricT, typename Solve>
Trajectory<FabricT::root_dim> simulate(const FabricT& fabric, const Vec<FabricT::root_dim>& q0,
                                       const Vec<FabricT::root_dim>& qd0, double dt, double duration_s,
                                       Integrator integrator, Solve&& solve) {
  constexpr int D = FabricT::root_dim;
  Trajectory<D> out;
  typename FabricT::Data data;
  Vec<D> q = q0, qd = qd0;
  const long steps = static_cast<long>(duration_s / dt + 0.5);
  out.samples.reserve(static_cast<std::size_t>(steps) + 1);
  Status failure = Status::ok;
  RootSolveResult<D> first_stage;
  bool record_stage = true;
  auto accel = [&](const Vec<D>& qs, const Vec<D>& qds) -> Vec<D> {
    // evaluate()'s status is data.channels.status, which the solve returns if it is not usable.
    (void)evaluate(fabric, data, qs, qds);
    const RootSolveResult<D> r = solve(data.channels, qs, qds);
    if (record_stage) {
      first_stage = r;
      record_stage = false;
    }
    if (!is_usable(r.status) && failure == Status::ok) failure = r.status;
    return r.qdd;
  };
  auto record = [&](double t) {
    Sample<D> s;
    s.t = t;
    s.q = q;
    s.qd = qd;
    s.eta = first_stage.eta;
    s.s_beta = first_stage.s_beta;
    s.alpha_reg = first_stage.alpha_reg;
    out.samples.push_back(s);
  };
  // The sample at t carries the solve at (q(t), qd(t)): evaluate once for t = 0.
  record_stage = true;
  accel(q, qd);
  record(0.0);
  for (long i = 1; i <= steps; ++i) {
    const Vec<D> q_prev = q, qd_prev = qd;
    record_stage = true;
    const Status st = integrator == Integrator::rk4 ? rk4_step(q, qd, Scalar(dt), accel)
                                                    : euler_step(q, qd, Scalar(dt), accel);
    if (failure == Status::ok && !is_usable(st)) failure = st;
    if (failure != Status::ok) {
      q = q_prev;
      qd = qd_prev;
      out.status = failure;
      out.stopped_at_s = double(i) * dt;
      break;
    }
    // Internals at the new state, for the record.
    record_stage = true;
    accel(q, qd);
    if (failure != Status::ok) {
      out.status = failure;
      out.stopped_at_s = double(i) * dt;
      record(double(i) * dt);
      break;
    }
    record(double(i) * dt);
  }
  return out;
}

/// Largest distance from any point of `a` to the polyline `b` and vice versa
/// (the symmetric Hausdorff distance of the two paths), in the units of the
/// points. Paths of the same particle at two speeds: 0 when they coincide.
double path_distance(const std::vector<Vec<2>>& a, const std::vector<Vec<2>>& b);

}  // namespace loom::sim::paper
