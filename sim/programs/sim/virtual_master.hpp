#pragma once
// loom-sim --virtual: the simulated arm and a built-in scripted master on the
// in-process virtual bus (platform/can VirtualBus), no kernel CAN stack needed.
// The master speaks the protocol of the actuators (CiA 402 or MIT) exactly as a
// real one would on the wire, so the drives can be inspected: a frame trace, the
// feedback the master decodes, EMCYs and watchdog events. Host-only.
#include <csignal>
#include <cstdint>
#include <functional>
#include <string>

#include "loom/sim/arm/simulated_arm.hpp"

namespace loom::sim::program {

struct VirtualRunOptions {
  bool has_target = false;
  dynamics::JointVector target = dynamics::JointVector::Zero();  ///< rad; default: hold the start posture
  double move_time_s = 2.0;     ///< smooth (cubic) step from the start posture to the target
  double silent_at_s = -1;      ///< from this simulated time on the master sends nothing (< 0: never)
  double duration_s = 3.0;      ///< simulated seconds
  double print_every_s = 0.5;   ///< progress line period (simulated); 0: none
  double tolerance_rad = 0.01;  ///< "reached" if the final true error is below this
  bool realtime = false;        ///< pace the loop with the wall clock (default: as fast as possible)
  std::string trace_path;       ///< candump -L style log of every frame ("-": stdout)
  /// When set, the run ends early (cleanly, between two cycles) once *stop_signal != 0.
  const volatile std::sig_atomic_t* stop_signal = nullptr;
};

struct VirtualRunResult {
  int exit_code = 0;  ///< 0 ok, 1 master/bus failure, 4 target not reached
  double final_error_rad = 0;
  double max_tracking_error_rad = 0;
};

/// Run `arm_config` (its bus plan decides CiA 402 or MIT per joint) with the built-in master.
/// The arm runs free (one cycle per loop pass: simulated time, not the wall clock), so
/// a silent master lets time pass and trips the watchdogs.
/// `setup` runs once on the powered arm (fault injection, scene, log; false: abort with
/// exit code 1); `after_cycle` after every cycle (contact reporting).
VirtualRunResult run_virtual(const arm::SimulatedArmConfig& arm_config, const VirtualRunOptions& options,
                             const std::function<bool(arm::SimulatedArm&)>& setup,
                             const std::function<void(arm::SimulatedArm&)>& after_cycle);

}  // namespace loom::sim::program
