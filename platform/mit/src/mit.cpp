// Compiles the MIT-mode headers under the firmware flags.
#include "loom/platform/mit/actuator_group.hpp"
#include "loom/platform/mit/mit.hpp"

namespace loom::mit {
static_assert(encode_special(1, SpecialCommand::enter_motor_mode).data[7] == 0xFC);
static_assert(pack_command(1, RawCommand{0x1234, 0xABC, 0xDEF, 0x123, 0x456}).data[3] == 0xCD);
// Every member of the actuator group compiled under the firmware flags (and inspected by the nm audit).
template class ActuatorGroup<8, 4>;
}  // namespace loom::mit

namespace loom::mit::audit {
// Non-inline uses of the codec so the nm audit inspects real machine code.
EncodeStatus command(std::uint8_t id, Model m, const Command& c, can::Frame& out) {
  return encode_command(id, ranges(m), c, out);
}
FrameStatus reply(const can::Frame& f, std::uint8_t id, Model m, Reply& out) {
  return decode_reply(f, 0, id, ranges(m), out);
}
}  // namespace loom::mit::audit
