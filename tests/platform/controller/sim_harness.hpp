// The controller in lockstep against sim's simulated arm, shared by the
// lockstep tests (sim_lockstep_test.cpp) and the speed sweep (sim_speeds_test.cpp).
#pragma once

#include "loom/platform/controller/lockstep.hpp"
#include "loom/sim/scene/cubby_world.hpp"
#include "loom/sim/arm/simulated_arm.hpp"

namespace loom::controller::test {

using SimHarness = Lockstep<sim::arm::SimulatedArm, sim::arm::SimulatedArmConfig>;  // the one-line swap

inline sim::arm::SimulatedArmConfig arm_config(const panda::CubbyFabricModel& model) {
  sim::arm::SimulatedArmConfig c;
  c.buses = controller::panda_default_config();  // the controller's plan: two CAN FD buses
  for (int j = 0; j < 7; ++j) c.q0(j) = model.default_configurations[2](j);
  return c;
}

}  // namespace loom::controller::test
