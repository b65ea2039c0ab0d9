#pragma once
// The fabric as a trajectory generator (paper, "Preliminaries": integrate the
// policy forward and let the drives' own position loops follow it). Each call
// of step() evaluates the cubby fabric, integrates it with explicit Euler (the
// paper's 1 ms choice) and keeps the result within the Panda's velocity,
// acceleration and jerk limits, giving the next position and velocity targets
// for the drives (CSP). By default (time_scaling) the fabric runs in its own
// time and is played back slower where the limits require it, which keeps its
// path (step_time_scaled); otherwise its acceleration is clipped to the limits.
#include <cmath>

#include "loom/robots/panda/cubby_fabric.hpp"

namespace loom::panda {

struct MotionLimits {
  Vec<dof> velocity = Vec<dof>::Zero();      ///< rad/s
  Vec<dof> acceleration = Vec<dof>::Zero();  ///< rad/s^2
  Vec<dof> jerk = Vec<dof>::Zero();          ///< rad/s^3
  /// The Panda's limits (Franka docs, control parameters) scaled by `fraction`
  /// so the generated trajectory stays clear of what the supervisor enforces.
  static MotionLimits panda(Scalar fraction) {
    MotionLimits m;
    for (int j = 0; j < dof; ++j) {
      m.velocity(j) = fraction * Scalar(PandaModel::qd_max_rad_s[j]);
      m.acceleration(j) = fraction * Scalar(PandaModel::qdd_max_rad_s2[j]);
      m.jerk(j) = fraction * Scalar(PandaModel::qddd_max_rad_s3[j]);
    }
    return m;
  }
};

/// Why a step's output was limited (bit set), for the summary.
enum LimitFlags : unsigned {
  limited_none = 0,
  limited_jerk = 1u << 0,
  limited_acceleration = 1u << 1,
  limited_velocity = 1u << 2,
  limited_position = 1u << 3,
  limited_velocity_hard = 1u << 4,  ///< the velocity had to be scaled after the limits (rare)
  limited_time_scale = 1u << 5,     ///< time scaling: the fabric's motion played slower than its own time
};

class CubbyMotionGenerator {
 public:
  explicit CubbyMotionGenerator(const CubbyFabricModel& model, Scalar limit_fraction = Scalar(0.9))
      : model_(&model), limits_(MotionLimits::panda(limit_fraction)) {}
  CubbyMotionGenerator(const CubbyFabricModel& model, const MotionLimits& limits)
      : model_(&model), limits_(limits) {}

  /// Start (or resume) from a measured configuration, at rest.
  void reset(const Vec<dof>& q) { reset(q, Vec<dof>::Zero()); }
  /// From a moving state (e.g. resuming from the measured one), at zero acceleration.
  void reset(const Vec<dof>& q, const Vec<dof>& qd) {
    q_ = q;
    qd_ = qd;
    qdd_.setZero();
    p_ = qd;
    sigma_ = Scalar(1);
    have_qdd_tau_ = false;
  }
  void set_goal(const CubbyGoal& goal) { goal_ = goal; }
  const CubbyGoal& goal() const { return goal_; }

  /// One control period: fabric, limits, Euler. On an error status the
  /// generator decelerates within its limits instead of using the fabric.
  Status step(Scalar dt) {
    flags_ = limited_none;
    if (time_scaling) return step_time_scaled(dt);
    const Status s = evaluate_cubby_fabric(*model_, data_, goal_, q_, qd_);
    Vec<dof> wanted = data_.solve.qdd;
    if (!is_usable(s)) wanted = -qd_ / std::fmax(dt, Scalar(1e-3));  // brake; limits below bound it
    // Speed governor: damping along qd once the fastest joint passes
    // governor_start of its limit. A geometric fabric's paths do not depend
    // on speed (paper, "Generalized nonlinear geometries": qdd = pi + alpha qd
    // traces the same paths), so braking along qd keeps the path -- unlike
    // clipping single joints -- and, being part of the acceleration, it goes
    // through the jerk and acceleration limits below like everything else.
    // The same governor keeps every joint able to stop before its position
    // limit: toward a limit at distance d the speed allowed is at most
    // sqrt(2 (a/2) d), braking with half the acceleration limit.
    Scalar ratio = Scalar(0);
    for (int j = 0; j < dof; ++j) {
      const Scalar d = qd_(j) > 0 ? position_max(j) - q_(j) : q_(j) - position_min(j);
      const Scalar stoppable = std::sqrt(std::fmax(d, Scalar(0)) * limits_.acceleration(j));
      ratio = std::fmax(
          ratio, std::fabs(qd_(j)) / std::fmax(std::fmin(limits_.velocity(j), stoppable), Scalar(1e-6)));
    }
    if (ratio > governor_start) {
      // Grows without bound toward the limit (capped at 20x), so that near it
      // the braking outweighs whatever the fabric asks for.
      const Scalar excess = std::fmin((ratio - governor_start) / (Scalar(1) - governor_start), Scalar(1));
      const Scalar gain =
          governor_gain_per_s * std::fmin(excess / std::fmax(Scalar(1) - excess, Scalar(0.05)), Scalar(20));
      wanted -= gain * qd_;
      flags_ |= limited_velocity;
    }
    apply_limits(wanted, dt);
    return s;
  }

