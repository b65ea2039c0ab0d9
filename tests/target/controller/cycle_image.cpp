// Firmware image: the whole control cycle on the Cortex-M7 (QEMU mps2-an500) --
// the composed Panda controller, the virtual CAN FD buses and the ideal drives
// on the target (whole_cycle.hpp): start-up, enable, a tour to one cubby, the
// quick stop. It compares every cycle's frames with the host's recorded run
// (controller_reference.bin, in flash) and measures, per controller cycle,
//   - the instructions of each phase (receive, transmit, sync, estimate,
//     supervise_pre, compute, supervise_post) and of the whole cycle, by
//     SysTick under QEMU -icount shift=0 (loom/target/instruction_counter.hpp);
//   - the stack the controller's cycle used (painted below its frame).
// Prints one "key value" line per result (parsed by scripts/measure-target),
// then PASS iff the tour completed, every drive quick-stopped, the frames match
// the host's (double builds: whole_cycle.hpp states the tolerance; float
// builds: reported only) and the stack stayed under 8 KiB.
//   argv[1] (optional) N: stop after N cycles of the running phase, no checks
//   (scripts/measure-target traces a few such cycles instruction by instruction).
// No heap (poison allocator), no stdio (semihosting writes only).
#include "loom/target/instruction_counter.hpp"
#include "loom/target/semihosting.hpp"
#include "loom/target/stack_paint.hpp"
#include "whole_cycle.hpp"

asm(".section .rodata.loom_controller_reference,\"a\"\n"
    ".balign 8\n"
    ".global loom_controller_reference_begin\n"
    "loom_controller_reference_begin:\n"
    ".incbin \"" LOOM_CONTROLLER_REFERENCE_FILE
    "\"\n"
    ".global loom_controller_reference_end\n"
    "loom_controller_reference_end:\n"
    ".previous\n");
extern "C" const unsigned char loom_controller_reference_begin[], loom_controller_reference_end[];

namespace {
using loom::firmware::WholeCycleRun;
WholeCycleRun run;  // static: .bss/.data, constructed at startup
constexpr std::size_t stack_goal_bytes = 8 * 1024;

// Ticks at each phase boundary; the stack painted at the first and read at the last (so that
// the drives' and buses' simulation after the controller's cycle is not counted).
struct PhaseClock {
  std::uint64_t at[WholeCycleRun::phase_count + 1]{};
  loom::target::StackPaint paint{};
  std::size_t stack_used = 0;
  static void hook(void* user, int boundary) {
    auto& c = *static_cast<PhaseClock*>(user);
    if (boundary == 0) c.paint = loom::target::paint_stack();
    c.at[boundary] = loom::target::ticks_now();
    if (boundary == WholeCycleRun::phase_count) c.stack_used = loom::target::stack_used_since(c.paint);
  }
};

void report(const char* key, std::uint64_t value) {
  loom::target::write0(key);
  loom::target::write0(" ");
  loom::target::write_unsigned(value);
  loom::target::write0("\n");
}
}  // namespace

