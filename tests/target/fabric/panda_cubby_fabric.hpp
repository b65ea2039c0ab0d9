#pragma once
// The full Panda cubby fabric the firmware images run: the paper's
// three behavioural layers ("Franka Arm Experiments": global navigation, cubby
// heuristics, collision avoidance of all 59 collision spheres against the 22
// walls of the cubby scene) as robots/panda builds them
// (cubby_fabric.hpp, cubby_terms.hpp, cubby_scene.hpp), with the library's
// parameters (CubbyFabricParams{}) and the nominal base pose, so the image
// runs exactly the controller's fabric. A change of those defaults changes
// the recorded reference: test_target_fabric_reference_on_host then fails and
// names the command that re-records it.
//
// The recorded run: the arm at rest in the "front" default configuration,
// asked for the target inside the cubby front-low-left, integrated by explicit
// Euler at 1 ms (the fabric's own integral curve, no motion limits).
#include "loom/robots/panda/cubby_fabric.hpp"
#include "panda_layer1_fabric.hpp"

namespace loom::firmware {

inline constexpr const char* cubby_goal_name = "front-low-left";

/// Model, Data and goal of the cubby fabric in one object (a static object on
/// the target; the model is built once, at start-up).
class PandaCubby {
 public:
  PandaCubby() : model_(panda::make_cubby_fabric_model()) {
    goal_.cubby = model_.scene.find(cubby_goal_name);
    if (goal_.cubby >= 0) goal_.target = model_.scene.cubbies[static_cast<std::size_t>(goal_.cubby)].target;
  }
  PandaCubby(const PandaCubby&) = delete;
  PandaCubby& operator=(const PandaCubby&) = delete;

  struct Output {
    Vec<panda_dof> qdd = Vec<panda_dof>::Zero();
    Scalar target_distance = Scalar(0);  ///< |p_tcp - target| [m]
    Scalar min_clearance_m = Scalar(0);  ///< smallest sphere-to-wall clearance [m]
    Status status = Status::ok;
  };

  /// One control cycle's fabric evaluation (forward pass, three layers,
  /// speed-controlled root solve). qdd = 0 with the error status on bad input.
  Output evaluate(const Vec<panda_dof>& q, const Vec<panda_dof>& qd) {
    Output out;
    out.status = panda::evaluate_cubby_fabric(model_, data_, goal_, q, qd);
    out.qdd = data_.solve.qdd;
    out.target_distance = (data_.end_effector.x - goal_.target).norm();
    out.min_clearance_m = data_.min_clearance_m;
    return out;
  }

  const panda::CubbyGoal& goal() const { return goal_; }

 private:
  panda::CubbyFabricModel model_;
  panda::CubbyFabricData data_{};
  panda::CubbyGoal goal_{};
};

/// The initial state of the recorded cubby run (at rest): the "front" default
/// configuration, hand level in front of the shelf.
inline Vec<panda_dof> cubby_initial_configuration() {
  return panda::cubby_default_configurations()[2];
}

/// One closed-loop step (evaluate, then explicit Euler over control_period_s).
inline PandaCubby::Output step(PandaCubby& fabric, Vec<panda_dof>& q, Vec<panda_dof>& qd) {
  const PandaCubby::Output out = fabric.evaluate(q, qd);
  q += control_period_s * qd;
  qd += control_period_s * out.qdd;
  return out;
}

}  // namespace loom::firmware
