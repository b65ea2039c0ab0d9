#pragma once
// The fault campaign's harness: the PandaController and the
// simulated arm (sim/arm) in lockstep on the in-process virtual bus, as
// platform/controller/lockstep.hpp runs them, with what a fault campaign
// needs on top:
//   - a third node on every bus (the "intruder"): hostile frames, a babbling
//     node, impersonated PDOs are sent from it, as from another device;
//   - the controller held in place (std::optional), so it can be killed and
//     started again mid-motion without touching the heap (a process restart);
//   - the simulator can be paused (its drives neither read nor answer);
//   - the safety invariants checked after every cycle (invariants.hpp).
//
// One cycle at t = k * period (the Lockstep order):
//   0. the per-cycle hook (the case's injections, intruder frames);
//   1. controller.cycle(t) unless it is dead;
//   2. every bus runs until idle (at most to t + period);
//   3. the drives handle what arrived and the arm integrates one period (unless paused);
//   4. every bus advances to t + period;
//   5. the invariants are checked on what the controller sent and on the true arm state
//      (InvariantChecker, invariants.hpp).
//
// Host-only: the buses, the arm and the contact monitor are allocated at
// construction; step() allocates nothing.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include "loom/platform/can/virtual_bus.hpp"
#include "loom/platform/controller/controller.hpp"
#include "loom/sim/faults/invariants.hpp"
#include "loom/sim/scene/cubby_world.hpp"
#include "loom/sim/scene/scene.hpp"
#include "loom/sim/arm/simulated_arm.hpp"

namespace loom::sim::faults {

/// Controller, drives, intruder.
using FaultBus = can::VirtualBus<3, 64, 256, 64>;
inline constexpr std::size_t controller_node = 0, drive_node = 1, intruder_node = 2;

struct HarnessConfig {
  controller::ControllerOptions controller{};
  controller::BusConfig buses = controller::panda_default_config();
  sim::arm::SimulatedArmConfig arm{};
  can::VirtualBusConfig virtual_bus{};
  /// The virtual buses carry CAN FD frames even where the plan runs a bus classic: a controller
  /// whose port takes FD frames (SocketCAN with CAN_RAW_FD_FRAMES on an FD interface) under a
  /// classic plan, so that an FD frame on that bus reaches it.
  bool fd_capable_buses = false;
};

/// The default campaign set-up: the controller's bus plan (two CAN FD buses),
/// the arm at the fabric's front posture, target time limit 8 s, dwell 0.1 s.
HarnessConfig default_harness_config(const panda::CubbyFabricModel& model);

/// The cubby walls of the fabric's scene as a simulator scene (for the contact check).
using sim::scene::scene_from_cubbies;

class FaultHarness;

/// Sees the harnesses built while it is installed (observe_harnesses), cycle by
/// cycle: loom-faults --out records a case's run with one. It must not change
/// what it sees.
class HarnessObserver {
 public:
  virtual ~HarnessObserver() = default;
  /// At the end of the harness's construction.
  virtual void on_created(FaultHarness& h) = 0;
  /// At the end of every step() (invariants checked; the time is h.now_ns()).
  virtual void on_step(FaultHarness& h) = 0;
};
/// Installs `observer` for the harnesses constructed from now on (nullptr: none);
/// returns the one installed before.
HarnessObserver* observe_harnesses(HarnessObserver* observer);

class FaultHarness {
 public:
  /// Where in a cycle a hook runs: before the controller's cycle, or after the
  /// drives answered (frames sent then arrive after the drives' own, before the
  /// controller's next cycle).
  enum class HookPoint : std::uint8_t { cycle_start, after_drives };
  /// Called twice every cycle with the cycle index (0 = first step()).
  using Hook = void (*)(FaultHarness& h, HookPoint where, std::uint64_t cycle, void* user);

  FaultHarness(const panda::CubbyFabricModel& model, const HarnessConfig& config,
               std::span<const controller::Target> targets);
  FaultHarness(const FaultHarness&) = delete;
  FaultHarness& operator=(const FaultHarness&) = delete;

