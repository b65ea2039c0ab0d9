// Heap audit of platform/exec: the executive, its histograms and report
// printers instantiated as a firmware uses them (a clock, a cycle of phases, a sink).
#include "loom/platform/exec/executive.hpp"
#include "loom/platform/exec/report.hpp"
#include "loom/platform/exec/simulated_clock.hpp"

namespace loom::audit {
struct ExecCycle {
  unsigned phases = 0;
  void receive(const exec::CycleContext&) { ++phases; }
  void estimate(const exec::CycleContext&) { ++phases; }
  void supervise_pre(const exec::CycleContext&) { ++phases; }
  void compute(const exec::CycleContext&) { ++phases; }
  void supervise_post(const exec::CycleContext&) { ++phases; }
  void transmit(const exec::CycleContext&) { ++phases; }
  void sync(const exec::CycleContext&) { ++phases; }
  void on_timing_fault(const exec::TimingFault&) { ++phases; }
};
struct ExecSink {
  unsigned long chars = 0;
  void operator()(const char* s) {
    while (*s++ != '\0') ++chars;
  }
};
void exec_report(const exec::ExecutiveStats& stats, ExecSink& sink) { exec::print_stats(sink, stats); }
}  // namespace loom::audit

template class loom::exec::Executive<loom::exec::SimulatedClock, loom::audit::ExecCycle>;
template class loom::exec::Histogram<>;
