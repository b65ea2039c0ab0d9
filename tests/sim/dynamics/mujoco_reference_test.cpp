// sim/dynamics against MuJoCo 2.2.2 (test-only reference) on sim/models/panda_gaz2019.xml, an
// MJCF written from the same parameters with the hand as a separate body.
#include <doctest/doctest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Eigenvalues>
#include <cstdio>

#include "loom/sim/dynamics/integrator.hpp"
#include "loom/sim/dynamics/panda_model.hpp"
#include "random_states.hpp"

using namespace loom;
using namespace loom::sim;
using namespace loom::sim::dynamics;

namespace {
struct MujocoArm {
  mjModel* model = nullptr;
  mjData* data = nullptr;
  MujocoArm() {
    char error[1000] = "";
    model = mj_loadXML(LOOM_PANDA_MJCF, nullptr, error, sizeof(error));
    if (!model) std::printf("mj_loadXML(%s): %s\n", LOOM_PANDA_MJCF, error);
    if (model) {
      model->opt.disableflags |= mjDSBL_CONTACT;  // rigid-body dynamics only
      data = mj_makeData(model);
    }
  }
  /// Largest difference between the compiled inertia of body link{1..7} (MuJoCo body 2..8,
  /// principal axes body_iquat / body_inertia) and the parameter tensor.
  double compiled_inertia_error() const {
    double worst = 0;
    for (int i = 0; i < 7; ++i) {
      const int b = i + 2;
      const Eigen::Quaterniond r(model->body_iquat[4 * b], model->body_iquat[4 * b + 1],
                                 model->body_iquat[4 * b + 2], model->body_iquat[4 * b + 3]);
      const Eigen::Vector3d d(model->body_inertia[3 * b], model->body_inertia[3 * b + 1],
                              model->body_inertia[3 * b + 2]);
      const Eigen::Matrix3d tensor = r.toRotationMatrix() * d.asDiagonal() * r.toRotationMatrix().transpose();
      worst =
          std::max(worst, (tensor - dynamics::gaz2019_link_inertia[i].inertia_about_com).cwiseAbs().maxCoeff());
    }
    return worst;
  }
  /// MuJoCo 2.2.2 diagonalises `fullinertia` at compile time with an iterative 3x3 eigen
  /// solver whose stopping tolerance leaves up to ~5e-7 kg m^2 error on link 1 (measured,
  /// see the test below). To compare the dynamics algorithms at 1e-9, replace the compiled
  /// principal axes of link 1..7 by an exact (Eigen) eigendecomposition of the same tensors.
  void refine_principal_inertia() {
    for (int i = 0; i < 7; ++i) {
      const int b = i + 2;
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(
          dynamics::gaz2019_link_inertia[i].inertia_about_com);
      Eigen::Matrix3d axes = eig.eigenvectors();
      if (axes.determinant() < 0) axes.col(2) = -axes.col(2);
      const Eigen::Quaterniond r(axes);
      model->body_iquat[4 * b] = r.w();
      model->body_iquat[4 * b + 1] = r.x();
      model->body_iquat[4 * b + 2] = r.y();
      model->body_iquat[4 * b + 3] = r.z();
      for (int k = 0; k < 3; ++k) model->body_inertia[3 * b + k] = eig.eigenvalues()[k];
    }
  }
  ~MujocoArm() {
    if (data) mj_deleteData(data);
    if (model) mj_deleteModel(model);
  }
  void set(const dynamics::JointVector& q, const dynamics::JointVector& qd) {
    for (int i = 0; i < 7; ++i) {
      data->qpos[i] = q[i];
      data->qvel[i] = qd[i];
      data->ctrl[i] = 0;
    }
  }
};
}  // namespace

TEST_CASE(
    "MuJoCo's compiled link inertias equal the Gaz et al. tensors to 1e-6 kg m^2 (its eig3 tolerance)") {
  MujocoArm mj;
  CHECK(mj.model != nullptr);
  if (mj.model == nullptr) return;
  CHECK(mj.model->nbody == 10);  // world, link0 .. link7, hand
  const double compiled = mj.compiled_inertia_error();
  mj.refine_principal_inertia();
  const double refined = mj.compiled_inertia_error();
  MESSAGE("max |I_mujoco - I| compiled " << compiled << ", after refinement " << refined << " kg m^2");
  CHECK(compiled < 1e-6);
  CHECK(refined < 1e-14);
  for (int i = 0; i < 7; ++i) CHECK(mj.model->body_mass[i + 2] == dynamics::gaz2019_link_inertia[i].mass);
  CHECK(mj.model->body_mass[9] == dynamics::franka_hand_inertia().mass);
}