  const Vec<dof>& position() const { return q_; }
  const Vec<dof>& velocity() const { return qd_; }
  const Vec<dof>& acceleration() const { return qdd_; }
  const CubbyFabricData& fabric() const { return data_; }
  unsigned limited() const { return flags_; }
  /// Time scaling: the rate dtau/dt at which the fabric's motion is played (1 = its own speed).
  Scalar time_scale() const { return sigma_; }
  /// Distance from the end effector to the goal, m (after the last step's fabric evaluation).
  Scalar goal_error() const { return (data_.end_effector.x - goal_.target).norm(); }

  /// How far a joint moving at v toward a limit, accelerating at a toward it,
  /// travels before it stops when its acceleration ramps at the jerk J down to
  /// -b and then stays there (0 if it never moves toward the limit). Ours:
  /// the constant-jerk segment integrated exactly, then v^2 / (2 b).
  static Scalar stopping_distance(Scalar v, Scalar a, Scalar J, Scalar b) {
    const Scalar t1 = std::fmax((a + b) / J, Scalar(0));
    const Scalar v1 = v + a * t1 - Scalar(0.5) * J * t1 * t1;
    if (v1 > 0) {
      const Scalar x1 = v * t1 + Scalar(0.5) * a * t1 * t1 - J * t1 * t1 * t1 / Scalar(6);
      return std::fmax(x1 + v1 * v1 / (Scalar(2) * b), Scalar(0));
    }
    // The velocity reaches zero during the ramp: at the later root of v + a t - J t^2 / 2.
    const Scalar disc = a * a + Scalar(2) * J * v;
    if (disc < 0) return Scalar(0);  // it never moves toward the limit
    const Scalar t = (a + std::sqrt(disc)) / J;
    if (t <= 0) return Scalar(0);
    return std::fmax(v * t + Scalar(0.5) * a * t * t - J * t * t * t / Scalar(6), Scalar(0));
  }

  /// Fraction of a joint's velocity limit where the speed governor starts, and
  /// its damping gain at the limit [1/s] (ours).
  Scalar governor_start = Scalar(0.7);
  Scalar governor_gain_per_s = Scalar(20);
  /// The generated positions stay this far inside the Panda's position limits,
  /// so the drives' tracking error cannot carry the measured position past them
  /// (the supervisor stops on that); more than 4x the largest gap between a command
  /// and the measured position on the fault campaign's reference run against the
  /// simulated arm (`loom-faults --case bus-clean --json`: tracking_gap_rad; the
  /// campaign test checks the factor) (ours).
  Scalar position_margin_rad = Scalar(0.01);
  /// Time scaling (step_time_scaled) instead of clipping the fabric's acceleration.
  bool time_scaling = true;
  /// Time scaling: the shares of the velocity and acceleration limits the
  /// fabric's own motion may use at the chosen rate, and the lowest rate (ours).
  Scalar velocity_share = Scalar(0.9), acceleration_share = Scalar(0.5), jerk_share = Scalar(0.5);
  Scalar sigma_min = Scalar(0.01);

