// robots/panda's closed-form gravity torque (the controller's feed-forward for
// MIT-mode actuators) against the simulator's recursive Newton-Euler with the
// hand: the same torque at random configurations, so the two tables of masses
// and centres of mass agree and the frames they are given in are the same.
#include <doctest/doctest.h>

#include "loom/robots/panda/gravity.hpp"
#include "loom/sim/dynamics/panda_model.hpp"
#include "random_states.hpp"

using namespace loom;

TEST_CASE("robots/panda gravity_torque equals the simulator's RNEA g(q) (with the hand) within 1e-9 Nm") {
  const sim::dynamics::Model sim_model = sim::dynamics::make_model();  // with the hand, no friction
  sim::dynamics::Data sim_data;
  const panda::PandaModel model;
  panda::PandaKinematicsData<Scalar> kin;
  sim::simtest::JointStateSampler sampler(11);
  double worst = 0;
  for (int k = 0; k < 1000; ++k) {
    const auto s = sampler.next();
    sim::dynamics::rnea(sim_model, sim_data, s.q, sim::dynamics::JointVector::Zero(), sim::dynamics::JointVector::Zero());
    Vec<panda::dof> tau;
    REQUIRE(panda::gravity_torque(model, kin, s.q, tau) == Status::ok);
    for (int j = 0; j < panda::dof; ++j) worst = std::max(worst, std::abs(double(tau(j) - sim_data.tau(j))));
  }
  MESSAGE("worst difference " << worst << " Nm");
  CHECK(worst < 1e-9);
}