int main(int argc, char** argv) {
  using namespace loom;
  std::uint64_t trace_cycles = 0;
  if (argc > 1)
    for (const char* p = argv[1]; *p >= '0' && *p <= '9'; ++p) trace_cycles = trace_cycles * 10 + std::uint64_t(*p - '0');
  loom::target::start_tick_counter();
  const std::uint64_t per_kilotick = loom::target::calibrate_instructions_per_kilotick();
  const bool icount = per_kilotick != 0 && per_kilotick % 1000 == 0;
  using loom::target::ticks_to_instructions;
  const std::uint64_t e0 = loom::target::ticks_now();
  const std::uint64_t empty_ticks = loom::target::ticks_now() - e0;

  const auto* reference = reinterpret_cast<const firmware::ControllerCycleRecord*>(loom_controller_reference_begin);
  const std::size_t reference_cycles =
      static_cast<std::size_t>(loom_controller_reference_end - loom_controller_reference_begin) /
      sizeof(firmware::ControllerCycleRecord);

  // The test bench's share of the controller's cycle: the recording ports and the virtual bus
  // behind them (its queues and exact bit timing), which a CAN peripheral's driver replaces.
  std::uint64_t bench_ticks = 0, bench_ticks_running = 0;
  if (trace_cycles == 0) run.time_bench_with(&loom::target::ticks_now, &bench_ticks);
  if (run.start() != controller::StartupError::none) {
    loom::target::write0("the controller refused to start\nFAIL\n");
    return 1;
  }
  firmware::RunComparison cmp;
  firmware::ControllerCycleRecord record;
  PhaseClock clock;
  std::uint64_t phase_ticks[WholeCycleRun::phase_count]{};
  std::uint64_t running_cycles = 0, cycle_min = ~0ull, cycle_max = 0, cycle_sum = 0, all_max = 0;
  std::size_t stack_max = 0, n = 0;
  for (; !run.finished() && n < reference_cycles + 1000; ++n) {
    const std::uint64_t bench_before = bench_ticks;
    // (The exact trace counts the cycle function's instructions: no hook, no bench timing then.)
    if (trace_cycles == 0)
      run.step(record, &PhaseClock::hook, &clock);
    else
      run.step(record);
    const std::size_t stack = clock.stack_used;
    stack_max = stack > stack_max ? stack : stack_max;
    if (n < reference_cycles) firmware::compare_cycle(reference[n], record, cmp);
    const std::uint64_t whole = clock.at[WholeCycleRun::phase_count] - clock.at[0];
    all_max = whole > all_max ? whole : all_max;
    if (run.controller().phase() == controller::Phase::running && run.controller().last_report().motion_cycles > 0) {
      ++running_cycles;
      bench_ticks_running += bench_ticks - bench_before;
      for (int k = 0; k < WholeCycleRun::phase_count; ++k) phase_ticks[k] += clock.at[k + 1] - clock.at[k];
      cycle_min = whole < cycle_min ? whole : cycle_min;
      cycle_max = whole > cycle_max ? whole : cycle_max;
      cycle_sum += whole;
      if (trace_cycles != 0 && running_cycles >= trace_cycles) {
        loom::target::write0("traced cycles done\n");
        return 0;
      }
    }
  }
  cmp.same_length = n == reference_cycles;
  const controller::ControllerReport& rep = run.controller().report();
  const std::uint64_t overhead = ticks_to_instructions(empty_ticks, per_kilotick);
  auto instructions = [&](std::uint64_t ticks, std::uint64_t count) {
    const std::uint64_t i = ticks_to_instructions(ticks, per_kilotick) / (count ? count : 1);
    return i > overhead ? i - overhead : 0;
  };
  report("cycles", n);
  report("running_cycles", running_cycles);
  report("icount_mode", icount ? 1 : 0);
  report("instructions_per_kilotick", per_kilotick);
  report("instructions_resolution", (per_kilotick + 999) / 1000);
  for (int k = 0; k < WholeCycleRun::phase_count; ++k) {
    loom::target::write0("phase_instructions_mean ");
    loom::target::write0(WholeCycleRun::phase_name(k));
    loom::target::write0(" ");
    loom::target::write_unsigned(instructions(phase_ticks[k], running_cycles));
    loom::target::write0("\n");
  }
  report("cycle_instructions_min", instructions(cycle_min, 1));
  report("cycle_instructions_mean", instructions(cycle_sum, running_cycles));
  report("cycle_instructions_max", instructions(cycle_max, 1));
  report("cycle_instructions_max_any_phase", instructions(all_max, 1));
  report("bench_instructions_mean", ticks_to_instructions(bench_ticks_running, per_kilotick) /
                                        (running_cycles ? running_cycles : 1));
  report("stack_bytes_max", stack_max);
  report("stack_reserved_bytes", loom::target::stack_size());
  // Where the static RAM goes: the firmware (controller, its fabric model) and the test bench
  // (the two virtual buses, the ideal drives).
  report("static_bytes_controller", sizeof(controller::PandaController));
  report("static_bytes_controller_motion_generator", sizeof(panda::CubbyMotionGenerator));
  report("static_bytes_controller_drive_group", sizeof(controller::PandaController::Cia402Group));
  report("static_bytes_controller_supervisor", sizeof(supervisor::Supervisor<controller::joint_count>));
  report("static_bytes_controller_report", sizeof(controller::ControllerReport));
  report("static_bytes_fabric_model", sizeof(panda::CubbyFabricModel));
  report("static_bytes_virtual_buses", 2 * sizeof(WholeCycleRun::Bus));
  report("static_bytes_ideal_drives", sizeof(test::IdealDrives));
  report("reference_bytes", static_cast<std::uint64_t>(loom_controller_reference_end - loom_controller_reference_begin));
  report("reference_cycles", reference_cycles);
  report("frame_mismatches", cmp.frame_mismatches);
  report("target_count_differences", cmp.count_differences);
  report("max_target_count_difference", static_cast<std::uint64_t>(cmp.max_count_difference));
  report("targets_reached", rep.targets_reached);
  report("outcome_completed", rep.outcome == controller::Outcome::completed ? 1 : 0);
  report("drives_quick_stopped", rep.drives_quick_stopped ? 1 : 0);
  report("max_jerk_ratio_ppm", static_cast<std::uint64_t>(rep.max_jerk_ratio * Scalar(1e6)));
#if defined(LOOM_SCALAR_FLOAT)
  const bool frames_ok = true;  // float: reported above, not compared
#else
  const bool frames_ok = cmp.within_tolerance();
#endif
  const bool ok = rep.outcome == controller::Outcome::completed && rep.targets_reached == 1 &&
                  rep.drives_quick_stopped && frames_ok && stack_max < stack_goal_bytes;
  loom::target::write0(ok ? "PASS\n" : "FAIL\n");
  return ok ? 0 : 1;
}