 private:
  /// Time scaling (time_scaling = true). The fabric is integrated in its own
  /// time tau, state (q, p = dq/dtau), and played back at the rate
  /// sigma = dtau/dt <= 1, so the commanded motion is the fabric's own motion
  /// -- every point of it, at every speed -- only slower where the Panda
  /// cannot follow it in real time:
  ///   qd = sigma p,   qdd = sigma^2 (d^2q/dtau^2) + (dsigma/dt) p.
  /// Clipping the acceleration instead (the other mode) scales the barrier's
  /// push with everything else, and the arm leaves the fabric's path: the
  /// default tour of loom-panda at 0.6 .. 2.5 m/s went through the walls
  /// (capsules up to 60 mm deep, hand and links 5-7), while the same fabric
  /// integrated without limits kept >= 13 mm sphere clearance at every speed.
  /// Each step sigma moves toward the largest value at which the fabric's
  /// velocity and acceleration stay within velocity_share / acceleration_share
  /// of the limits (the rest is room for changing sigma), as far as the
  /// acceleration and jerk limits allow this step (a linear interval of the
  /// next sigma, per joint). Where no sigma fits (a step in the fabric's
  /// acceleration larger than the jerk allows), the limits of apply_limits
  /// act as in the other mode and p is re-synchronised to the commanded
  /// velocity, p = qd / sigma.
  Status step_time_scaled(Scalar dt) {
    const Status s = evaluate_cubby_fabric(*model_, data_, goal_, q_, p_);
    if (!is_usable(s)) {
      apply_limits(-qd_ / std::fmax(dt, Scalar(1e-3)), dt);  // brake in real time; limits bound it
      p_ = qd_ / sigma_;                                     // the fabric resumes from the braked motion
      return s;
    }
    const Vec<dof>& qdd_tau = data_.solve.qdd;
    const Vec<dof> p_next = p_ + (sigma_ * dt) * qdd_tau;
    Scalar target = Scalar(1), lo = sigma_min, hi = Scalar(1);
    for (int j = 0; j < dof; ++j) {
      const Scalar A = limits_.acceleration(j), V = limits_.velocity(j);
      // Speed that can still stop before the position limit it moves toward
      // (braking with half the acceleration limit, as the other mode's governor).
      const Scalar d = p_next(j) > 0 ? position_max(j) - q_(j) : q_(j) - position_min(j);
      const Scalar stoppable = std::sqrt(std::fmax(d, Scalar(0)) * A);
      const Scalar speed = std::fabs(p_next(j)), accel = std::fabs(qdd_tau(j));
      if (speed > Scalar(0)) {
        target = std::fmin(target, velocity_share * std::fmin(V, stoppable) / speed);
        hi = std::fmin(hi, V / speed);
      }
      if (accel > Scalar(0)) target = std::fmin(target, std::sqrt(acceleration_share * A / accel));
      // The jerk of the played motion grows as sigma^3 d^3q/dtau^3 (estimated from the last step).
      const Scalar jerk_tau = std::fabs(qdd_tau(j) - qdd_tau_prev_(j)) / (sigma_ * dt);
      if (have_qdd_tau_ && jerk_tau > Scalar(0))
        target = std::fmin(target, std::cbrt(jerk_share * limits_.jerk(j) / jerk_tau));
      // a_j(sigma') = (sigma' p_next_j - sigma p_j) / dt within the acceleration box and one jerk step.
      const Scalar low = std::fmax(-A, qdd_(j) - limits_.jerk(j) * dt);
      const Scalar high = std::fmin(A, qdd_(j) + limits_.jerk(j) * dt);
      const Scalar now = sigma_ * p_(j);
      if (p_next(j) > Scalar(0)) {
        lo = std::fmax(lo, (now + low * dt) / p_next(j));
        hi = std::fmin(hi, (now + high * dt) / p_next(j));
      } else if (p_next(j) < Scalar(0)) {
        lo = std::fmax(lo, (now + high * dt) / p_next(j));
        hi = std::fmin(hi, (now + low * dt) / p_next(j));
      }
    }
    target = std::fmax(target, sigma_min);
    qdd_tau_prev_ = qdd_tau;
    have_qdd_tau_ = true;
    // No sigma fits: the nearest bound, and apply_limits limits what is left.
    const Scalar sigma_next = std::fmin(std::fmax(target, std::fmin(lo, hi)), std::fmax(lo, hi));
    if (sigma_next < Scalar(1)) flags_ |= limited_time_scale;
    apply_limits((sigma_next * p_next - qd_) / dt, dt);
    // The fabric keeps its own velocity p_next; the rate is the one the
    // commanded velocity actually has along it (= sigma_next unless
    // apply_limits changed the step). What apply_limits left of the step is
    // corrected by the next one, which aims at sigma' p' again. (Re-deriving
    // p = qd / sigma instead inflated p wherever the limits kept the arm
    // faster than sigma_next p_next: the fabric then ran at tens of rad/s.)
    const Scalar pn2 = p_next.squaredNorm();
    const Scalar rate = pn2 > Scalar(0) ? qd_.dot(p_next) / pn2 : sigma_next;
    sigma_ = std::fmin(std::fmax(rate, sigma_min), Scalar(1));
    // Below the lowest rate the fabric would run ahead of the arm without
    // bound. A collision point inside a wall (clearance floored at
    // collision_floor_m) makes the barrier's geometry 1e9 to 1e17 rad/s^2 in
    // both builds; the test that presses joint 6 starts so, in the left
    // candidate posture of base (-0.1, +0.1, 0) (measured with a scratch run of
    // that test, 2026-12-17). In the float build that left p at 1e6 rad/s, the
    // played rate stuck at sigma_min, and p grew to 1e10 while the arm stood
    // still. There the fabric's velocity is cut to what the arm executes along it.
    p_ = rate < sigma_min ? p_next * (std::fmax(rate, Scalar(0)) / sigma_min) : p_next;
    return s;
  }

