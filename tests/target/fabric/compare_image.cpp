// Firmware image: replays a recorded Panda fabric run (1,000 cycles of states
// recorded on the x86-64 host, embedded in flash) through the fabric on the
// Cortex-M7 and compares each acceleration with the host's. Built twice:
//   fabric_compare_image  the layer-1 fabric, panda_layer1_reference.bin
//   cubby_compare_image   the full three-layer cubby fabric (LOOM_FABRIC_CUBBY),
//                         panda_cubby_reference.bin
// Exit code 0 iff every component of every cycle is within
//   |qdd_target - qdd_host| <= tol (1 + |qdd_host|).
// Prints that worst scaled difference, the worst absolute one and the largest
// |qdd_host| (scripts/measure-single-precision reads them).
// Layer 1:
//   tol = 1e-12 for double (x86-64 SSE2 vs Cortex-M7 FPv5: different summation
//         order in Eigen's vectorised products and last-bit differences of
//         libm's exp/tanh/sin/cos, amplified by the metric solve; measured
//         worst 6e-15),
//   tol = 1e-4 for float (LOOM_SCALAR_FLOAT, preset cortex-m4f: float
//         rounding, eps 1.2e-7, amplified by the same solve; measured worst
//         5.5e-6).
// Cubby fabric: the same causes, plus the collision barriers (metric k_b/y^2,
// policy 4 alpha_b/y^9 on the wall clearance y) and the switches of layer 2
// (tanh of 20 m^-1 times a distance) that amplify a last-bit difference:
//   tol = 1e-12 for double (measured worst 4.2e-14),
//   tol = 2e-4 for float (measured worst 3.6e-5; docs/results/single-precision.md).
// No heap (poison allocator), no stdio (semihosting writes only).
#include <cmath>
#include <cstdint>
#include <cstring>

#include "control_cycle.hpp"
#include "loom/target/semihosting.hpp"

// The reference file, in flash, without a conversion step at build time.
asm(".section .rodata.loom_reference,\"a\"\n"
    ".balign 8\n"
    ".global loom_reference_begin\n"
    "loom_reference_begin:\n"
    ".incbin \"" LOOM_REFERENCE_FILE
    "\"\n"
    ".global loom_reference_end\n"
    "loom_reference_end:\n"
    ".previous\n");
extern "C" const unsigned char loom_reference_begin[], loom_reference_end[];

namespace {
#if defined(LOOM_FABRIC_CUBBY)
using FabricType = loom::firmware::PandaCubby;
#if defined(LOOM_SCALAR_FLOAT)
constexpr double tolerance = 2e-4;
#else
constexpr double tolerance = 1e-12;
#endif
#else
using FabricType = loom::firmware::PandaLayer1;
#if defined(LOOM_SCALAR_FLOAT)
constexpr double tolerance = 1e-4;
#else
constexpr double tolerance = 1e-12;
#endif
#endif
FabricType fabric;  // static: .bss/.data, constructed at startup
loom::firmware::FabricIo<FabricType> io;
}  // namespace

int main() {
  using namespace loom::firmware;
  using loom::target::write0;
  const auto bytes = static_cast<std::size_t>(loom_reference_end - loom_reference_begin);
  if (bytes != sizeof(ReferenceRecord) * reference_cycles) {
    write0("error: embedded reference has the wrong size\n");
    return 2;
  }
  double worst = 0, worst_abs = 0, largest_host = 0;
  int worst_cycle = -1, bad_status = 0;
  for (int c = 0; c < reference_cycles; ++c) {
    ReferenceRecord r;
    std::memcpy(&r, loom_reference_begin + c * sizeof r, sizeof r);
    for (int j = 0; j < panda_dof; ++j) {
      io.q(j) = static_cast<loom::Scalar>(r.q[j]);
      io.qd(j) = static_cast<loom::Scalar>(r.qd[j]);
    }
    evaluate_only(fabric, io);
    if (!loom::is_usable(io.out.status)) ++bad_status;
    for (int j = 0; j < panda_dof; ++j) {
      const double a = std::fabs(static_cast<double>(io.out.qdd(j)) - r.qdd[j]);
      const double e = a / (1.0 + std::fabs(r.qdd[j]));
      if (!(e <= worst)) worst = e, worst_cycle = c;  // also catches NaN
      if (!(a <= worst_abs)) worst_abs = a;
      if (std::fabs(r.qdd[j]) > largest_host) largest_host = std::fabs(r.qdd[j]);
    }
  }
  write0("fabric replay: ");
  loom::target::write_unsigned(reference_cycles);
  write0(" cycles, worst scaled difference to the host (x1e-15): ");
  loom::target::write_unsigned(static_cast<std::uint64_t>(worst * 1e15));
  write0(" at cycle ");
  loom::target::write_signed(worst_cycle);
  write0(", tolerance (x1e-15): ");
  loom::target::write_unsigned(static_cast<std::uint64_t>(tolerance * 1e15));
  write0(", unusable statuses: ");
  loom::target::write_unsigned(static_cast<std::uint64_t>(bad_status));
  write0("\n");
  // The same as key-value lines (scripts/measure-single-precision reads them), in units of
  // 1e-15 rad/s^2 (absolute) and 1e-15 (scaled).
  write0("qdd_max_abs_difference_e15 ");
  loom::target::write_unsigned(static_cast<std::uint64_t>(worst_abs * 1e15));
  write0("\nqdd_max_scaled_difference_e15 ");
  loom::target::write_unsigned(static_cast<std::uint64_t>(worst * 1e15));
  write0("\nqdd_host_max_abs_e15 ");
  loom::target::write_unsigned(static_cast<std::uint64_t>(largest_host * 1e15));
  write0("\n");
  const bool ok = bad_status == 0 && worst <= tolerance;
  write0(ok ? "PASS\n" : "FAIL\n");
  return ok ? 0 : 1;
}
