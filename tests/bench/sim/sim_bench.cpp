// One simulated millisecond of the Panda (loom::sim) against MuJoCo 2.2.2's mj_step on the same
// arm (sim/models/panda_gaz2019.xml), in the same run. Report ratios, not absolute times
// (MACHINE_NOTES.md: the VMs are noisy).
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <cstdio>

#include "../../sim/arm/lockstep_master.hpp"
#include "loom/sim/dynamics/integrator.hpp"
#include "loom/sim/dynamics/panda_model.hpp"

using namespace loom;
using namespace loom::sim;
using namespace loom::sim::arm;

namespace {
const dynamics::JointVector ready = (dynamics::JointVector() << 0, -0.785, 0, -2.356, 0, 1.571, 0.785).finished();

// Dynamics only: 10 substeps of 0.1 ms (one simulated ms), zero torque.
void BM_loom_dynamics_1ms(benchmark::State& st, dynamics::IntegrationMethod method) {
  const dynamics::Model model = dynamics::make_model();
  dynamics::Data data;
  dynamics::ChainState<7> s{ready, dynamics::JointVector::Zero()};
  for (auto _ : st) {
    dynamics::integrate_cycle(model, data, s, dynamics::JointVector::Zero(), 1e-3, 10, method);
    benchmark::DoNotOptimize(s.q.data());
    if (st.iterations() % 500 == 0) s = dynamics::ChainState<7>{ready, dynamics::JointVector::Zero()};  // stay in range
  }
}
BENCHMARK_CAPTURE(BM_loom_dynamics_1ms, euler, dynamics::IntegrationMethod::semi_implicit_euler);
BENCHMARK_CAPTURE(BM_loom_dynamics_1ms, rk4, dynamics::IntegrationMethod::rk4);

// The whole simulated ms: master RPDOs + SYNC over the virtual bus, 7 drives (CSP PID at every
// substep), TPDOs back, 10 Euler substeps.
void BM_loom_full_cycle_1ms(benchmark::State& st) {
  simtest::LockstepHarness h{SimulatedArmConfig{}};
  h.arm().power_on();
  h.configure();
  h.cycle(0x00, h.arm().state().q, dynamics::JointVector::Zero());
  const dynamics::JointVector hold = h.feedback_position();
  h.enable(hold);
  for (auto _ : st) h.cycle(0x0F, hold, dynamics::JointVector::Zero());
}
BENCHMARK(BM_loom_full_cycle_1ms);

// MuJoCo: 10 mj_step of 0.1 ms (Euler, like loom's default; contacts disabled as in loom).
void BM_mujoco_1ms(benchmark::State& st, int integrator) {
  char error[1000] = "";
  mjModel* m = mj_loadXML(LOOM_PANDA_MJCF, nullptr, error, sizeof(error));
  if (!m) {
    st.SkipWithError(error);
    return;
  }
  m->opt.timestep = 1e-4;
  m->opt.integrator = integrator;
  m->opt.disableflags |= mjDSBL_CONTACT;
  mjData* d = mj_makeData(m);
  for (int i = 0; i < 7; ++i) d->qpos[i] = ready[i];
  for (auto _ : st) {
    for (int k = 0; k < 10; ++k) mj_step(m, d);
    benchmark::DoNotOptimize(d->qpos);
    if (st.iterations() % 500 == 0) {
      mj_resetData(m, d);
      for (int i = 0; i < 7; ++i) d->qpos[i] = ready[i];
    }
  }
  mj_deleteData(d);
  mj_deleteModel(m);
}
BENCHMARK_CAPTURE(BM_mujoco_1ms, euler, mjINT_EULER);
BENCHMARK_CAPTURE(BM_mujoco_1ms, rk4, mjINT_RK4);
}  // namespace

BENCHMARK_MAIN();
