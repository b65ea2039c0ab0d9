#pragma once
// A control cycle as firmware writes it: a Model fixed at start-up, a Data
// that holds every byte the cycle touches, and one free function of both. No
// heap, no OS, no exceptions; every size is a compile-time constant, so the
// linker's map shows all the memory the controller will ever use.
//
// The fabric is robots/point2d's controlled particle (the paper's "Controlled
// Particle Experiments": a point attractor, a circular obstacle, the execution
// energy), used as a trajectory generator: each cycle evaluates it at the
// desired state, solves at the root with speed control and integrates the
// desired state one period (explicit Euler), for a position loop to follow.
#include "loom/core/core.hpp"
#include "loom/robots/point2d/particle_fabric.hpp"

namespace example {

using loom::Scalar;
using loom::Vec;

/// Everything fixed at start-up.
struct Model {
  loom::point2d::ParticleScene scene{};
  loom::point2d::ParticleFabric fabric =
      loom::point2d::make_particle_fabric(loom::point2d::ParticleScene{}, loom::point2d::ParticleFabricParams{});
  loom::SpeedControlParams speed{.radius_r = Scalar(1.5), .desired_execution_energy = Scalar(2)};
  Scalar period_s = Scalar(0.001);
};

/// Everything one cycle reads and writes.
struct Data {
  loom::point2d::ParticleFabric::Data fabric{};
  Vec<2> q_desired = Vec<2>::Zero();   ///< set-point for the position loop [m]
  Vec<2> qd_desired = Vec<2>::Zero();  ///< its velocity [m/s]
  loom::Status status = loom::Status::ok;
};

/// One period: the fabric's acceleration at the desired state, integrated once.
/// On an unusable result the set-point stays where it is (a safe hold).
inline loom::Status control_cycle(const Model& model, Data& data) {
  const Vec<2> target = model.scene.target;
  data.status = loom::euler_step(
      data.q_desired, data.qd_desired, model.period_s, [&](const Vec<2>& q, const Vec<2>& qd) {
        // evaluate()'s status is also the channels' status, which the solve checks first.
        (void)loom::evaluate(model.fabric, data.fabric, q, qd);
        return loom::solve_with_speed_control(data.fabric.channels, qd, (q - target).norm(), model.speed).qdd;
      });
  data.status = loom::worst(data.status, data.fabric.channels.status);
  return data.status;
}

}  // namespace example
