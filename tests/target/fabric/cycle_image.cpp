// Firmware images (the ones scripts/measure-target sizes): run a Panda fabric
// closed-loop for 1,000 cycles of 1 ms from the recorded run's initial state,
//   fabric_cycle_image  the layer-1 fabric,
//   cubby_cycle_image   the full three-layer cubby fabric (LOOM_FABRIC_CUBBY),
// and for every cycle measure
//   - the stack it used (stack painting: loom/target/stack_paint.hpp),
//   - the instructions it executed (SysTick under QEMU -icount shift=0,
//     calibrated at run time: loom/target/instruction_counter.hpp).
// Prints one "key value" line per result (parsed by scripts/measure-target),
// then check: every cycle usable, the end effector got closer to the target
// (layer 1: by half; cubby: closer, and no collision sphere touched a wall),
// and the stack stayed under the 8 KiB goal. Exit code 0 iff so.
// Without -icount the instruction counts are not meaningful and say so.
#include "control_cycle.hpp"
#include "loom/target/instruction_counter.hpp"
#include "loom/target/semihosting.hpp"
#include "loom/target/stack_paint.hpp"

namespace {
#if defined(LOOM_FABRIC_CUBBY)
using FabricType = loom::firmware::PandaCubby;
#else
using FabricType = loom::firmware::PandaLayer1;
#endif
FabricType fabric;
loom::firmware::FabricIo<FabricType> io;
constexpr std::size_t stack_goal_bytes = 8 * 1024;

void report(const char* key, std::uint64_t value) {
  loom::target::write0(key);
  loom::target::write0(" ");
  loom::target::write_unsigned(value);
  loom::target::write0("\n");
}
}  // namespace

// argv[1] (optional): number of cycles (default 1,000; the instruction trace
// of scripts/measure-target runs a few).
int main(int argc, char** argv) {
  using namespace loom::firmware;
  int cycles = reference_cycles;
  if (argc > 1) {
    cycles = 0;
    for (const char* p = argv[1]; *p >= '0' && *p <= '9'; ++p) cycles = cycles * 10 + (*p - '0');
    if (cycles <= 0) cycles = 1;
  }
  loom::target::start_tick_counter();
  const std::uint64_t per_kilotick = loom::target::calibrate_instructions_per_kilotick();
  // Under -icount shift=0 the ratio is an exact integer number of instructions per tick.
  const bool icount = per_kilotick != 0 && per_kilotick % 1000 == 0;

  io.q = initial_state(fabric);
  io.qd.setZero();
  std::uint64_t ticks_min = ~0ull, ticks_max = 0, ticks_sum = 0;
  std::size_t stack_max = 0;
  loom::Scalar first_distance = 0;
  [[maybe_unused]] loom::Scalar min_clearance = 1;
  int unusable = 0;
  for (int c = 0; c < cycles; ++c) {
    const auto paint = loom::target::paint_stack();
    const std::uint64_t t0 = loom::target::ticks_now();
    control_cycle(fabric, io);
    const std::uint64_t ticks = loom::target::ticks_now() - t0;
    const std::size_t stack = loom::target::stack_used_since(paint);
    if (!loom::is_usable(io.out.status)) ++unusable;
    if (c == 0) first_distance = io.out.target_distance;
#if defined(LOOM_FABRIC_CUBBY)
    if (io.out.min_clearance_m < min_clearance) min_clearance = io.out.min_clearance_m;
#endif
    ticks_min = ticks < ticks_min ? ticks : ticks_min;
    ticks_max = ticks > ticks_max ? ticks : ticks_max;
    ticks_sum += ticks;
    stack_max = stack > stack_max ? stack : stack_max;
  }
  // The reading of the tick counter itself costs a few instructions; measure
  // an empty interval and subtract it.
  const std::uint64_t e0 = loom::target::ticks_now();
  const std::uint64_t empty = loom::target::ticks_now() - e0;

  report("cycles", static_cast<std::uint64_t>(cycles));
  report("icount_mode", icount ? 1 : 0);
  report("instructions_per_kilotick", per_kilotick);
  using loom::target::ticks_to_instructions;
  const std::uint64_t overhead = ticks_to_instructions(empty, per_kilotick);
  report("instructions_per_cycle_min", ticks_to_instructions(ticks_min, per_kilotick) - overhead);
  report("instructions_per_cycle_mean",
         ticks_to_instructions(ticks_sum, per_kilotick) / static_cast<std::uint64_t>(cycles) - overhead);
  report("instructions_per_cycle_max", ticks_to_instructions(ticks_max, per_kilotick) - overhead);
  report("instructions_resolution", (per_kilotick + 999) / 1000);  // one tick
  report("stack_bytes_max", stack_max);
  report("stack_reserved_bytes", loom::target::stack_size());
  report("target_distance_first_um", static_cast<std::uint64_t>(first_distance * 1e6));
  report("target_distance_last_um", static_cast<std::uint64_t>(io.out.target_distance * 1e6));
  report("unusable_cycles", static_cast<std::uint64_t>(unusable));
  loom::target::write0("final_q_bits");
  for (int j = 0; j < panda_dof; ++j) {
    loom::target::write0(" ");
    loom::target::write_hex_bits(static_cast<double>(io.q(j)));
  }
  loom::target::write0("\n");

#if defined(LOOM_FABRIC_CUBBY)
  report("min_clearance_um", static_cast<std::uint64_t>(min_clearance > 0 ? min_clearance * 1e6 : 0));
  const bool converged =
      cycles < reference_cycles || (io.out.target_distance < first_distance && min_clearance > 0);
#else
  const bool converged = cycles < reference_cycles || io.out.target_distance < first_distance / 2;
#endif
  const bool ok = unusable == 0 && converged && stack_max < stack_goal_bytes;
  loom::target::write0(ok ? "PASS\n" : "FAIL\n");
  return ok ? 0 : 1;
}