  /// The limits on a wanted joint acceleration, then Euler: q_, qd_, qdd_
  /// become the commanded state.
  void apply_limits(Vec<dof> wanted, Scalar dt) {
    // Acceleration, then jerk, each by one factor for all joints, so the
    // commanded acceleration keeps the fabric's direction in joint space. In
    // this order both hold: the previous acceleration and the limited target
    // lie in the acceleration box, and the jerk step moves between them.
    Scalar acceleration_scale = Scalar(1);
    for (int j = 0; j < dof; ++j)
      if (std::fabs(wanted(j)) > limits_.acceleration(j))
        acceleration_scale = std::fmin(acceleration_scale, limits_.acceleration(j) / std::fabs(wanted(j)));
    if (acceleration_scale < Scalar(1)) {
      wanted *= acceleration_scale;
      flags_ |= limited_acceleration;
    }
    Vec<dof> change = wanted - qdd_;
    Scalar jerk_scale = Scalar(1);
    for (int j = 0; j < dof; ++j) {
      const Scalar max_change = limits_.jerk(j) * dt;
      if (std::fabs(change(j)) > max_change)
        jerk_scale = std::fmin(jerk_scale, max_change / std::fabs(change(j)));
    }
    if (jerk_scale < Scalar(1)) {
      change *= jerk_scale;
      flags_ |= limited_jerk;
    }
    Vec<dof> a = qdd_ + change;
    Vec<dof> v = qd_ + a * dt;
    // Last resort, if the governor was not enough: bend the acceleration
    // toward the one that would put the velocity back into its box, as far
    // as the jerk and acceleration limits allow (mu = 0 satisfies both). The
    // velocity box here is the generator's (a fraction of the Panda's), so a
    // remaining excess is still inside what the supervisor accepts.
    Scalar scale = Scalar(1);
    for (int j = 0; j < dof; ++j)
      if (std::fabs(v(j)) > limits_.velocity(j))
        scale = std::fmin(scale, limits_.velocity(j) / std::fabs(v(j)));
    if (scale < Scalar(1)) {
      const Vec<dof> toward = (v * scale - qd_) / dt - a;  // a + toward gives the scaled velocity
      Scalar mu = Scalar(1);
      for (int j = 0; j < dof; ++j) {
        if (toward(j) == Scalar(0)) continue;
        const Scalar jerk_room = limits_.jerk(j) * dt;
        const Scalar hi = std::fmin(qdd_(j) + jerk_room, limits_.acceleration(j));
        const Scalar lo = std::fmax(qdd_(j) - jerk_room, -limits_.acceleration(j));
        const Scalar bound = toward(j) > 0 ? (hi - a(j)) / toward(j) : (lo - a(j)) / toward(j);
        mu = std::fmin(mu, std::fmax(bound, Scalar(0)));
      }
      a += mu * toward;
      v = qd_ + a * dt;
      flags_ |= limited_velocity_hard;
    }
    // Hard bounds, joint by joint. A joint already at its acceleration or jerk
    // bound holds mu back for all of them, and the uniform acceleration scale
    // dilutes the governor's braking (the fault campaign and the perturbed-base
    // sweeps saw joint 7 reach 2.61 rad/s against a 2.35 rad/s box, and joint 6
    // run into its position limit, whose clamp below is then a velocity step).
    // Each joint's velocity is kept within its box and within what it can still
    // stop from before its position limit with 80 % of its acceleration (room
    // for the discrete steps and the jerk ramp into the braking); a joint
    // outside that is braked on its own, within its own jerk and acceleration
    // bounds. It leaves the fabric's direction in joint
    // space only here, where the alternative is a stop by the supervisor.
    //
    // The stopping bound is the discrete one: with b = 0.8 a, a velocity v that
    // satisfies (v + b dt)^2 <= 2 b d + (b dt)^2 moves v dt <= d - v^2 / (2 b)
    // this step, so the joint lands short of the limit and can still stop
    // from there. The continuous sqrt(2 b d) allows v dt > d once d < 2 b dt^2
    // (29 urad for joint 6): the step then ran into the position clamp below,
    // whose velocity step (and the acceleration it leaves in qdd_, carried on
    // by the jerk limit) the supervisor stopped on -- every joint-6 stop of the
    // cubby sweeps (joint 6 pressed against its limit by the fabric).
    for (int j = 0; j < dof; ++j) {
      const Scalar d = v(j) > 0 ? position_max(j) - q_(j) : q_(j) - position_min(j);
      const Scalar b = Scalar(0.8) * limits_.acceleration(j);
      const Scalar stop_cap = b * (std::sqrt(dt * dt + Scalar(2) * std::fmax(d, Scalar(0)) / b) - dt);
      const Scalar cap = std::fmin(limits_.velocity(j), stop_cap);
      if (std::fabs(v(j)) <= cap) continue;
      const Scalar jerk_room = limits_.jerk(j) * dt;
      const Scalar hi = std::fmin(qdd_(j) + jerk_room, limits_.acceleration(j));
      const Scalar lo = std::fmax(qdd_(j) - jerk_room, -limits_.acceleration(j));
      const Scalar wanted_a = (std::copysign(cap, v(j)) - qd_(j)) / dt;
      a(j) = std::fmin(std::fmax(wanted_a, lo), hi);
      v(j) = qd_(j) + a(j) * dt;
      flags_ |= limited_velocity_hard;
    }
    // The same bound with the jerk limit: a joint still accelerating toward a
    // limit needs (a + b) / J to turn that into braking, and gains speed
    // meanwhile -- the cubby sweeps saw joint 6 at 5 mrad/s, 4 urad from its
    // limit, accelerating at 8.95 rad/s^2 toward it: the bound above was met,
    // the braking the jerk limit then allowed was not enough, and the clamp
    // below stopped it. So each joint's next state (q + v dt, v, a) must be
    // able to stop short of each limit with the jerk ramp to -b and then -b
    // (stopping_distance); where it cannot, the joint brakes as hard as its
    // jerk and acceleration bounds allow this step, which keeps the next
    // state stoppable (the plan's first step, with more than b available).
    for (int j = 0; j < dof; ++j) {
      const Scalar b = Scalar(0.8) * limits_.acceleration(j);
      const Scalar jerk_room = limits_.jerk(j) * dt;
      for (int side = 0; side < 2; ++side) {
        const Scalar sign = side == 0 ? Scalar(1) : Scalar(-1);  // toward the upper, then the lower limit
        const Scalar q_next = q_(j) + v(j) * dt;
        const Scalar room = side == 0 ? position_max(j) - q_next : q_next - position_min(j);
        const Scalar toward_v = sign * v(j), toward_a = sign * a(j);
        if (toward_v <= 0 && toward_a <= 0) continue;
        if (stopping_distance(toward_v, toward_a, limits_.jerk(j), b) + std::fabs(v(j)) * dt <= room)
          continue;
        a(j) = side == 0 ? std::fmax(qdd_(j) - jerk_room, -limits_.acceleration(j))
                         : std::fmin(qdd_(j) + jerk_room, limits_.acceleration(j));
        v(j) = qd_(j) + a(j) * dt;
        flags_ |= limited_velocity_hard;
      }
    }
    for (int j = 0; j < dof; ++j) {
      Scalar p = q_(j) + v(j) * dt;
      // (A start inside the margin is not snapped out of it: it may only not go further.)
      const Scalar lo = std::fmin(position_min(j), q_(j)), hi = std::fmax(position_max(j), q_(j));
      if (p < lo || p > hi) p = std::fmin(std::fmax(p, lo), hi), v(j) = 0, flags_ |= limited_position;
      q_(j) = p;
    }
    qdd_ = (v - qd_) / dt;  // what was actually commanded
    qd_ = v;
  }

  Scalar position_min(int j) const { return Scalar(PandaModel::q_min_rad[j]) + position_margin_rad; }
  Scalar position_max(int j) const { return Scalar(PandaModel::q_max_rad[j]) - position_margin_rad; }

  const CubbyFabricModel* model_;
  MotionLimits limits_;
  CubbyFabricData data_{};
  CubbyGoal goal_{};
  Vec<dof> q_ = Vec<dof>::Zero(), qd_ = Vec<dof>::Zero(), qdd_ = Vec<dof>::Zero();
  Vec<dof> p_ = Vec<dof>::Zero();             ///< time scaling: dq/dtau, the fabric's own velocity
  Scalar sigma_ = Scalar(1);                  ///< time scaling: dtau/dt
  Vec<dof> qdd_tau_prev_ = Vec<dof>::Zero();  ///< time scaling: the last step's d^2q/dtau^2
  bool have_qdd_tau_ = false;
  unsigned flags_ = limited_none;
};

}  // namespace loom::panda
