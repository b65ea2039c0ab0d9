// libFuzzer target: every CiA 301 decoder and consumer on arbitrary frames.
// Accepted frames must be well formed, and re-encoding what was decoded must
// give the same bytes for the canonical frame kinds.
#include <array>
#include <cstddef>
#include <cstdint>

#include "fuzz_frame.hpp"
#include "loom/platform/canopen/emcy.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/pdo.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sdo_sequence.hpp"
#include "loom/platform/canopen/sync.hpp"

using namespace loom;
using namespace loom::canopen;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::size_t used = 0;
  const can::Frame f = fuzz::frame_from_bytes(data, size, used);
  if (used == 0) return 0;

  NmtRequest nmt;
  if (decode_nmt(f, nmt) == FrameStatus::ok) {
    fuzz::require_sane_accept(f);
    fuzz::require(can::same_on_wire(encode_nmt(nmt.command, nmt.node), f));
  }
  Heartbeat hb;
  if (decode_heartbeat(f, hb) == FrameStatus::ok) {
    fuzz::require_sane_accept(f);
    fuzz::require(can::same_on_wire(encode_heartbeat(hb.node, hb.state), f));
  }
  SyncMessage sm;
  if (decode_sync(f, sm) == FrameStatus::ok) {
    fuzz::require_sane_accept(f);
    fuzz::require(can::same_on_wire(sm.has_counter ? encode_sync(sm.counter) : encode_sync(), f));
  }
  EmcyMessage em;
  if (decode_emcy(f, em) == FrameStatus::ok) {
    fuzz::require_sane_accept(f);
    fuzz::require(can::same_on_wire(encode_emcy(em), f));
  }
  const std::uint8_t node = static_cast<std::uint8_t>(f.id & 0x7F);
  SdoResponse rsp;
  if (decode_sdo_response(f, node, rsp) == FrameStatus::ok) {
    fuzz::require_sane_accept(f);
    fuzz::require(f.len == 8);
    fuzz::require(rsp.size <= 4);
  }
  SdoRequest req;
  if (decode_sdo_request(f, node, req) == FrameStatus::ok) {
    fuzz::require_sane_accept(f);
    if (req.kind == SdoRequestKind::upload)
      fuzz::require(can::same_on_wire(encode_sdo_upload_request(node, req.address), f) ||
                    f.data[4] | f.data[5] | f.data[6] | f.data[7]);
  }
  // Stateful consumers: never crash, every frame counted exactly once.
  static HeartbeatConsumer<4> hc;
  static EmcyConsumer<4> ec;
  static SdoClient<4> sc;
  static bool init = false;
  if (!init) {
    for (std::uint8_t n = 1; n <= 4; ++n) {
      hc.add_node(n, 1000, 0);
      ec.add_node(n);
      sc.add_node(n);
    }
    init = true;
  }
  const std::uint32_t before = sc.counters().rejected() + sc.counters().count(FrameStatus::ok);
  can::Frame r;
  const auto sdo_node = static_cast<std::uint8_t>(1 + (f.data[0] & 3));
  // Either status (started or busy; the frame's verdict) is what the counters check below.
  (void)sc.start_upload(sdo_node, {static_cast<std::uint16_t>(f.data[1] << 8 | f.data[2]), f.data[3]}, 0, 10, r);
  (void)sc.on_frame(f, 5);
  sc.update(f.data[4]);
  fuzz::require(sc.counters().rejected() + sc.counters().count(FrameStatus::ok) == before + 1);
  // A retry re-sends exactly the timed-out request, one attempt more (saturating).
  if (const SdoTransfer* t = sc.transfer(sdo_node);
      t->state == SdoTransferState::timed_out && (f.data[6] & 1)) {
    const std::uint8_t attempts = t->attempts;
    fuzz::require(sc.retry(sdo_node, f.data[4], r) == SdoStartStatus::started);
    fuzz::require(can::same_on_wire(r, encode_sdo_upload_request(sdo_node, t->address)));
    fuzz::require(t->state == SdoTransferState::in_progress);
    fuzz::require(t->attempts == attempts + 1 || attempts == UINT8_MAX);
  }
  // Any verdict is fine on arbitrary input: what is checked is that nothing crashes or reads out of bounds.
  (void)hc.on_frame(f, 1);
  hc.update(f.data[5]);
  (void)ec.on_frame(f, 1);
  // PDO with an odd mapping, classic and FD.
  PdoMapping<6> m;
  fuzz::require(m.add(0x2000, 1, 1) == PdoMappingStatus::ok);
  fuzz::require(m.add(0x2000, 2, 12) == PdoMappingStatus::ok);
  fuzz::require(m.add(0x2000, 3, 3) == PdoMappingStatus::ok);
  fuzz::require(m.add(0x2000, 4, 17) == PdoMappingStatus::ok);
  m.fd = f.esi;  // vary the kind with the input
  std::array<std::uint64_t, 6> values{};
  if (decode_pdo(f, f.id, m, values) == FrameStatus::ok) {
    fuzz::require_sane_accept(f, m.fd);
    can::Frame again;
    fuzz::require(encode_pdo(f.id, m, std::span<const std::uint64_t>(values.data(), m.count), again) ==
                  FrameStatus::ok);
    for (std::size_t i = 0; i < m.count; ++i) {
      std::array<std::uint64_t, 6> back{};
      fuzz::require(decode_pdo(again, f.id, m, back) == FrameStatus::ok);
      fuzz::require(back[i] == values[i]);
    }
  }
  return 0;
}
