#pragma once
// loom-paper particles: the paper's appendix "Controlled Particle Experiments".
// 14 particles at rest right of a circular obstacle, attracted to a point on its
// left, 15 s of RK4 (10 ms), with L_ex = qd'qd / v_d and speed control:
//  1. geometric and Lagrangian fabrics x obstacle metric G_b(x) and
//     G_b(x, xd) x v_d in {2, 4}: does every particle reach the target without
//     entering the obstacle, and how far apart are the paths of one particle at
//     the two speeds (path spread)?
//  2. the geometric fabric (gated metric) with speed control at v_d = 2.5
//     against basic damping beta = 4: time to reach 90% of v_d and how well the
//     speed holds until the damping region.
// Host code (std::vector, std::string).
#include <string>
#include <vector>

#include "loom/core/speed_control.hpp"
#include "loom/robots/point2d/particle_fabric.hpp"
#include "loom/sim/paper/simulate.hpp"

namespace loom::sim::paper {

/// Every number the particle experiment uses, in one place.
struct ParticlesConfig {
  point2d::ParticleScene scene{};
  point2d::ParticleFabricParams fabric{};    ///< paper parameters; form/gate/v_d set per run
  double dt_s = 0.01;                        ///< RK4 step (paper: RK4 at 10 ms)
  double duration_s = 15;                    ///< paper: 15 s
  std::vector<double> desired_speeds{2, 4};  ///< v_d of part 1 [m/s]
  double reach_tolerance_m = 0.01;           ///< "reaches the target": final error below this
  /// Speed control (paper subsec. damping_details). Ours: the paper gives no values.
  SpeedControlParams speed_control{.damping_low = Scalar(0.5),
                                   .damping_high = Scalar(6),
                                   .alpha_beta = Scalar(3),
                                   .radius_r = Scalar(1.5),
                                   .alpha_eta = Scalar(10),
                                   .alpha_shift = Scalar(0.5),
                                   .boost_gain_k = Scalar(8),
                                   .epsilon = Scalar(1e-2),
                                   .desired_execution_energy = Scalar(1)};  ///< L_ex,d is set to v_d per run
  double speed_test_v_d = 2.5;                                              ///< part 2, paper value
  double basic_damping_beta = 4;                                            ///< part 2, paper value
  double reach_fraction = 0.9;                                              ///< "time to reach 90% of v_d"
  /// The rise ends where the speed first comes within this fraction of v_d (2 %); the hold
  /// is measured from there, so the band it is judged against (10 %) is not the window's floor.
  double rise_end_band = 0.02;
  double hold_band_limit = 0.10;  ///< "holds +-10 %": the largest |v/v_d - 1| allowed after the rise
  /// The damping region starts where s_beta(|x|) exceeds this (s_beta of eq.
  /// damping_gate with the speed-control parameters above).
  double damping_region_s_beta = 0.05;
};

struct ParticleRun {
  PolicyForm form = PolicyForm::geometric;
  bool velocity_gated = true;
  double desired_speed = 2;
  int particle = 0;
  Trajectory<2> trajectory;
  double final_error_m = 0;    ///< |q(T) - q_d|
  double min_clearance_m = 0;  ///< min over the run of |q - q_o| - r (negative: inside)
  bool reached = false;        ///< final error below the tolerance and finite
  bool entered_obstacle = false;
};

/// Path spread across speeds for one fabric kind and obstacle metric: for
/// each particle the symmetric Hausdorff distance between its paths at the
/// two desired speeds; mean and max over the 14 particles.
struct PathSpread {
  PolicyForm form = PolicyForm::geometric;
  bool velocity_gated = true;
  double mean_m = 0, max_m = 0;
};

/// Speed profile statistics of one strategy over all particles.
struct SpeedProfileStats {
  std::string strategy;  ///< "speed_control" or "basic_damping"
  std::vector<Trajectory<2>> trajectories;
  std::vector<double> t_reach_s;     ///< per particle: first time at reach_fraction of v_d; +inf if never
  std::vector<double> t_rise_end_s;  ///< per particle: first time within rise_end_band of v_d; +inf if never
  std::vector<double> hold_band;     ///< per particle: max |v/v_d - 1| from the rise's end to the damping
                                     ///< region; +inf if the rise never ends
  double worst_t_reach_s = 0;        ///< max over particles
  double worst_t_rise_end_s = 0;     ///< max over particles
  double worst_hold_band = 0;        ///< max over particles
  bool all_reached_target = false;
};

struct ParticlesResult {
  std::vector<ParticleRun> runs;
  std::vector<PathSpread> spreads;
  SpeedProfileStats speed_control, basic_damping;
  /// The expected outcomes (the paper's claims for this experiment), each one checked.
  bool geometric_all_reach = false;            ///< every geometric run < 1 cm, never inside the obstacle
  bool geometric_spread_smaller = false;       ///< for both metrics: mean spread geometric < Lagrangian
  bool speed_control_reaches_in_time = false;  ///< worst t_reach <= 1.5 s
  bool speed_control_holds_band = false;       ///< worst hold band after the rise <= hold_band_limit
  bool all_expected() const {
    return geometric_all_reach && geometric_spread_smaller && speed_control_reaches_in_time &&
           speed_control_holds_band;
  }
};

/// Progress callback: a short line for stderr (may be empty to stay quiet).
using ProgressFn = void (*)(const char* line);

ParticlesResult run_particles(const ParticlesConfig& config, ProgressFn progress = nullptr);

/// The JSON summary (one line): {"experiment":"particles","runs":[...],"speed_control":{...},...}.
std::string particles_json(const ParticlesConfig& config, const ParticlesResult& result);

/// CSV trajectories and gnuplot PNGs into `dir`. \return an error message, empty on success.
std::string write_particles_outputs(const std::string& dir, const ParticlesConfig& config,
                                    const ParticlesResult& result);

}  // namespace loom::sim::paper
