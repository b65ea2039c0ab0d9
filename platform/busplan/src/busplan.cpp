// Compiles the bus plan under the firmware flags and pins the numbers the
// architecture quotes: an 8-byte classic frame takes 111..135 bit times.
#include "loom/platform/busplan/busplan.hpp"

#include "loom/platform/busplan/joint_config.hpp"

namespace loom::busplan {
static_assert(classic_frame_bits_unstuffed(8) == 111);
static_assert(classic_frame_bits_worst(8) == 135);
static_assert(classic_frame_bits_worst(0) == 55);
}  // namespace loom::busplan

namespace loom::busplan::audit {
// Non-inline use so the nm audit inspects real machine code (a plan of up to
// 8 joints on up to 4 buses).
Plan<4> plan(const RobotBusConfig<8, 4>& cfg, Scalar limit) {
  return compute_plan(cfg, limit);
}
}  // namespace loom::busplan::audit