TEST_CASE("mass matrix and bias forces equal MuJoCo to 1e-9 at 1000 seeded random states") {
  MujocoArm mj;
  CHECK(mj.model != nullptr);
  if (mj.model == nullptr) return;
  mj.refine_principal_inertia();
  CHECK(mj.model->nv == 7);
  const dynamics::Model model = dynamics::make_model();
  dynamics::Data data;
  simtest::JointStateSampler sampler(2022);
  double worst_mass = 0, worst_bias = 0;
  mjtNum dense[49];
  for (int n = 0; n < 1000; ++n) {
    const simtest::RandomJointState s = sampler.next();
    mj.set(s.q, s.qd);
    mj_forward(mj.model, mj.data);
    mj_fullM(mj.model, dense, mj.data->qM);
    crba(model, data, s.q);
    for (int r = 0; r < 7; ++r)
      for (int c = 0; c < 7; ++c)
        worst_mass = std::max(worst_mass, std::abs(dense[r * 7 + c] - data.mass(r, c)));
    rnea(model, data, s.q, s.qd, dynamics::JointVector::Zero(), true);  // C qd + g
    for (int i = 0; i < 7; ++i)
      worst_bias = std::max(worst_bias, std::abs(mj.data->qfrc_bias[i] - data.tau[i]));
  }
  MESSAGE("max |diff| vs MuJoCo: M " << worst_mass << " kg m^2, bias " << worst_bias << " Nm");
  CHECK(worst_mass < 1e-9);
  CHECK(worst_bias < 1e-9);
}

TEST_CASE(
    "1 s fall under gravity at zero torque follows MuJoCo step by step to 1e-10 rad (Euler and RK4, 0.1 "
    "ms)") {
  MujocoArm mj;
  CHECK(mj.model != nullptr);
  if (mj.model == nullptr) return;
  mj.refine_principal_inertia();
  const dynamics::Model model = dynamics::make_model();
  dynamics::Data data;
  struct Case {
    dynamics::IntegrationMethod method;
    int mujoco_integrator;
    double tolerance_rad;
  };
  // Both sides integrate the same ODE with the same scheme and step; the differences are
  // round-off (1e-15 per step) amplified by the chaotic motion of a falling 7-link chain.
  // Measured: 6.6e-13 rad (Euler) and 4.9e-13 rad (RK4) after 1 s; asserted with margin.
  for (const Case c : {Case{dynamics::IntegrationMethod::semi_implicit_euler, mjINT_EULER, 1e-10},
                       Case{dynamics::IntegrationMethod::rk4, mjINT_RK4, 1e-10}}) {
    mj.model->opt.integrator = c.mujoco_integrator;
    mj.model->opt.timestep = 1e-4;
    mj_resetData(mj.model, mj.data);
    dynamics::ChainState<7> state;
    state.q << 0.3, -0.5, 0.2, -1.8, 0.4, 1.2, -0.6;  // away from singularities; the arm swings freely
    mj.set(state.q, state.qd);
    double worst_q = 0, worst_qd = 0;
    for (int step = 0; step < 10000; ++step) {
      mj_step(mj.model, mj.data);
      integrate_step(model, data, state, dynamics::JointVector::Zero(), 1e-4, c.method);
      for (int i = 0; i < 7; ++i) {
        worst_q = std::max(worst_q, std::abs(mj.data->qpos[i] - state.q[i]));
        worst_qd = std::max(worst_qd, std::abs(mj.data->qvel[i] - state.qd[i]));
      }
    }
    MESSAGE(std::string(to_string(c.method))
            << ": max |q - q_mj| = " << worst_q << " rad, max |qd - qd_mj| = " << worst_qd
            << " rad/s over 10000 steps; final q = " << state.q.transpose());
    CHECK(worst_q < c.tolerance_rad);
    CHECK(worst_qd < 100 * c.tolerance_rad);
  }
}
