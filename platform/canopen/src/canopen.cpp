// Compiles every canopen header under the firmware flags and pins a few
// wire facts at compile time (the full golden tests are in tests/platform/canopen).
#include "loom/platform/canopen/cob_id.hpp"
#include "loom/platform/canopen/dcf.hpp"
#include "loom/platform/canopen/emcy.hpp"
#include "loom/platform/canopen/frame_status.hpp"
#include "loom/platform/canopen/identity.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/pdo.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sdo_sequence.hpp"
#include "loom/platform/canopen/sync.hpp"

namespace loom::canopen {
static_assert(sdo_download_cs_for_size(1) == 0x2F && sdo_download_cs_for_size(4) == 0x23);
static_assert(sdo_upload_cs_for_size(1) == 0x4F && sdo_upload_cs_for_size(4) == 0x43);
static_assert(classify_cob_id(0x581).function == CobFunction::sdo_response &&
              classify_cob_id(0x581).node == 1);
static_assert(encode_nmt(NmtCommand::start_remote_node, 0).len == 2);
// Explicit instantiations so the templates are compiled (and audited with nm) here too.
template class HeartbeatConsumer<8>;
template class EmcyConsumer<8>;
template class SdoClient<8>;
template class SdoSequence<32>;
}  // namespace loom::canopen
