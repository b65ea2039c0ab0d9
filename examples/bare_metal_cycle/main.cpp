// The firmware image: runs the control cycle of control_cycle.hpp for 8 s of
// 1 ms periods from rest at (3, 0.3) m, with the position loop taken as
// ideal (the plant follows the set-point), and reports through semihosting:
// the end point, the smallest clearance to the obstacle, the largest stack a
// cycle used. Exits 0 (QEMU's exit code, through the board runtime) if the
// set-point reached the target within 1 mm, never touched the obstacle, every
// cycle was usable and a cycle used less than 8 KiB of stack.
#include "control_cycle.hpp"
#include "loom/target/semihosting.hpp"
#include "loom/target/stack_paint.hpp"

namespace {
// Static storage: the Model is built once by the start-up code (static
// constructors), the Data lives in .bss. Nothing is allocated after that,
// and the poison allocator (loom::no_heap) makes sure nothing is before.
const example::Model model{};
example::Data data{};

void report(const char* key, loom::Scalar value, loom::Scalar unit_per_count) {
  const long long counts = static_cast<long long>(value / unit_per_count);
  loom::target::write0(key);
  loom::target::write0(" ");
  loom::target::write_signed(counts);
  loom::target::write0("\n");
}
}  // namespace

int main() {
  using loom::Scalar;
  data.q_desired = loom::Vec<2>(Scalar(3), Scalar(0.3));
  data.qd_desired.setZero();
  Scalar min_clearance = Scalar(1e9);
  std::size_t stack_max = 0;
  int unusable = 0;
  for (int cycle = 0; cycle < 8000; ++cycle) {
    const auto paint = loom::target::paint_stack();
    const loom::Status status = example::control_cycle(model, data);
    const std::size_t stack = loom::target::stack_used_since(paint);
    stack_max = stack > stack_max ? stack : stack_max;
    if (!loom::is_usable(status)) ++unusable;
    const Scalar clearance = (data.q_desired - model.scene.obstacle_center).norm() - model.scene.obstacle_radius;
    min_clearance = clearance < min_clearance ? clearance : min_clearance;
  }
  const Scalar error = (data.q_desired - model.scene.target).norm();
  report("final_error_um", error, Scalar(1e-6));
  report("min_clearance_mm", min_clearance, Scalar(1e-3));
  report("unusable_cycles", Scalar(unusable), Scalar(1));
  report("stack_bytes", Scalar(stack_max), Scalar(1));
  const bool pass = error < Scalar(1e-3) && min_clearance > 0 && unusable == 0 && stack_max < 8 * 1024;
  loom::target::write0(pass ? "PASS\n" : "FAIL\n");
  return pass ? 0 : 1;
}
