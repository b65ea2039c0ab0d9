// sim/dynamics against KDL 1.5 (ChainIdSolver_RNE, ChainDynParam) as an independent reference.
// The KDL chain is built from the same DH rows and inertials, but with the hand as its own
// fixed segment, so the payload merge (spatial.hpp combine) is checked too.
#include <doctest/doctest.h>

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>

#include "loom/sim/dynamics/panda_model.hpp"
#include "random_states.hpp"

using namespace loom;
using namespace loom::sim;
using namespace loom::sim::dynamics;

namespace {
KDL::Frame to_kdl(const dynamics::RigidTransform& t) {
  KDL::Rotation r(t.rotation(0, 0), t.rotation(0, 1), t.rotation(0, 2), t.rotation(1, 0), t.rotation(1, 1),
                  t.rotation(1, 2), t.rotation(2, 0), t.rotation(2, 1), t.rotation(2, 2));
  return KDL::Frame(r, KDL::Vector(t.translation.x(), t.translation.y(), t.translation.z()));
}
KDL::RigidBodyInertia to_kdl(const dynamics::RigidBodyInertia& b) {
  const Mat3& i = b.inertia_about_com;
  // KDL's RotationalInertia here is about the centre of mass (dynamics::RigidBodyInertia ctor argument Ic).
  return KDL::RigidBodyInertia(b.mass, KDL::Vector(b.com.x(), b.com.y(), b.com.z()),
                               KDL::RotationalInertia(i(0, 0), i(1, 1), i(2, 2), i(0, 1), i(0, 2), i(1, 2)));
}

// KDL puts the joint at a segment's root and expresses its inertia in the segment's tip frame;
// Craig DH puts the fixed transform before the joint. So: fixed segment (placement), then a
// RotZ segment with identity tip carrying the link inertia in link frame i.
KDL::Chain panda_chain() {
  KDL::Chain chain;
  for (int i = 0; i < dynamics::dof; ++i) {
    chain.addSegment(
        KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(dynamics::craig_placement(dynamics::dh_table[i]))));
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::Identity(),
                                  to_kdl(dynamics::gaz2019_link_inertia[i])));
  }
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(dynamics::link7_to_hand()),
                                to_kdl(dynamics::franka_hand_inertia())));
  return chain;
}

KDL::JntArray to_kdl(const dynamics::JointVector& v) {
  KDL::JntArray a(dynamics::dof);
  for (int i = 0; i < dynamics::dof; ++i) a(i) = v[i];
  return a;
}
double max_diff(const KDL::JntArray& a, const dynamics::JointVector& b) {
  double m = 0;
  for (int i = 0; i < dynamics::dof; ++i) m = std::max(m, std::abs(a(i) - b[i]));
  return m;
}
}  // namespace

TEST_CASE("RNEA torques, mass matrix, Coriolis and gravity equal KDL to 1e-9 at 1000 seeded random states") {
  const dynamics::Model model = dynamics::make_model({.with_hand = true, .friction = false});
  dynamics::Data data;
  const KDL::Chain chain = panda_chain();
  CHECK(chain.getNrOfJoints() == 7);
  const KDL::Vector gravity(0, 0, -9.81);
  KDL::ChainIdSolver_RNE id_solver(chain, gravity);
  KDL::ChainDynParam dyn_param(chain, gravity);
  simtest::JointStateSampler sampler(2019);
  double worst_tau = 0, worst_mass = 0, worst_coriolis = 0, worst_gravity = 0;
  KDL::JntArray tau_kdl(7), coriolis_kdl(7), gravity_kdl(7);
  KDL::JntSpaceInertiaMatrix mass_kdl(7);
  KDL::Wrenches no_external(chain.getNrOfSegments(), KDL::Wrench::Zero());
  for (int n = 0; n < 1000; ++n) {
    const simtest::RandomJointState s = sampler.next();
    const KDL::JntArray q = to_kdl(s.q), qd = to_kdl(s.qd), qdd = to_kdl(s.qdd);
    CHECK(id_solver.CartToJnt(q, qd, qdd, no_external, tau_kdl) >= 0);
    CHECK(dyn_param.JntToMass(q, mass_kdl) >= 0);
    CHECK(dyn_param.JntToCoriolis(q, qd, coriolis_kdl) >= 0);
    CHECK(dyn_param.JntToGravity(q, gravity_kdl) >= 0);

    rnea(model, data, s.q, s.qd, s.qdd, true);
    worst_tau = std::max(worst_tau, max_diff(tau_kdl, data.tau));
    rnea(model, data, s.q, s.qd, dynamics::JointVector::Zero(), false);
    worst_coriolis = std::max(worst_coriolis, max_diff(coriolis_kdl, data.tau));
    rnea(model, data, s.q, dynamics::JointVector::Zero(), dynamics::JointVector::Zero(), true);
    worst_gravity = std::max(worst_gravity, max_diff(gravity_kdl, data.tau));
    crba(model, data, s.q);
    for (int r = 0; r < 7; ++r)
      for (int c = 0; c < 7; ++c)
        worst_mass = std::max(worst_mass, std::abs(mass_kdl(r, c) - data.mass(r, c)));
  }
  MESSAGE("max |diff| vs KDL: tau " << worst_tau << " Nm, M " << worst_mass << " kg m^2, C qd "
                                    << worst_coriolis << " Nm, g " << worst_gravity << " Nm");
  CHECK(worst_tau < 1e-9);
  CHECK(worst_mass < 1e-9);
  CHECK(worst_coriolis < 1e-9);
  CHECK(worst_gravity < 1e-9);
}
