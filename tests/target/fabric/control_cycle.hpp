#pragma once
// One control cycle of the firmware images, as a real (not inlined) function
// so that it has a symbol: scripts/measure-target counts its instructions and
// its stack from -fstack-usage/-fcallgraph-info, and the images paint the
// stack around it. Two fabrics: the layer-1 fabric (panda_layer1_fabric.hpp)
// and the full three-layer cubby fabric (panda_cubby_fabric.hpp).
#include "panda_cubby_fabric.hpp"
#include "panda_layer1_fabric.hpp"

namespace loom::firmware {

template <typename Fabric>
struct FabricIo {
  Vec<panda_dof> q;             ///< in: measured position; out: next desired position
  Vec<panda_dof> qd;            ///< in: measured velocity; out: next desired velocity
  typename Fabric::Output out;  ///< the fabric's acceleration and status
};
using CycleIo = FabricIo<PandaLayer1>;
using CubbyIo = FabricIo<PandaCubby>;

}  // namespace loom::firmware

/// Layer 1: fabric evaluation and Euler integration of one 1 ms cycle (no heap, no I/O).
extern "C" void loom_firmware_control_cycle(loom::firmware::PandaLayer1& fabric, loom::firmware::CycleIo& io);
/// Layer 1: fabric evaluation alone (the replay against the host reference).
extern "C" void loom_firmware_fabric_evaluate(loom::firmware::PandaLayer1& fabric,
                                              loom::firmware::CycleIo& io);
/// Cubby fabric: evaluation and Euler integration of one 1 ms cycle.
extern "C" void loom_firmware_cubby_control_cycle(loom::firmware::PandaCubby& fabric,
                                                  loom::firmware::CubbyIo& io);
/// Cubby fabric: evaluation alone (the replay against the host reference).
extern "C" void loom_firmware_cubby_evaluate(loom::firmware::PandaCubby& fabric, loom::firmware::CubbyIo& io);

namespace loom::firmware {
/// The two fabrics behind one name, for code written once for both.
inline void control_cycle(PandaLayer1& f, CycleIo& io) {
  loom_firmware_control_cycle(f, io);
}
inline void control_cycle(PandaCubby& f, CubbyIo& io) {
  loom_firmware_cubby_control_cycle(f, io);
}
inline void evaluate_only(PandaLayer1& f, CycleIo& io) {
  loom_firmware_fabric_evaluate(f, io);
}
inline void evaluate_only(PandaCubby& f, CubbyIo& io) {
  loom_firmware_cubby_evaluate(f, io);
}
inline Vec<panda_dof> initial_state(const PandaLayer1&) {
  return initial_configuration();
}
inline Vec<panda_dof> initial_state(const PandaCubby&) {
  return cubby_initial_configuration();
}

/// The recorded closed-loop run: from the fabric's initial state at rest, reference_cycles
/// control cycles, each cycle's state and the acceleration returned handed to
/// `on_cycle(cycle, record, io)` (which returns false to stop). Returns the number of cycles
/// completed: fewer than reference_cycles if on_cycle stopped or the fabric's status was not
/// usable (io.out.status says which).
template <typename Fabric, typename OnCycle>
int run_reference(Fabric& fabric, FabricIo<Fabric>& io, OnCycle&& on_cycle) {
  io.q = initial_state(fabric);
  io.qd.setZero();
  for (int cycle = 0; cycle < reference_cycles; ++cycle) {
    ReferenceRecord r;
    for (int j = 0; j < panda_dof; ++j) r.q[j] = io.q(j), r.qd[j] = io.qd(j);
    control_cycle(fabric, io);
    if (!is_usable(io.out.status)) return cycle;
    for (int j = 0; j < panda_dof; ++j) r.qdd[j] = io.out.qdd(j);
    if (!on_cycle(cycle, r, io)) return cycle;
  }
  return reference_cycles;
}
}  // namespace loom::firmware
