#pragma once
// Lockstep harness: a PandaController and a drive-side simulation on the
// in-process virtual bus, virtual time advancing exactly one period per cycle,
// so a whole run is reproducible bit for bit (tests, `loom-paper cubbies`, the
// fault campaign). Host-only in practice: the buses are ~55 KiB each, held inside the harness,
// so host code keeps it in a static or on the free store, not on a small stack. It allocates nothing.
//
// The drive side is a template parameter. It must be constructible from
// (const DriveConfig&, std::span<can::Bus* const> buses) -- one bus endpoint
// per bus of the plan -- and provide
//   void power_on();      // boot every drive (boot-up messages)
//   void step_cycle();    // handle every frame that arrived, reply, advance its time one period
// sim::arm::SimulatedArm (sim/arm) has exactly this shape:
//   Lockstep<sim::arm::SimulatedArm, sim::arm::SimulatedArmConfig> run(model, options, bus_config, arm_config);
//
// One cycle at t = k * period:
//   1. controller.cycle(t): reads what arrived before t, sends the RPDOs computed the cycle
//      before and SYNC, computes the next RPDOs (the bring-up's NMT/SDO frames sent as made);
//   2. every bus runs until idle (at most to t + period): the commands arrive;
//   3. drives.step_cycle(): the drives apply them and answer (TPDOs, SDO, heartbeats);
//   4. every bus advances to t + period: the answers arrive for cycle k + 1.
#include <array>
#include <cstdint>
#include <optional>
#include <span>

#include "loom/platform/can/virtual_bus.hpp"
#include "loom/platform/controller/controller.hpp"

namespace loom::controller {

/// One controller port and one drive-side port per bus.
using LockstepBus = can::VirtualBus<2, 64, 256, 32>;

template <class Drives, class DriveConfig>
class Lockstep {
 public:
  Lockstep(const panda::CubbyFabricModel& model, const ControllerOptions& options,
           const BusConfig& bus_config, const DriveConfig& drive_config,
           const can::VirtualBusConfig& virtual_bus = make_virtual_bus_config())
      : buses_made_(make_buses(bus_config, virtual_bus)),
        controller_(controller_ports(), model, options, bus_config),
        drives_(drive_config, std::span<can::Bus* const>(drive_ports_.data(), bus_config.bus_count)),
        period_ns_(options.period_ns) {}

  /// Power the drives on and start the controller at t = 0. Returns PandaController::start()'s
  /// status: a refused start has finished the controller, and its report says why, so a caller
  /// that runs to the end and reads the report may leave it unread.
  StartupError start() {
    drives_.power_on();
    advance_buses(period_ns_ / 2);
    return controller_.start(now_ns_);
  }

  /// One period (see the header comment).
  void step() {
    controller_.cycle(now_ns_);
    const std::uint64_t end = now_ns_ + period_ns_;
    for (std::size_t b = 0; b < bus_count_; ++b) bus(b).run_until_idle(end);
    drives_.step_cycle();
    advance_buses(end);
    now_ns_ = end;
  }

  /// Steps until the controller finished or `max_cycles` ran; returns the cycles run.
  std::uint64_t run(std::uint64_t max_cycles) {
    std::uint64_t n = 0;
    while (n < max_cycles && !controller_.finished()) {
      step();
      ++n;
    }
    return n;
  }

  PandaController& controller() { return controller_; }
  Drives& drives() { return drives_; }
  LockstepBus& bus(std::size_t b) { return *buses_[b]; }
  std::size_t bus_count() const { return bus_count_; }
  std::uint64_t now_ns() const { return now_ns_; }

  /// The bus model used by default: timed frames with exact bit stuffing, CAN FD at 1/5 Mbit/s.
  static can::VirtualBusConfig make_virtual_bus_config() { return can::VirtualBusConfig{}; }

 private:
  /// Constructs the plan's buses in place (in buses_, before the controller takes their ports).
  std::size_t make_buses(const BusConfig& cfg, const can::VirtualBusConfig& vb) {
    bus_count_ = cfg.bus_count < max_buses ? cfg.bus_count : max_buses;
    for (std::size_t b = 0; b < bus_count_; ++b) {
      can::VirtualBusConfig c = vb;
      c.rates.nominal_bps = cfg.buses[b].bitrate;
      c.rates.data_bps = cfg.buses[b].fd ? cfg.buses[b].data_bitrate : cfg.buses[b].bitrate;
      c.fd = cfg.buses[b].fd;
      buses_[b].emplace(c);
      controller_ports_[b] = &buses_[b]->node(0);
      drive_ports_[b] = &buses_[b]->node(1);
    }
    return bus_count_;
  }
  std::span<can::Bus* const> controller_ports() const { return {controller_ports_.data(), bus_count_}; }
  void advance_buses(std::uint64_t t) {
    for (std::size_t b = 0; b < bus_count_; ++b) bus(b).advance_to(t);
  }

  std::size_t bus_count_ = 0;
  std::array<can::Bus*, max_buses> controller_ports_{};
  std::array<can::Bus*, max_buses> drive_ports_{};
  std::array<std::optional<LockstepBus>, max_buses> buses_{};
  std::size_t buses_made_;  ///< make_buses(): runs before controller_ is constructed
  PandaController controller_;
  Drives drives_;
  std::uint64_t period_ns_;
  std::uint64_t now_ns_ = 0;
};

}  // namespace loom::controller
