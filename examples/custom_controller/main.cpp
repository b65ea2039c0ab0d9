// The stage controller and its two drives in one process, in lockstep on
// loom's in-process virtual bus (node 0 the controller, 1 and 2 the drives)
// under a simulated clock: each period the controller's cycle, the bus, the
// drives, the bus. Starts at (0.3, 0.2) m and moves to (0, 0) m around the
// clamp. Prints the phases and the path; exits 0 if the drives were
// booted, configured, enabled, moved to within 0.1 mm of the target without the set-point
// ever entering the clamp, and ended in quick stop, all within 10 s.
#include <cstdio>

#include "loom/platform/can/virtual_bus.hpp"
#include "stage_controller.hpp"
#include "stage_drive.hpp"

namespace {
const char* name(stage::Phase p) {
  switch (p) {
    case stage::Phase::bringing_up:
      return "bringing up";
    case stage::Phase::running:
      return "running";
    case stage::Phase::quick_stopping:
      return "quick stopping";
    case stage::Phase::done:
      return "done";
    case stage::Phase::failed:
      return "failed";
  }
  return "?";
}
}  // namespace

int main() {
  using loom::Scalar;
  loom::can::VirtualBusConfig bus_config;
  bus_config.fd = false;
  bus_config.timed = false;  // frames arrive at once: lockstep, no bit timing
  static loom::can::VirtualBus<1 + stage::axes> bus(bus_config);

  const loom::Vec<2> start(Scalar(0.3), Scalar(0.2));
  const loom::Vec<2> target(Scalar(0), Scalar(0));
  static stage::StageController controller(bus.node(0), target);
  static stage::StageDrive x(bus.node(1), stage::axis_drive(0), std::int32_t(start(0) * Scalar(1e6)));
  static stage::StageDrive y(bus.node(2), stage::axis_drive(1), std::int32_t(start(1) * Scalar(1e6)));

  const auto& scene = controller.scene();
  Scalar min_clearance = Scalar(1e9);
  stage::Phase shown = stage::Phase::done;
  std::uint64_t now = 0;
  for (; now < 10'000'000'000ull; now += stage::period_ns) {
    controller.cycle(now);
    bus.run_until_idle();
    x.step();
    y.step();
    bus.run_until_idle();
    const stage::Phase phase = controller.phase();
    if (phase != shown || (phase == stage::Phase::running && now % 250'000'000 == 0)) {
      std::printf("%7.3f s  %-15s set-point (%8.5f, %8.5f) m  measured (%8.5f, %8.5f) m\n", double(now) * 1e-9,
                  name(phase), double(controller.set_point()(0)), double(controller.set_point()(1)),
                  double(controller.measured()(0)), double(controller.measured()(1)));
      shown = phase;
    }
    if (phase == stage::Phase::running)
      min_clearance = std::fmin(min_clearance, (controller.set_point() - scene.obstacle_center).norm() -
                                                   scene.obstacle_radius);
    if (phase == stage::Phase::done || phase == stage::Phase::failed) break;
  }
  const Scalar error = (controller.measured() - target).norm();
  const bool stopped = x.state() == loom::cia402::DriveState::quick_stop_active &&
                       y.state() == loom::cia402::DriveState::quick_stop_active;
  std::printf("SDO writes %u + %u, final error %.6f m, smallest clearance to the clamp %.4f m, %s\n",
              x.sdo_writes(), y.sdo_writes(), double(error), double(min_clearance),
              stopped ? "both drives in quick stop" : "drives NOT stopped");
  return controller.phase() == stage::Phase::done && error < Scalar(1e-4) && min_clearance > 0 && stopped ? 0 : 1;
}
