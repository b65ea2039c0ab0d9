// Compiles every cia402 header under the firmware flags.
#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/cia402/drive_config.hpp"
#include "loom/platform/cia402/drive_group.hpp"
#include "loom/platform/cia402/drive_state_machine.hpp"
#include "loom/platform/cia402/objects.hpp"
#include "loom/platform/cia402/startup.hpp"
#include "loom/platform/cia402/statusword.hpp"

namespace loom::cia402 {
static_assert(decode_state(0x0027) == DriveState::operation_enabled);
static_assert(decode_state(0x0060) == DriveState::switch_on_disabled);
static_assert(interpolation_period_for(1000).value == 1 && interpolation_period_for(1000).exponent == -3);
static_assert(interpolation_period_for(250).value == 25 && interpolation_period_for(250).exponent == -5);
static_assert(command_mapping(DriveConfig{}).byte_length() == 6);
// Every member of the drive group compiled under the firmware flags (and inspected by the nm audit).
template class DriveGroup<8, 4>;
}  // namespace loom::cia402

namespace loom::cia402::audit {
// One master cycle as real (non-inline) code, so the nm audit of this library
// inspects the machine code of the cyclic path, not an empty archive.
std::uint16_t master_cycle(DriveStateMachine& machine, const DriveConfig& cfg, const can::Frame& feedback,
                           std::uint64_t now_ns, Scalar setpoint, JointFeedback& fb, can::Frame& command) {
  if (decode_feedback(cfg, feedback, now_ns, fb) == canopen::FrameStatus::ok && fb.has_status_position)
    machine.on_statusword(fb.statusword, now_ns);
  const std::uint16_t cw = machine.controlword(now_ns);
  // A set-point that cannot be scaled leaves `command` empty (len 0): the caller sends nothing.
  (void)encode_command(cfg, cw, setpoint, command);
  return cw;
}
StartupWrites startup(const DriveConfig& cfg) {
  return make_startup_writes(cfg);
}
}  // namespace loom::cia402::audit