  /// Power the drives on and start the controller (t = period / 2 on the buses). Returns
  /// PandaController::start()'s status (a refusal also finishes the controller: see its report).
  controller::StartupError start();
  void step();
  /// Steps until the controller finished (or is dead) or `max_cycles` ran; returns the cycles run.
  std::uint64_t run(std::uint64_t max_cycles);
  /// Steps until the controller's phase is running; false if it finished or `max_cycles` passed.
  bool run_until_running(std::uint64_t max_cycles = 5000);

  void set_hook(Hook hook, void* user) {
    hook_ = hook;
    hook_user_ = user;
  }

  // --- process faults ----------------------------------------------------
  /// The controller process dies: from now on nothing of it is on the bus.
  void kill_controller() { controller_.reset(); }
  /// A new controller process on the same buses: same options and tour, starts at now.
  void restart_controller();
  bool controller_alive() const { return controller_.has_value(); }
  std::uint32_t controller_starts() const { return starts_; }
  /// Pause / resume the simulator (its drives and its time).
  void set_paused(bool paused) { paused_ = paused; }

  controller::PandaController& controller() { return *controller_; }
  sim::arm::SimulatedArm& arm() { return *arm_; }
  FaultBus& bus(std::size_t b) { return *buses_[b]; }
  std::size_t bus_count() const { return bus_count_; }
  can::Bus& intruder(std::size_t b) { return buses_[b]->node(intruder_node); }
  can::Bus& drive_port(std::size_t b) { return buses_[b]->node(drive_node); }
  std::uint64_t now_ns() const { return now_ns_; }
  std::uint64_t cycles() const { return cycles_; }
  std::uint64_t period_ns() const { return config_.controller.period_ns; }
  const HarnessConfig& config() const { return config_; }
  const Invariants& invariants() const { return checker_.invariants(); }
  const panda::CubbyFabricModel& model() const { return *model_; }
  std::span<const controller::Target> targets() const { return {targets_.data(), target_count_}; }
  /// FNV-1a hash of every judged commanded position (bit patterns) and its cycle: two runs
  /// with the same hash transmitted the same trajectory.
  std::uint64_t command_hash() const { return command_hash_; }
  /// Faults the buses injected so far (all buses summed).
  can::FaultCounters injected() const;
  /// Set the same fault configuration on every bus (each bus its own seed: seed + bus index).
  void set_bus_faults(const can::FaultConfig& faults);
  /// The supervisor reasons latched by every controller run so far (bits of supervisor::FaultSet).
  const supervisor::FaultSet& latched_ever() const { return latched_ever_; }

 private:
  void check_invariants();
  void note_controller_end();

  const panda::CubbyFabricModel* model_;
  HarnessConfig config_;
  std::array<controller::Target, controller::max_targets> targets_{};
  std::size_t target_count_ = 0;
  std::size_t bus_count_ = 0;
  std::array<std::unique_ptr<FaultBus>, controller::max_buses> buses_{};
  std::array<can::Bus*, controller::max_buses> controller_ports_{};
  std::array<can::Bus*, controller::max_buses> drive_ports_{};
  std::optional<controller::PandaController> controller_;
  std::unique_ptr<sim::arm::SimulatedArm> arm_;
  sim::scene::Scene scene_;
  Hook hook_ = nullptr;
  void* hook_user_ = nullptr;
  bool paused_ = false;
  std::uint32_t starts_ = 0;
  std::uint64_t now_ns_ = 0, cycles_ = 0;
  supervisor::FaultSet latched_ever_{};
  InvariantChecker::Joints measured_before_{};  ///< the controller's measured position a cycle ago
  /// The invariants over every controller run (restarts begin a new stretch at rest).
  InvariantChecker checker_;
  HarnessObserver* observer_ = nullptr;
  std::uint64_t command_hash_ = 1469598103934665603ull;
};

}  // namespace loom::sim::faults
