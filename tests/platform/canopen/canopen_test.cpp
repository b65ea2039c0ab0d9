// Golden frames (byte for byte) and consumer behaviour of the CiA 301 subset.
#include <doctest/doctest.h>

#include <array>
#include <cstdint>
#include <string_view>

#include "loom/platform/canopen/cob_id.hpp"
#include "loom/platform/canopen/dcf.hpp"
#include "loom/platform/canopen/identity.hpp"
#include "loom/platform/canopen/emcy.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/pdo.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sdo_sequence.hpp"
#include "loom/platform/canopen/sync.hpp"

using namespace loom;
using namespace loom::canopen;
using can::make_frame;
using can::same_on_wire;

namespace {
constexpr std::uint64_t ms = 1'000'000;
}

TEST_CASE("COB-IDs follow the CiA 301 predefined connection set") {
  CHECK(tpdo_cob_id(1, 5) == 0x185);
  CHECK(tpdo_cob_id(2, 5) == 0x285);
  CHECK(tpdo_cob_id(3, 5) == 0x385);
  CHECK(tpdo_cob_id(4, 5) == 0x485);
  CHECK(rpdo_cob_id(1, 5) == 0x205);
  CHECK(rpdo_cob_id(2, 5) == 0x305);
  CHECK(rpdo_cob_id(3, 5) == 0x405);
  CHECK(rpdo_cob_id(4, 5) == 0x505);
  CHECK(tpdo_cob_id(5, 5) == 0);
  CHECK(sdo_response_cob_id(127) == 0x5FF);
  CHECK(sdo_request_cob_id(1) == 0x601);
  CHECK(heartbeat_cob_id(3) == 0x703);
  CHECK(emcy_cob_id(3) == 0x083);
  CHECK(classify_cob_id(0x080).function == CobFunction::sync);
  CHECK(classify_cob_id(0x081).function == CobFunction::emcy);
  CHECK(classify_cob_id(0x000).function == CobFunction::nmt);
  CHECK(classify_cob_id(0x700).function == CobFunction::unknown);  // node 0 heartbeat does not exist
  CHECK(classify_cob_id(0x7E5).function == CobFunction::unknown);  // LSS range, not handled
  CHECK(classify_cob_id(0x4FF).function == CobFunction::tpdo4);
  CHECK(classify_cob_id(0x4FF).node == 127);
}

TEST_CASE("NMT golden frames for every command, node 0 addressing all") {
  CHECK(same_on_wire(encode_nmt(NmtCommand::start_remote_node, 0), make_frame(0x000, {0x01, 0x00})));
  CHECK(same_on_wire(encode_nmt(NmtCommand::stop_remote_node, 3), make_frame(0x000, {0x02, 0x03})));
  CHECK(same_on_wire(encode_nmt(NmtCommand::enter_pre_operational, 127), make_frame(0x000, {0x80, 0x7F})));
  CHECK(same_on_wire(encode_nmt(NmtCommand::reset_node, 1), make_frame(0x000, {0x81, 0x01})));
  CHECK(same_on_wire(encode_nmt(NmtCommand::reset_communication, 2), make_frame(0x000, {0x82, 0x02})));
  NmtRequest r;
  REQUIRE(decode_nmt(encode_nmt(NmtCommand::start_remote_node, 0), r) == FrameStatus::ok);
  CHECK(r.addresses(5));
  REQUIRE(decode_nmt(encode_nmt(NmtCommand::reset_node, 4), r) == FrameStatus::ok);
  CHECK(r.command == NmtCommand::reset_node);
  CHECK(r.addresses(4));
  CHECK_FALSE(r.addresses(5));
}

TEST_CASE("NMT decoder rejects every malformed frame with its status") {
  NmtRequest r;
  CHECK(decode_nmt(make_frame(0x000, {0x01}), r) == FrameStatus::wrong_length);
  CHECK(decode_nmt(make_frame(0x000, {0x01, 0x00, 0x00}), r) == FrameStatus::wrong_length);
  CHECK(decode_nmt(make_frame(0x001, {0x01, 0x00}), r) == FrameStatus::unexpected_id);
  CHECK(decode_nmt(make_frame(0x000, {0x03, 0x00}), r) == FrameStatus::unknown_command);
  CHECK(decode_nmt(make_frame(0x000, {0x01, 0x80}), r) == FrameStatus::node_mismatch);
  auto rtr = make_frame(0x000, {0x01, 0x00});
  rtr.rtr = true;
  CHECK(decode_nmt(rtr, r) == FrameStatus::rtr);
  auto ext = make_frame(0x000, {0x01, 0x00}, true);
  CHECK(decode_nmt(ext, r) == FrameStatus::extended_id);
  auto fd = make_frame(0x000, {0x01, 0x00});
  fd.fd = true;
  CHECK(decode_nmt(fd, r) == FrameStatus::fd_not_expected);
  auto bad = make_frame(0x000, {0x01, 0x00});
  bad.len = 9;  // classic frame longer than 8 bytes: not well formed
  CHECK(decode_nmt(bad, r) == FrameStatus::malformed);
}

TEST_CASE("SYNC golden frames without and with the counter, which wraps at the overflow value") {
  SyncProducer plain;
  CHECK(same_on_wire(plain.next(), make_frame(0x080, {})));
  CHECK_FALSE(plain.has_counter());
  SyncProducer counted(3);
  CHECK(same_on_wire(counted.next(), make_frame(0x080, {0x01})));
  CHECK(same_on_wire(counted.next(), make_frame(0x080, {0x02})));
  CHECK(same_on_wire(counted.next(), make_frame(0x080, {0x03})));
  CHECK(same_on_wire(counted.next(), make_frame(0x080, {0x01})));
  CHECK(counted.produced() == 4);
  SyncProducer clamped(250);  // 0x1019 allows 2..240
  for (int i = 0; i < 240; ++i) clamped.next();
  CHECK(same_on_wire(clamped.next(), make_frame(0x080, {0x01})));
  SyncMessage m;
  CHECK(decode_sync(make_frame(0x080, {}), m) == FrameStatus::ok);
  CHECK_FALSE(m.has_counter);
  CHECK(decode_sync(make_frame(0x080, {7}), m) == FrameStatus::ok);
  CHECK(m.counter == 7);
  CHECK(decode_sync(make_frame(0x080, {0}), m) == FrameStatus::unknown_command);
  CHECK(decode_sync(make_frame(0x080, {1, 2}), m) == FrameStatus::wrong_length);
  CHECK(decode_sync(make_frame(0x081, {}), m) == FrameStatus::unexpected_id);
}

TEST_CASE("SyncProducer::upcoming is the counter the next SYNC carries, 0 without a counter") {
  SyncProducer plain;
  CHECK(plain.upcoming() == 0);
  SyncProducer counted(3);
  for (int i = 0; i < 7; ++i) {
    const std::uint8_t announced = counted.upcoming();
    const can::Frame f = counted.next();
    REQUIRE(f.len == 1);
    CHECK(f.data[0] == announced);
  }
  CHECK(counted.upcoming() == 2);  // 1 2 3 1 2 3 1, then 2
  counted.reset();
  CHECK(counted.upcoming() == 1);
  CHECK(counted.overflow() == 3);
}

TEST_CASE("heartbeat golden frames and decoding of every NMT state") {
  CHECK(same_on_wire(encode_heartbeat(5, NmtState::boot_up), make_frame(0x705, {0x00})));
  CHECK(same_on_wire(encode_heartbeat(5, NmtState::stopped), make_frame(0x705, {0x04})));
  CHECK(same_on_wire(encode_heartbeat(5, NmtState::operational), make_frame(0x705, {0x05})));
  CHECK(same_on_wire(encode_heartbeat(5, NmtState::pre_operational), make_frame(0x705, {0x7F})));
  Heartbeat hb;
  CHECK(decode_heartbeat(make_frame(0x77F, {0x05}), hb) == FrameStatus::ok);
  CHECK(hb.node == 127);
  CHECK(hb.state == NmtState::operational);
  CHECK(decode_heartbeat(make_frame(0x705, {0x85}), hb) == FrameStatus::unknown_command);  // toggle bit set
  CHECK(decode_heartbeat(make_frame(0x705, {}), hb) == FrameStatus::wrong_length);
  CHECK(decode_heartbeat(make_frame(0x705, {5, 0}), hb) == FrameStatus::wrong_length);
  CHECK(decode_heartbeat(make_frame(0x605, {5}), hb) == FrameStatus::unexpected_id);
}

TEST_CASE("heartbeat consumer times out each node on its own timeout and recovers on the next heartbeat") {
  HeartbeatConsumer<2> hc;
  REQUIRE(hc.add_node(1, 100 * ms, 0));
  REQUIRE(hc.add_node(2, 300 * ms, 0));
  CHECK_FALSE(hc.add_node(3, 100 * ms, 0));  // full: says so
  CHECK_FALSE(hc.add_node(1, 100 * ms, 0));
  CHECK(hc.health(1)->liveness == Liveness::waiting);
  CHECK(hc.on_frame(encode_heartbeat(1, NmtState::boot_up), 10 * ms) == FrameStatus::ok);
  CHECK(hc.on_frame(encode_heartbeat(2, NmtState::pre_operational), 10 * ms) == FrameStatus::ok);
  CHECK(hc.on_frame(encode_heartbeat(9, NmtState::operational), 10 * ms) == FrameStatus::node_mismatch);
  CHECK(hc.all_alive());
  CHECK(hc.update(110 * ms) == 0);  // exactly at the timeout: still alive
  CHECK(hc.update(111 * ms) == 1);
  CHECK(hc.health(1)->liveness == Liveness::timed_out);
  CHECK(hc.health(2)->liveness == Liveness::alive);
  CHECK(hc.update(311 * ms) == 2);
  CHECK(hc.health(1)->timeouts == 1);  // counted once, not per update
  CHECK(hc.on_frame(encode_heartbeat(1, NmtState::operational), 320 * ms) == FrameStatus::ok);
  CHECK(hc.health(1)->liveness == Liveness::alive);
  CHECK(hc.health(1)->state == NmtState::operational);
  CHECK(hc.health(1)->boot_ups == 1);
  CHECK(hc.counters().count(FrameStatus::node_mismatch) == 1);
  // A node that never sends anything times out from when monitoring started.
  HeartbeatConsumer<1> silent;
  silent.add_node(4, 50 * ms, 1000 * ms);
  CHECK(silent.update(1050 * ms) == 0);
  CHECK(silent.update(1051 * ms) == 1);
  CHECK_FALSE(silent.health(4)->seen);
}

namespace {
/// What a BootUpSequence step sent: (node, frame) pairs.
struct SentResets {
  std::array<can::Frame, 8> frames{};
  std::array<std::uint8_t, 8> nodes{};
  std::size_t count = 0;
  auto sink() {
    return [this](std::uint8_t node, const can::Frame& f) {
      if (count < frames.size()) {
        nodes[count] = node;
        frames[count++] = f;
      }
    };
  }
};
Heartbeat boot_up(std::uint8_t node) {
  return Heartbeat{node, NmtState::boot_up};
}
}  // namespace

TEST_CASE("boot-up sequence: one reset to all nodes, done once every boot-up came after it") {
  BootUpSequence<2> b(NmtCommand::reset_communication, 100 * ms, 2);
  REQUIRE(b.add_node(1));
  REQUIRE(b.add_node(2));
  CHECK_FALSE(b.on_heartbeat(boot_up(2)));  // before the reset: not its answer
  SentResets s;
  CHECK(b.step(0, s.sink()) == BootUpStatus::waiting);
  REQUIRE(s.count == 1);
  CHECK(s.nodes[0] == nmt_all_nodes);
  CHECK(same_on_wire(s.frames[0], make_frame(0x000, {0x82, 0x00})));  // reset communication, all nodes
  CHECK(b.node(1)->resets == 1);
  CHECK(b.node(2)->resets == 1);
  CHECK(b.on_heartbeat(boot_up(1)));
  CHECK(b.step(50 * ms, s.sink()) == BootUpStatus::waiting);
  CHECK(s.count == 1);
  CHECK(b.on_heartbeat(boot_up(2)));
  CHECK(b.step(51 * ms, s.sink()) == BootUpStatus::done);
  CHECK(b.retries() == 0);
}

TEST_CASE(
    "boot-up sequence without the broadcast: an addressed reset per node, done once every boot-up came") {
  BootUpSequence<3> b(NmtCommand::reset_communication, 100 * ms, 2, false);
  REQUIRE(b.add_node(1));
  REQUIRE(b.add_node(2));
  CHECK_FALSE(b.add_node(2));  // already watched
  CHECK_FALSE(b.add_node(0));  // not a node ID
  CHECK_FALSE(b.add_node(128));
  CHECK(b.status() == BootUpStatus::idle);
  // A boot-up before any reset (a power-on boot-up still queued) says nothing about the reset.
  CHECK_FALSE(b.on_heartbeat(boot_up(1)));
  CHECK(b.node(1)->ignored_boot_ups == 1);
  SentResets s;
  CHECK(b.step(0, s.sink()) == BootUpStatus::waiting);
  REQUIRE(s.count == 2);
  CHECK(same_on_wire(s.frames[0], make_frame(0x000, {0x82, 0x01})));  // reset communication, node 1
  CHECK(same_on_wire(s.frames[1], make_frame(0x000, {0x82, 0x02})));
  CHECK(s.nodes[1] == 2);
  CHECK_FALSE(b.add_node(3));  // started: the node list is fixed
  // Heartbeats that are not boot-ups, and boot-ups of nodes not watched, do not count.
  CHECK_FALSE(b.on_heartbeat(Heartbeat{1, NmtState::pre_operational}));
  CHECK_FALSE(b.on_heartbeat(boot_up(9)));
  CHECK(b.on_heartbeat(boot_up(1)));
  CHECK_FALSE(b.on_heartbeat(boot_up(1)));  // a repeat
  CHECK(b.step(1 * ms, s.sink()) == BootUpStatus::waiting);
  CHECK(s.count == 2);  // nothing due
  CHECK(b.on_heartbeat(boot_up(2)));
  CHECK(b.step(2 * ms, s.sink()) == BootUpStatus::done);
  CHECK(b.retries() == 0);
  CHECK(b.node(1)->resets == 1);
  CHECK(b.step(500 * ms, s.sink()) == BootUpStatus::done);  // stays done, sends nothing
  CHECK(s.count == 2);
}

TEST_CASE("boot-up sequence: a node without boot-up gets its reset again, addressed, after the timeout") {
  BootUpSequence<2> b(NmtCommand::reset_node, 100 * ms, 2);
  REQUIRE(b.add_node(4));
  REQUIRE(b.add_node(5));
  SentResets s;
  CHECK(b.step(0, s.sink()) == BootUpStatus::waiting);
  REQUIRE(s.count == 1);
  CHECK(same_on_wire(s.frames[0], make_frame(0x000, {0x81, 0x00})));  // reset node, all nodes
  CHECK(b.on_heartbeat(boot_up(4)));                                  // node 5's reset or boot-up lost
  CHECK(b.step(100 * ms, s.sink()) == BootUpStatus::waiting);         // exactly at the timeout: not yet
  CHECK(s.count == 1);
  CHECK(b.step(101 * ms, s.sink()) == BootUpStatus::waiting);
  REQUIRE(s.count == 2);
  CHECK(s.nodes[1] == 5);
  CHECK(same_on_wire(s.frames[1], make_frame(0x000, {0x81, 0x05})));  // to node 5 only
  CHECK(b.retries() == 1);
  CHECK(b.on_heartbeat(boot_up(5)));
  CHECK(b.step(102 * ms, s.sink()) == BootUpStatus::done);
  CHECK(b.node(5)->resets == 2);
  CHECK(b.node(4)->resets == 1);
  CHECK(b.failed_node() == 0);
}

TEST_CASE("boot-up sequence: a silent node fails after 1 + max_retries resets, each a full timeout apart") {
  BootUpSequence<1> b(NmtCommand::reset_communication, 100 * ms, nmt_reset_max_retries);
  REQUIRE(b.add_node(7));
  SentResets s;
  std::uint64_t failed_at = 0;
  std::size_t sent = 0;
  for (std::uint64_t t = 0; t <= 1000 * ms; t += ms) {
    s.count = 0;
    if (b.step(t, s.sink()) == BootUpStatus::failed) {
      failed_at = t;
      break;
    }
    sent += s.count;
  }
  CHECK(sent == 1u + nmt_reset_max_retries);
  CHECK(b.retries() == nmt_reset_max_retries);
  CHECK(b.failed_node() == 7);
  CHECK(b.failed_attempts() == 1 + nmt_reset_max_retries);
  // Resets at 0, 101, 202, ... ms (each due 1 ms past its timeout), the failure 101 ms after the last.
  CHECK(failed_at == (1u + nmt_reset_max_retries) * 101 * ms);
  // A boot-up after the failure changes nothing.
  b.on_heartbeat(boot_up(7));
  CHECK(b.step(failed_at + ms, s.sink()) == BootUpStatus::failed);
  // The documented defaults: the start-up gives up inside the former single 2 s wait.
  static_assert((1u + nmt_reset_max_retries) * boot_up_timeout_ns <= 2'000'000'000u);
}

TEST_CASE("EMCY golden frame, decode and the consumer's active-error flag") {
  EmcyMessage m{3, 0x2310, 0x03, {0xDE, 0xAD, 0xBE, 0xEF, 0x01}};
  CHECK(same_on_wire(encode_emcy(m), make_frame(0x083, {0x10, 0x23, 0x03, 0xDE, 0xAD, 0xBE, 0xEF, 0x01})));
  EmcyMessage d;
  REQUIRE(decode_emcy(encode_emcy(m), d) == FrameStatus::ok);
  CHECK(d.node == 3);
  CHECK(d.error_code == 0x2310);
  CHECK(d.error_register == 0x03);
  CHECK(d.vendor[4] == 0x01);
  CHECK(std::string_view(emcy_error_class(0x2310)) == "current");
  CHECK(decode_emcy(make_frame(0x080, {0, 0, 0, 0, 0, 0, 0, 0}), d) ==
        FrameStatus::unexpected_id);  // SYNC id
  CHECK(decode_emcy(make_frame(0x083, {0x10, 0x23, 0x03}), d) == FrameStatus::wrong_length);
  EmcyConsumer<2> ec;
  REQUIRE(ec.add_node(3));
  CHECK(ec.on_frame(encode_emcy(m), 5 * ms) == FrameStatus::ok);
  CHECK(ec.any_active());
  CHECK(ec.record(3)->latest.error_code == 0x2310);
  CHECK(ec.on_frame(encode_emcy(EmcyMessage{3, 0x0000, 0x00, {}}), 6 * ms) == FrameStatus::ok);
  CHECK_FALSE(ec.any_active());  // error reset clears it
  CHECK(ec.record(3)->count == 2);
  // An error reset whose register still shows an error: one error gone, another remains.
  CHECK(ec.on_frame(encode_emcy(EmcyMessage{3, 0x8210, 0x11, {}}), 7 * ms) == FrameStatus::ok);
  CHECK(ec.on_frame(encode_emcy(EmcyMessage{3, 0x0000, 0x21, {}}), 8 * ms) == FrameStatus::ok);
  CHECK(ec.any_active());
  CHECK(ec.on_frame(encode_emcy(EmcyMessage{3, 0x0000, 0x00, {}}), 9 * ms) == FrameStatus::ok);
  CHECK_FALSE(ec.any_active());
  CHECK(ec.on_frame(encode_emcy(EmcyMessage{4, 0x1000, 0x01, {}}), 7 * ms) == FrameStatus::node_mismatch);
}

TEST_CASE("SDO client golden frames: every download size, upload, abort") {
  const ObjectAddress hb{0x1017, 0};
  CHECK(same_on_wire(encode_sdo_download_request(2, {0x6060, 0}, 0x08, 1),
                     make_frame(0x602, {0x2F, 0x60, 0x60, 0x00, 0x08, 0x00, 0x00, 0x00})));
  CHECK(same_on_wire(encode_sdo_download_request(2, hb, 0x0014, 2),
                     make_frame(0x602, {0x2B, 0x17, 0x10, 0x00, 0x14, 0x00, 0x00, 0x00})));
  CHECK(same_on_wire(encode_sdo_download_request(2, {0x2000, 3}, 0xFFABCDEF, 3),
                     make_frame(0x602, {0x27, 0x00, 0x20, 0x03, 0xEF, 0xCD, 0xAB, 0x00})));
  CHECK(same_on_wire(encode_sdo_download_request(2, {0x1600, 1}, 0x607A0020, 4),
                     make_frame(0x602, {0x23, 0x00, 0x16, 0x01, 0x20, 0x00, 0x7A, 0x60})));
  CHECK(same_on_wire(encode_sdo_upload_request(2, {0x6041, 0}),
                     make_frame(0x602, {0x40, 0x41, 0x60, 0x00, 0x00, 0x00, 0x00, 0x00})));
  CHECK(same_on_wire(encode_sdo_abort(2, {0x6041, 0}, sdo_abort::protocol_timed_out),
                     make_frame(0x602, {0x80, 0x41, 0x60, 0x00, 0x00, 0x00, 0x04, 0x05})));
  CHECK(encode_sdo_download_request(2, hb, 0, 5).len == 0);  // invalid size: no frame
  CHECK(encode_sdo_download_request(0, hb, 0, 1).len == 0);  // invalid node
}

TEST_CASE("SDO server golden frames: download confirm, every upload size, size not indicated, abort") {
  CHECK(same_on_wire(encode_sdo_download_response(2, {0x1017, 0}),
                     make_frame(0x582, {0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0})));
  CHECK(same_on_wire(encode_sdo_upload_response(2, {0x6061, 0}, 0x08, 1),
                     make_frame(0x582, {0x4F, 0x61, 0x60, 0x00, 0x08, 0, 0, 0})));
  CHECK(same_on_wire(encode_sdo_upload_response(2, {0x6041, 0}, 0x0237, 2),
                     make_frame(0x582, {0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0, 0})));
  CHECK(same_on_wire(encode_sdo_upload_response(2, {0x2000, 1}, 0x00123456, 3),
                     make_frame(0x582, {0x47, 0x00, 0x20, 0x01, 0x56, 0x34, 0x12, 0})));
  CHECK(same_on_wire(encode_sdo_upload_response(2, {0x6064, 0}, 0xFFFFFF38, 4),
                     make_frame(0x582, {0x43, 0x64, 0x60, 0x00, 0x38, 0xFF, 0xFF, 0xFF})));
  CHECK(same_on_wire(encode_sdo_upload_response(2, {0x6064, 0}, 0x01020304, 0),
                     make_frame(0x582, {0x42, 0x64, 0x60, 0x00, 0x04, 0x03, 0x02, 0x01})));
  CHECK(same_on_wire(
      encode_sdo_abort(2, {0x6099, 0}, sdo_abort::object_does_not_exist, SdoDirection::server_to_client),
      make_frame(0x582, {0x80, 0x99, 0x60, 0x00, 0x00, 0x00, 0x02, 0x06})));
}

TEST_CASE("SDO request and response decoders round-trip every command and decode abort codes") {
  SdoRequest q;
  for (std::uint8_t size = 1; size <= 4; ++size) {
    REQUIRE(decode_sdo_request(encode_sdo_download_request(9, {0x2001, 7}, 0xA1B2C3D4, size), 9, q) ==
            FrameStatus::ok);
    CHECK(q.kind == SdoRequestKind::download);
    CHECK(q.size == size);
    CHECK(q.address == ObjectAddress{0x2001, 7});
    CHECK(q.value == (size == 4 ? 0xA1B2C3D4u : (0xA1B2C3D4u & ((1u << (8 * size)) - 1))));
  }
  REQUIRE(decode_sdo_request(encode_sdo_upload_request(9, {0x6041, 0}), 9, q) == FrameStatus::ok);
  CHECK(q.kind == SdoRequestKind::upload);
  CHECK(decode_sdo_request(encode_sdo_upload_request(9, {0x6041, 0}), 8, q) == FrameStatus::node_mismatch);
  SdoResponse r;
  REQUIRE(decode_sdo_response(encode_sdo_abort(9, {0x6060, 0}, 0x06090030, SdoDirection::server_to_client), 9,
                              r) == FrameStatus::ok);
  CHECK(r.kind == SdoResponseKind::abort);
  CHECK(r.value == 0x06090030);
  CHECK(std::string_view(sdo_abort_description(r.value)) == "invalid value for parameter");
  CHECK(std::string_view(sdo_abort_description(0x12345678)) == "unknown abort code");
  CHECK(decode_sdo_response(make_frame(0x589, {0x41, 0, 0x20, 0, 10, 0, 0, 0}), 9, r) ==
        FrameStatus::unsupported);
  CHECK(decode_sdo_response(make_frame(0x589, {0xE0, 0, 0x20, 0, 0, 0, 0, 0}), 9, r) ==
        FrameStatus::unknown_command);
  CHECK(decode_sdo_response(make_frame(0x589, {0x60, 0, 0x20, 0}), 9, r) == FrameStatus::wrong_length);
  CHECK(decode_sdo_response(make_frame(0x609, {0x60, 0, 0x20, 0, 0, 0, 0, 0}), 9, r) ==
        FrameStatus::unexpected_id);
}

TEST_CASE(
    "SDO client: one transfer per node, success, abort, timeout, unrequested and mismatched responses") {
  SdoClient<2> c;
  REQUIRE(c.add_node(1));
  REQUIRE(c.add_node(2));
  CHECK_FALSE(c.add_node(3));
  can::Frame req;
  REQUIRE(c.start_download(1, {0x6060, 0}, 8, 1, 0, 10 * ms, req) == SdoStartStatus::started);
  CHECK(same_on_wire(req, encode_sdo_download_request(1, {0x6060, 0}, 8, 1)));
  CHECK(c.start_download(1, {0x6060, 0}, 8, 1, 0, 10 * ms, req) == SdoStartStatus::busy);
  CHECK(c.start_upload(3, {0x6041, 0}, 0, 10 * ms, req) == SdoStartStatus::unknown_node);
  CHECK(c.start_download(2, {0x6041, 0}, 0, 5, 0, 10 * ms, req) == SdoStartStatus::invalid_argument);
  // Response from node 2, which has nothing in progress.
  CHECK(c.on_frame(encode_sdo_download_response(2, {0x6060, 0}), 1 * ms) == FrameStatus::not_requested);
  // Response to the wrong object.
  CHECK(c.on_frame(encode_sdo_download_response(1, {0x6061, 0}), 1 * ms) ==
        FrameStatus::multiplexer_mismatch);
  // Upload data where a download confirm is due.
  CHECK(c.on_frame(encode_sdo_upload_response(1, {0x6060, 0}, 8, 1), 1 * ms) == FrameStatus::unknown_command);
  CHECK(c.transfer(1)->state == SdoTransferState::in_progress);
  CHECK(c.on_frame(encode_sdo_download_response(1, {0x6060, 0}), 2 * ms) == FrameStatus::ok);
  CHECK(c.transfer(1)->state == SdoTransferState::succeeded);
  CHECK(c.on_frame(encode_sdo_download_response(1, {0x6060, 0}), 2 * ms) == FrameStatus::not_requested);
  c.clear(1);
  CHECK(c.transfer(1)->state == SdoTransferState::idle);
  // Upload with size indicated.
  REQUIRE(c.start_upload(1, {0x6064, 0}, 3 * ms, 10 * ms, req) == SdoStartStatus::started);
  CHECK(c.on_frame(encode_sdo_upload_response(1, {0x6064, 0}, 0xFFFFFF38, 4), 4 * ms) == FrameStatus::ok);
  CHECK(c.transfer(1)->value == 0xFFFFFF38);
  CHECK(c.transfer(1)->size == 4);
  // Abort by the server.
  REQUIRE(c.start_download(2, {0x6060, 0}, 99, 1, 5 * ms, 10 * ms, req) == SdoStartStatus::started);
  CHECK(
      c.on_frame(encode_sdo_abort(2, {0x6060, 0}, sdo_abort::value_too_high, SdoDirection::server_to_client),
                 6 * ms) == FrameStatus::ok);
  CHECK(c.transfer(2)->state == SdoTransferState::aborted);
  CHECK(c.transfer(2)->abort_code == sdo_abort::value_too_high);
  // Timeout: exactly at the deadline still pending, one ns later timed out.
  c.clear(2);
  REQUIRE(c.start_upload(2, {0x1000, 0}, 20 * ms, 10 * ms, req) == SdoStartStatus::started);
  CHECK(c.update(30 * ms) == 0);
  CHECK(c.update(30 * ms + 1) == 1);
  CHECK(c.transfer(2)->state == SdoTransferState::timed_out);
  CHECK(same_on_wire(c.abort_frame(2), make_frame(0x602, {0x80, 0x00, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05})));
  CHECK(c.counters().count(FrameStatus::not_requested) == 2);
  CHECK(c.counters().count(FrameStatus::multiplexer_mismatch) == 1);
}

TEST_CASE("PDO packing with odd mappings is bit-exact little-endian and unpacks to the same values") {
  PdoMapping<5> m;
  REQUIRE(m.add(0x2000, 1, 1) == PdoMappingStatus::ok);
  REQUIRE(m.add(0x2000, 2, 12) == PdoMappingStatus::ok);
  REQUIRE(m.add(0x2000, 3, 3) == PdoMappingStatus::ok);
  REQUIRE(m.add(0x6041, 0, 16) == PdoMappingStatus::ok);
  REQUIRE(m.add(0x2000, 4, 7) == PdoMappingStatus::ok);
  CHECK(m.total_bits() == 39);
  CHECK(m.byte_length() == 5);
  CHECK(m.add(0x2000, 5, 1) == PdoMappingStatus::full);
  const std::array<std::uint64_t, 5> values{1, 0xABC, 0x5, 0x1234, 0x7F};
  can::Frame f;
  REQUIRE(encode_pdo(0x181, m, values, f) == FrameStatus::ok);
  // bit 0: 1; bits 1..12: 0xABC; bits 13..15: 0b101; bits 16..31: 0x1234; bits 32..38: 0x7F
  // byte0 = 1 | (0xABC & 0x7F) << 1 = 0x79; byte1 = (0xABC >> 7) | 0b101 << 5 = 0x15 | 0xA0 = 0xB5
  CHECK(same_on_wire(f, make_frame(0x181, {0x79, 0xB5, 0x34, 0x12, 0x7F})));
  std::array<std::uint64_t, 5> back{};
  REQUIRE(decode_pdo(f, 0x181, m, back) == FrameStatus::ok);
  CHECK(back == values);
  CHECK(pdo_sign_extend(0xABC, 12) == -1348);
  CHECK(pdo_sign_extend(0x7FF, 12) == 2047);
  // Too-long values are truncated to the entry length.
  const std::array<std::uint64_t, 5> wide{3, 0xFFFFF, 0xFF, 0x1FFFF, 0xFF};
  REQUIRE(encode_pdo(0x181, m, wide, f) == FrameStatus::ok);
  CHECK(same_on_wire(f, make_frame(0x181, {0xFF, 0xFF, 0xFF, 0xFF, 0x7F})));
  // Wrong lengths, ids, kinds.
  CHECK(decode_pdo(make_frame(0x181, {0, 0, 0, 0}), 0x181, m, back) == FrameStatus::wrong_length);
  CHECK(decode_pdo(make_frame(0x181, {0, 0, 0, 0, 0, 0}), 0x181, m, back) == FrameStatus::wrong_length);
  CHECK(decode_pdo(make_frame(0x182, {0, 0, 0, 0, 0}), 0x181, m, back) == FrameStatus::unexpected_id);
  auto fd = f;
  fd.fd = true;
  CHECK(decode_pdo(fd, 0x181, m, back) == FrameStatus::fd_not_expected);
  // Limits of the table.
  PdoMapping<9> big;
  for (int i = 0; i < 8; ++i)
    REQUIRE(big.add(0x2100, static_cast<std::uint8_t>(i), 8) == PdoMappingStatus::ok);
  CHECK(big.add(0x2100, 9, 1) == PdoMappingStatus::too_long);  // classic PDO: 64 bits
  CHECK(big.add(0x2100, 9, 0) == PdoMappingStatus::bad_entry_length);
  CHECK(big.add(0x2100, 9, 65) == PdoMappingStatus::bad_entry_length);
}

TEST_CASE("FD PDOs are padded to the next CAN FD length") {
  PdoMapping<4> m;
  m.fd = true;
  REQUIRE(m.add(0x6041, 0, 16) == PdoMappingStatus::ok);
  REQUIRE(m.add(0x6064, 0, 32) == PdoMappingStatus::ok);
  REQUIRE(m.add(0x606C, 0, 32) == PdoMappingStatus::ok);
  REQUIRE(m.add(0x6077, 0, 16) == PdoMappingStatus::ok);  // 12 bytes
  CHECK(m.add(0x6077, 0, 16) == PdoMappingStatus::full);  // a fifth is refused: the table holds 4
  CHECK(m.count == 4);
  CHECK(fd_length_for(9) == 12);
  CHECK(fd_length_for(13) == 16);
  CHECK(fd_length_for(33) == 48);
  CHECK(fd_length_for(65) == 0);
  const std::array<std::uint64_t, 4> v{0x0637, 0x11223344, 0xFFFFFFFF, 0x8000};
  can::Frame f;
  REQUIRE(encode_pdo(0x181, m, v, f) == FrameStatus::ok);
  CHECK(f.fd);
  CHECK(f.len == 12);
  CHECK(f.data[0] == 0x37);
  CHECK(f.data[2] == 0x44);
  CHECK(f.data[11] == 0x80);
  std::array<std::uint64_t, 4> back{};
  CHECK(decode_pdo(f, 0x181, m, back) == FrameStatus::ok);
  CHECK(back == v);
}

TEST_CASE("PDO mapping writes follow the CiA 301 procedure: invalidate, clear, map, count, type, validate") {
  PdoMapping<2> m;
  REQUIRE(m.add(0x6040, 0, 16) == PdoMappingStatus::ok);
  REQUIRE(m.add(0x607A, 0, 32) == PdoMappingStatus::ok);
  SdoWriteList<8> w;
  REQUIRE(append_pdo_mapping_writes(w, PdoKind::rpdo, 1, 0x201, m));
  REQUIRE(w.count == 7);
  CHECK(w.writes[0].address == ObjectAddress{0x1400, 1});
  CHECK(w.writes[0].value == 0x80000201);
  CHECK(w.writes[1].address == ObjectAddress{0x1600, 0});
  CHECK(w.writes[1].value == 0);
  CHECK(w.writes[2].value == 0x60400010);
  CHECK(w.writes[3].value == 0x607A0020);
  CHECK(w.writes[4].value == 2);
  CHECK(w.writes[5].address == ObjectAddress{0x1400, 2});
  CHECK(w.writes[6].value == 0x201);
  CHECK_FALSE(append_pdo_mapping_writes(w, PdoKind::tpdo, 1, 0x181, m));  // no room: says so
  CHECK(w.overflowed);
}

TEST_CASE("SDO sequence writes each entry in order and stops at the first abort or timeout") {
  SdoClient<1> c;
  c.add_node(4);
  SdoWriteList<3> list;
  list.add({0x6060, 0}, 8, 1);
  list.add({0x1017, 0}, 20, 2);
  list.add({0x60C2, 1}, 1, 1);
  SdoSequence<3> seq(4, list, 5 * ms);
  can::Frame out;
  std::uint64_t t = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    REQUIRE(seq.step(c, t, out) == SdoSequenceStatus::send);
    CHECK(same_on_wire(out, encode_sdo_download_request(4, list.writes[i].address, list.writes[i].value,
                                                        list.writes[i].size)));
    CHECK(seq.step(c, t + ms, out) == SdoSequenceStatus::waiting);
    REQUIRE(c.on_frame(encode_sdo_download_response(4, list.writes[i].address), t + 2 * ms) ==
            FrameStatus::ok);
    t += 3 * ms;
  }
  CHECK(seq.step(c, t, out) == SdoSequenceStatus::done);
  CHECK(seq.completed() == 3);

  SdoSequence<3> aborted(4, list, 5 * ms);
  REQUIRE(aborted.step(c, t, out) == SdoSequenceStatus::send);
  CHECK(c.on_frame(encode_sdo_abort(4, {0x6060, 0}, sdo_abort::value_too_high, SdoDirection::server_to_client),
             t + 1) == FrameStatus::ok);
  CHECK(aborted.step(c, t + 2, out) == SdoSequenceStatus::failed);
  CHECK(aborted.failed_write() == 0);
  CHECK(aborted.abort_code() == sdo_abort::value_too_high);
  CHECK_FALSE(aborted.timed_out());
  // A server's abort is final, even with the timeout code: no retry, not a client timeout.
  SdoSequence<3> server_timeout(4, list, 5 * ms);
  REQUIRE(server_timeout.step(c, t, out) == SdoSequenceStatus::send);
  CHECK(c.on_frame(encode_sdo_abort(4, {0x6060, 0}, sdo_abort::protocol_timed_out, SdoDirection::server_to_client),
             t + 1) == FrameStatus::ok);
  CHECK(server_timeout.step(c, t + 2, out) == SdoSequenceStatus::failed);
  CHECK(server_timeout.abort_code() == sdo_abort::protocol_timed_out);
  CHECK_FALSE(server_timeout.timed_out());
  CHECK(server_timeout.retries() == 0);

  SdoSequence<3> silent(4, list, 5 * ms, 0);  // no retries: the first timeout fails
  t += ms;
  REQUIRE(silent.step(c, t, out) == SdoSequenceStatus::send);
  CHECK(silent.step(c, t + 5 * ms, out) == SdoSequenceStatus::waiting);
  CHECK(silent.step(c, t + 5 * ms + 1, out) == SdoSequenceStatus::send);  // the abort to the server
  CHECK(same_on_wire(out, encode_sdo_abort(4, {0x6060, 0}, sdo_abort::protocol_timed_out)));
  CHECK(silent.status() == SdoSequenceStatus::failed);
  CHECK(silent.timed_out());
}

namespace {
/// Runs `seq` to its end against a server that answers every request it receives on
/// the next millisecond, except that `lose(k)` true loses the k-th frame on the wire
/// (requests and responses counted together, from 0). Returns the final status.
template <std::size_t C, class Lose>
SdoSequenceStatus run_lossy(SdoSequence<C>& seq, SdoClient<1>& c, std::uint8_t node, Lose lose,
                            std::uint64_t& t, std::size_t& frames) {
  can::Frame out;
  for (int step = 0; step < 10'000; ++step, t += ms) {
    const SdoSequenceStatus s = seq.step(c, t, out);
    if (s == SdoSequenceStatus::done || s == SdoSequenceStatus::failed) return s;
    if (s != SdoSequenceStatus::send || lose(frames++)) continue;
    SdoRequest req;
    REQUIRE(decode_sdo_request(out, node, req) == FrameStatus::ok);
    if (req.kind == SdoRequestKind::abort) continue;
    if (lose(frames++)) continue;
    REQUIRE(c.on_frame(encode_sdo_download_response(node, req.address), t + ms / 2) == FrameStatus::ok);
  }
  return seq.status();
}
}  // namespace

TEST_CASE(
    "SDO sequence retries a write whose request was lost: it succeeds on the retry, one retry counted") {
  SdoClient<1> c;
  c.add_node(4);
  SdoWriteList<3> list;
  list.add({0x6060, 0}, 8, 1);
  list.add({0x1017, 0}, 20, 2);
  list.add({0x60C2, 1}, 1, 1);
  SdoSequence<3> seq(4, list, 5 * ms);
  std::uint64_t t = 0;
  std::size_t frames = 0;
  // Frame 2 is the second write's first request.
  CHECK(run_lossy(
            seq, c, 4, [](std::size_t k) { return k == 2; }, t, frames) == SdoSequenceStatus::done);
  CHECK(seq.completed() == 3);
  CHECK(seq.retries() == 1);
  CHECK(c.retries() == 1);
  CHECK(c.stale_responses() == 0);
  CHECK(c.counters().rejected() == 0);
}

TEST_CASE(
    "SDO sequence retries a write whose response was lost: it succeeds on the retry, one retry counted") {
  SdoClient<1> c;
  c.add_node(4);
  SdoWriteList<3> list;
  list.add({0x6060, 0}, 8, 1);
  list.add({0x1017, 0}, 20, 2);
  list.add({0x60C2, 1}, 1, 1);
  SdoSequence<3> seq(4, list, 5 * ms);
  std::uint64_t t = 0;
  std::size_t frames = 0;
  // Frame 1 is the first write's response: the server wrote 0x6060, the client never heard.
  CHECK(run_lossy(
            seq, c, 4, [](std::size_t k) { return k == 1; }, t, frames) == SdoSequenceStatus::done);
  CHECK(seq.completed() == 3);
  CHECK(seq.retries() == 1);
  CHECK(c.retries() == 1);
  // Each attempt waits 5 ms: the retry went out 5 ms + 1 cycle after the first request, not before.
  CHECK(t >= 5 * ms);
}

TEST_CASE(
    "SDO sequence fails with the timeout status after 1 + max_retries lost requests, then aborts once") {
  SdoClient<1> c;
  c.add_node(4);
  SdoWriteList<3> list;
  list.add({0x6060, 0}, 8, 1);
  list.add({0x1017, 0}, 20, 2);
  SdoSequence<3> seq(4, list, 5 * ms);
  REQUIRE(seq.max_retries() == sdo_max_retries);
  std::uint64_t t = 0;
  std::size_t frames = 0;
  std::size_t aborts = 0;
  can::Frame out;
  // Nothing reaches the server: every request is lost.
  for (int step = 0; step < 1000 && seq.status() != SdoSequenceStatus::failed; ++step, t += ms) {
    if (seq.step(c, t, out) != SdoSequenceStatus::send) continue;
    ++frames;
    SdoRequest req;
    REQUIRE(decode_sdo_request(out, 4, req) == FrameStatus::ok);
    if (req.kind == SdoRequestKind::abort)
      ++aborts;
    else
      CHECK(req.address == ObjectAddress{0x6060, 0});
  }
  CHECK(seq.status() == SdoSequenceStatus::failed);
  CHECK(seq.timed_out());
  CHECK(seq.abort_code() == sdo_abort::protocol_timed_out);
  CHECK(seq.failed_write() == 0);
  CHECK(seq.failed_attempts() == 1 + sdo_max_retries);
  CHECK(seq.retries() == sdo_max_retries);
  CHECK(frames == 1 + sdo_max_retries + 1);  // the requests, then the abort
  CHECK(aborts == 1);
  // Each attempt had its full timeout: failure no earlier than (1 + retries) x 5 ms.
  CHECK(t > (1 + sdo_max_retries) * 5 * ms);
  // Only after the abort: further steps send nothing.
  CHECK(seq.step(c, t + ms, out) == SdoSequenceStatus::failed);
}

TEST_CASE("SDO client rejects and counts a late response to a retried request of another object") {
  SdoClient<1> c;
  c.add_node(4);
  SdoWriteList<3> list;
  list.add({0x6060, 0}, 8, 1);
  list.add({0x1017, 0}, 20, 2);
  SdoSequence<3> seq(4, list, 5 * ms);
  can::Frame out;
  REQUIRE(seq.step(c, 0, out) == SdoSequenceStatus::send);  // 0x6060, its response delayed past the timeout
  CHECK(seq.step(c, 5 * ms + 1, out) == SdoSequenceStatus::send);  // the retry
  CHECK(same_on_wire(out, encode_sdo_download_request(4, {0x6060, 0}, 8, 1)));
  CHECK(c.transfer(4)->attempts == 2);
  // One answer (the first attempt's or the retry's) confirms 0x6060: the same write.
  CHECK(c.on_frame(encode_sdo_download_response(4, {0x6060, 0}), 6 * ms) == FrameStatus::ok);
  REQUIRE(seq.step(c, 7 * ms, out) == SdoSequenceStatus::send);  // 0x1017 now in progress
  // The other attempt's answer arrives now: not taken for 0x1017's, counted as stale.
  CHECK(c.on_frame(encode_sdo_download_response(4, {0x6060, 0}), 8 * ms) == FrameStatus::stale_response);
  CHECK(c.transfer(4)->state == SdoTransferState::in_progress);
  CHECK(c.stale_responses() == 1);
  CHECK(c.counters().count(FrameStatus::multiplexer_mismatch) == 0);
  // A third one cannot be stale: only two requests went out.
  CHECK(c.on_frame(encode_sdo_download_response(4, {0x6060, 0}), 8 * ms) ==
        FrameStatus::multiplexer_mismatch);
  CHECK(c.on_frame(encode_sdo_download_response(4, {0x1017, 0}), 9 * ms) == FrameStatus::ok);
  CHECK(seq.step(c, 10 * ms, out) == SdoSequenceStatus::done);
  CHECK(seq.retries() == 1);
  CHECK(c.retries() == 1);
}

TEST_CASE("SDO client never confirms a new write to the same object with the late answer to an earlier one") {
  // The PDO COB-ID is written twice in the mapping procedure (invalid, then valid): an
  // answer to the first write, late, must not confirm the second.
  SdoClient<1> c;
  c.add_node(4);
  can::Frame req;
  const ObjectAddress cob{0x1800, 1};
  REQUIRE(c.start_download(4, cob, 0x80000184, 4, 0, 5 * ms, req) == SdoStartStatus::started);
  CHECK(c.retry(4, ms, req) == SdoStartStatus::not_timed_out);
  c.update(5 * ms + 1);
  REQUIRE(c.retry(4, 5 * ms + 1, req) == SdoStartStatus::started);
  CHECK(c.on_frame(encode_sdo_download_response(4, cob), 6 * ms) == FrameStatus::ok);
  c.clear(4);
  REQUIRE(c.start_download(4, cob, 0x184, 4, 7 * ms, 5 * ms, req) == SdoStartStatus::started);
  // The first attempt's answer: rejected, the write to 0x184 still unconfirmed.
  CHECK(c.on_frame(encode_sdo_download_response(4, cob), 8 * ms) == FrameStatus::stale_response);
  CHECK(c.transfer(4)->state == SdoTransferState::in_progress);
  CHECK(c.on_frame(encode_sdo_download_response(4, cob), 9 * ms) == FrameStatus::ok);
  CHECK(c.transfer(4)->state == SdoTransferState::succeeded);
  CHECK(c.stale_responses() == 1);
}

TEST_CASE(
    "SDO client forgets a retried request once a later request's answer came: answers arrive in order") {
  // The first request to 0x1800:01 was lost on the way out, so its answer never comes; the
  // answer to the next object proves it (one server answers in order), and the second write to
  // 0x1800:01 is confirmed by its first answer, without a needless retry.
  SdoClient<1> c;
  c.add_node(4);
  can::Frame req;
  const ObjectAddress cob{0x1800, 1}, map{0x1A00, 0};
  REQUIRE(c.start_download(4, cob, 0x80000184, 4, 0, 5 * ms, req) == SdoStartStatus::started);
  c.update(5 * ms + 1);
  REQUIRE(c.retry(4, 5 * ms + 1, req) == SdoStartStatus::started);
  CHECK(c.on_frame(encode_sdo_download_response(4, cob), 6 * ms) == FrameStatus::ok);
  c.clear(4);
  REQUIRE(c.start_download(4, map, 0, 1, 7 * ms, 5 * ms, req) == SdoStartStatus::started);
  CHECK(c.on_frame(encode_sdo_download_response(4, map), 8 * ms) == FrameStatus::ok);
  c.clear(4);
  // Had the first request's answer come after all (out of order: a gateway), still counted as stale.
  CHECK(c.on_frame(encode_sdo_download_response(4, cob), 8 * ms) == FrameStatus::stale_response);
  CHECK(c.on_frame(encode_sdo_download_response(4, cob), 8 * ms) == FrameStatus::not_requested);
  REQUIRE(c.start_download(4, cob, 0x184, 4, 9 * ms, 5 * ms, req) == SdoStartStatus::started);
  CHECK(c.on_frame(encode_sdo_download_response(4, cob), 10 * ms) == FrameStatus::ok);
  CHECK(c.transfer(4)->state == SdoTransferState::succeeded);
  CHECK(c.stale_responses() == 1);
  CHECK(c.retries() == 1);
}

namespace {
/// A drive's SDO server with an object dictionary, for the reboot tests: it applies every
/// expedited download it receives and confirms it. reboot() is a reboot of its own: CiA 301's
/// Initialisation restores the defaults (here: nothing written) and the node sends its boot-up
/// message, which the test hands to the sequence as the controller does (on_boot_up).
struct RebootingServer {
  static constexpr std::size_t capacity = 8;
  std::uint8_t node = 4;
  std::array<SdoWrite, capacity> objects{};
  std::size_t count = 0;
  void reboot() { count = 0; }
  /// Apply a download; returns its confirmation.
  can::Frame apply(const SdoRequest& r) {
    std::size_t i = 0;
    while (i < count && !(objects[i].address == r.address)) ++i;
    if (i == count && count < capacity) ++count;
    if (i < capacity) objects[i] = SdoWrite{r.address, r.value, r.size};
    return encode_sdo_download_response(node, r.address);
  }
  /// True if the dictionary is what the whole list, applied in order to a fresh server, leaves.
  template <std::size_t C>
  bool configured_by(const SdoWriteList<C>& list) const {
    RebootingServer fresh;
    for (std::size_t k = 0; k < list.count; ++k) {
      const SdoWrite& w = list.writes[k];
      fresh.apply(SdoRequest{SdoRequestKind::download, w.address, w.value, w.size});
    }
    if (fresh.count != count) return false;
    for (std::size_t k = 0; k < fresh.count; ++k) {
      bool found = false;
      for (std::size_t i = 0; i < count; ++i)
        found =
            found || (objects[i].address == fresh.objects[k].address &&
                      objects[i].value == fresh.objects[k].value && objects[i].size == fresh.objects[k].size);
      if (!found) return false;
    }
    return true;
  }
};

/// What the server does with the n-th request it receives (from 0, over the whole run).
enum class OnRequest : std::uint8_t {
  answer,
  answer_then_reboot,  ///< confirms it, then reboots: the boot-up follows the confirmation
  reboot_then_answer,  ///< reboots first, then takes the request: the boot-up, then the confirmation
  reboot_unanswered,   ///< reboots as it arrives: the request is lost with the old state
};

/// The PDO mapping procedure of one RPDO (append_pdo_mapping_writes' order): the COB-ID is
/// written twice, invalid and then valid, as in every start-up list.
SdoWriteList<8> reboot_test_list() {
  SdoWriteList<8> list;
  PdoMapping<2> m;
  REQUIRE(m.add(0x6040, 0, 16) == PdoMappingStatus::ok);
  REQUIRE(m.add(0x607A, 0, 32) == PdoMappingStatus::ok);
  REQUIRE(append_pdo_mapping_writes(list, PdoKind::rpdo, 1, 0x204, m));
  return list;
}

/// Runs `seq` against `server` to its end, one step per millisecond; a confirmation or boot-up
/// arrives before the next step, in the order the server sent them (one CAN segment).
template <std::size_t C, class Plan>
SdoSequenceStatus run_rebooting(SdoSequence<C>& seq, SdoClient<1>& c, RebootingServer& server, Plan plan,
                                std::size_t& requests) {
  can::Frame out;
  std::uint64_t t = 0;
  for (int step = 0; step < 10'000; ++step, t += ms) {
    const SdoSequenceStatus s = seq.step(c, t, out);
    if (s == SdoSequenceStatus::done || s == SdoSequenceStatus::failed) return s;
    if (s != SdoSequenceStatus::send) continue;
    SdoRequest req;
    REQUIRE(decode_sdo_request(out, server.node, req) == FrameStatus::ok);
    if (req.kind == SdoRequestKind::abort) continue;
    const OnRequest what = plan(requests++);
    if (what == OnRequest::reboot_then_answer || what == OnRequest::reboot_unanswered) {
      server.reboot();
      seq.on_boot_up(c);
    }
    if (what != OnRequest::reboot_unanswered) (void)c.on_frame(server.apply(req), t + ms / 2);  // (stale after a reboot: the verdict is seq's)
    if (what == OnRequest::answer_then_reboot) {
      server.reboot();
      seq.on_boot_up(c);
    }
  }
  return seq.status();
}
}  // namespace

TEST_CASE("SDO sequence: a node that reboots after k confirmed writes is configured again from the first") {
  const SdoWriteList<8> list = reboot_test_list();
  REQUIRE(list.count == 7);
  for (std::size_t k = 1; k <= list.count; ++k) {
    CAPTURE(k);
    SdoClient<1> c;
    c.add_node(4);
    RebootingServer server;
    SdoSequence<8> seq(4, list, 5 * ms);
    std::size_t requests = 0;
    const auto plan = [k](std::size_t n) {
      return n + 1 == k ? OnRequest::answer_then_reboot : OnRequest::answer;
    };
    CHECK(run_rebooting(seq, c, server, plan, requests) == SdoSequenceStatus::done);
    // Without the restart the server would hold only the writes after its reboot: PDO invalid
    // or unmapped, the drive's PDOs missing at the enable.
    CHECK(server.configured_by(list));
    CHECK(seq.reconfigurations() == 1);
    CHECK(requests == k + list.count);  // the k before the reboot, then the whole list
    CHECK(seq.completed() == list.count);
    CHECK(seq.retries() == 0);
    CHECK(c.stale_responses() == 0);
  }
}

TEST_CASE(
    "SDO sequence: a boot-up after the list is done runs it again; one before it started does nothing") {
  const SdoWriteList<8> list = reboot_test_list();
  SdoClient<1> c;
  c.add_node(4);
  RebootingServer server;
  SdoSequence<8> seq(4, list, 5 * ms);
  CHECK_FALSE(seq.on_boot_up(c));  // not started: nothing written that could be lost
  CHECK(seq.reconfigurations() == 0);
  std::size_t requests = 0;
  const auto answer = [](std::size_t) { return OnRequest::answer; };
  REQUIRE(run_rebooting(seq, c, server, answer, requests) == SdoSequenceStatus::done);
  // Done, but not yet operational (the master's NMT start waits for every drive): the node
  // reboots and loses everything.
  server.reboot();
  CHECK(seq.on_boot_up(c));
  CHECK(seq.status() == SdoSequenceStatus::idle);
  CHECK_FALSE(seq.on_boot_up(c));  // a second boot-up before the restart's first write: one restart
  CHECK(seq.reconfigurations() == 1);
  CHECK(run_rebooting(seq, c, server, answer, requests) == SdoSequenceStatus::done);
  CHECK(requests == 2 * list.count);
  CHECK(server.configured_by(list));
}

TEST_CASE("SDO sequence: a reboot with a write in flight: the request given up, its late answer stale") {
  const SdoWriteList<8> list = reboot_test_list();
  for (const OnRequest how : {OnRequest::reboot_unanswered, OnRequest::reboot_then_answer}) {
    for (std::size_t k = 0; k < list.count; ++k) {
      CAPTURE(k);
      CAPTURE(static_cast<int>(how));
      SdoClient<1> c;
      c.add_node(4);
      RebootingServer server;
      SdoSequence<8> seq(4, list, 5 * ms);
      std::size_t requests = 0;
      const auto plan = [k, how](std::size_t n) { return n == k ? how : OnRequest::answer; };
      CHECK(run_rebooting(seq, c, server, plan, requests) == SdoSequenceStatus::done);
      CHECK(server.configured_by(list));
      CHECK(seq.reconfigurations() == 1);
      CHECK(seq.completed() == list.count);
      // The lost request was to the object of the restart's first write (the COB-ID, written
      // invalid first and valid last) with another value.
      const bool same_object_as_first = k > 0 && list.writes[k].address == list.writes[0].address;
      if (how == OnRequest::reboot_then_answer) {
        // The rebooted server took write k and answered it after its boot-up: that answer is
        // rejected, never taken for a write of the restart.
        CHECK(c.stale_responses() == 1);
        CHECK(seq.retries() == 0);
      } else {
        // Its answer never comes. Only for the COB-ID does that cost something: the first answer to
        // the restart's write 0 is taken as the stale one (SdoClient: never a wrong confirmation),
        // and write 0 is confirmed on its retry.
        CHECK(c.stale_responses() == (same_object_as_first ? 1u : 0u));
        CHECK(seq.retries() == (same_object_as_first ? 1u : 0u));
      }
      CHECK(requests == k + 1 + list.count + seq.retries());
    }
  }
}

TEST_CASE("SDO sequence: a node rebooting again and again fails after max_reconfigurations restarts") {
  const SdoWriteList<8> list = reboot_test_list();
  SdoClient<1> c;
  c.add_node(4);
  RebootingServer server;
  SdoSequence<8> seq(4, list, 5 * ms);
  REQUIRE(seq.max_reconfigurations() == sdo_max_reconfigurations);
  std::size_t requests = 0;
  // Every run: the first write confirmed, then a reboot.
  const auto always = [](std::size_t) { return OnRequest::answer_then_reboot; };
  CHECK(run_rebooting(seq, c, server, always, requests) == SdoSequenceStatus::failed);
  CHECK(seq.rebooted());
  CHECK_FALSE(seq.timed_out());
  CHECK(seq.abort_code() == 0);
  CHECK(seq.reconfigurations() == sdo_max_reconfigurations);
  CHECK(seq.failed_write() == 0);  // under way: its confirmation came, not yet taken by a step
  CHECK(requests == 1u + sdo_max_reconfigurations);  // one write per run, 1 + 3 runs
  can::Frame out;
  CHECK(seq.step(c, 1000 * ms, out) == SdoSequenceStatus::failed);  // sends nothing more
  CHECK_FALSE(seq.on_boot_up(c));

  // With no restart allowed, the first boot-up fails it.
  SdoClient<1> c0;
  c0.add_node(4);
  RebootingServer s0;
  SdoSequence<8> strict(4, list, 5 * ms, sdo_max_retries, 0);
  requests = 0;
  const auto second = [](std::size_t n) {
    return n == 1 ? OnRequest::answer_then_reboot : OnRequest::answer;
  };
  CHECK(run_rebooting(strict, c0, s0, second, requests) == SdoSequenceStatus::failed);
  CHECK(strict.rebooted());
  CHECK(strict.reconfigurations() == 0);
  CHECK(strict.failed_write() == 1);
}

// ------------------------------------------------ identity checks, mapped objects, DCF

TEST_CASE("identity checks: 0x1000 read first, then the 0x1018 fields asked for; golden upload frames") {
  SdoWriteList<8> list;
  ExpectedIdentity id;
  id.device_type = 0x00020192;
  id.vendor_id = 0x4C4F4F4D;
  id.serial_number = 7;
  REQUIRE(append_identity_checks(list, id));
  REQUIRE(list.count == 3);
  CHECK(list.writes[0].address == identity_object::device_type);
  CHECK(list.writes[0].access == SdoAccess::verify);
  CHECK(list.writes[1].address == identity_object::vendor_id);
  CHECK(list.writes[2].address == identity_object::serial_number);
  // Nothing expected: 0x1000 is still read (it must answer), any value passes.
  SdoWriteList<8> any;
  append_identity_checks(any, ExpectedIdentity{});
  REQUIRE(any.count == 1);
  CHECK(any.writes[0].mask == 0);

  SdoClient<2> client;
  client.add_node(1);
  SdoSequence<8> seq(1, list, 100 * ms);
  can::Frame out;
  REQUIRE(seq.step(client, 0, out) == SdoSequenceStatus::send);
  // CiA 301 initiate upload: ccs 2 (0x40), index LE, sub, 4 reserved bytes.
  CHECK(same_on_wire(out, make_frame(0x601, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0})));
  CHECK(client.on_frame(make_frame(0x581, {0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}), ms) ==
        FrameStatus::ok);
  REQUIRE(seq.step(client, ms, out) == SdoSequenceStatus::send);
  CHECK(same_on_wire(out, make_frame(0x601, {0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0})));
  // Another vendor: the sequence fails on that read, a mismatch, with the value read.
  CHECK(client.on_frame(make_frame(0x581, {0x43, 0x18, 0x10, 0x01, 0x9A, 0x00, 0x00, 0x00}), 2 * ms) ==
        FrameStatus::ok);
  CHECK(seq.step(client, 2 * ms, out) == SdoSequenceStatus::failed);
  CHECK(seq.mismatch());
  CHECK(seq.failed_write() == 1);
  CHECK(seq.read_value() == 0x9A);
  CHECK(seq.abort_code() == 0);
  CHECK_FALSE(seq.timed_out());
  CHECK(std::string_view(identity_field_name(list.writes[seq.failed_write()].address)) == "vendor-ID");
}

TEST_CASE("identity checks: a device that lacks 0x1000 fails on the first read with its abort code") {
  SdoWriteList<8> list;
  append_identity_checks(list, ExpectedIdentity{0x00000192, 0x0000FFFF});
  SdoClient<2> client;
  client.add_node(4);
  SdoSequence<8> seq(4, list, 100 * ms);
  can::Frame out;
  REQUIRE(seq.step(client, 0, out) == SdoSequenceStatus::send);
  CHECK(client.on_frame(make_frame(0x584, {0x80, 0x00, 0x10, 0x00, 0x00, 0x00, 0x02, 0x06}), ms) ==
        FrameStatus::ok);
  CHECK(seq.step(client, ms, out) == SdoSequenceStatus::failed);
  CHECK_FALSE(seq.mismatch());
  CHECK(seq.failed_write() == 0);
  CHECK(seq.abort_code() == sdo_abort::object_does_not_exist);
  // The device type is compared under its mask: 0x00040192 (another drive type) is still CiA 402.
  SdoSequence<8> again(4, list, 100 * ms);
  client.clear(4);
  REQUIRE(again.step(client, 2 * ms, out) == SdoSequenceStatus::send);
  CHECK(client.on_frame(make_frame(0x584, {0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x04, 0x00}), 3 * ms) == FrameStatus::ok);
  CHECK(again.step(client, 3 * ms, out) == SdoSequenceStatus::done);
  CHECK(again.read_value() == 0x00040192);
}

TEST_CASE("a PDO mapping entry names the object it maps") {
  ObjectAddress mapped;
  REQUIRE(mapped_object_of({0x1600, 1}, 0x60400010, mapped));
  CHECK(mapped == ObjectAddress{0x6040, 0});
  REQUIRE(mapped_object_of({0x1A01, 2}, 0x60770010, mapped));
  CHECK(mapped == ObjectAddress{0x6077, 0});
  CHECK_FALSE(mapped_object_of({0x1600, 0}, 2, mapped));  // the count
  CHECK_FALSE(mapped_object_of({0x1400, 1}, 0x60400010, mapped));
  CHECK_FALSE(mapped_object_of({0x6040, 0}, 0x60400010, mapped));
  bool receive = false;
  CHECK(pdo_number_of(0x1601, receive) == 2);
  CHECK(receive);
  CHECK(pdo_number_of(0x1A00, receive) == 1);
  CHECK_FALSE(receive);
}

namespace {
// A DCF in index order, as tools write them: a TPDO, the SYNC counter and the cycle period.
constexpr std::string_view small_dcf = R"(
[DeviceComissioning]
NodeID=5
[1000]
ParameterName=Device type
ObjectType=0x7
DataType=0x0007
AccessType=const
DefaultValue=0x00020192
[1006]
ObjectType=0x7
DataType=0x0007
AccessType=rw
ParameterValue=2000
[1017]
ObjectType=0x7
DataType=0x0006
AccessType=rw
DefaultValue=0
ParameterValue=0x14
[1018]
ObjectType=0x9
SubNumber=3
[1018sub1]
DataType=0x0007
AccessType=ro
DefaultValue=0x4C4F4F4D
[1018sub2]
DataType=0x0007
AccessType=ro
ParameterValue=1026
[1019]
DataType=0x0005
AccessType=rw
ParameterValue=16
[1800]
ObjectType=0x9
SubNumber=3
[1800sub1]
DataType=0x0007
AccessType=rw
ParameterValue=$NODEID+0x180
[1800sub2]
DataType=0x0005
AccessType=rw
ParameterValue=254
[1800sub5]
DataType=0x0006
AccessType=rw
ParameterValue=10
[1A00]
ObjectType=0x9
SubNumber=2
[1A00sub0]
DataType=0x0005
AccessType=rw
ParameterValue=1
[1A00sub1]
DataType=0x0007
AccessType=rw
ParameterValue=0x60410010
[6060]
DataType=0x0002
AccessType=rww
ParameterValue=-3
[6064]
DataType=0x0004
AccessType=ro
ParameterValue=5
)";
}  // namespace

TEST_CASE("DCF: identity from ParameterValue / DefaultValue, writes with the PDO procedure, 0x1019 before 0x1006") {
  constexpr ParsedDcf<16> p = parse_dcf<16>(small_dcf);
  static_assert(p.status.ok(), "parsed at compile time");
  CHECK(p.config.node_id == 5);
  CHECK(p.config.identity.device_type == 0x00020192);
  CHECK(p.config.identity.vendor_id == 0x4C4F4F4D);
  CHECK(p.config.identity.product_code == 1026);
  CHECK(p.config.identity.revision_number == 0);  // not in the file: not checked
  const SdoWriteList<16>& w = p.config.writes;
  const SdoWrite expected[] = {
      {{0x1019, 0}, 16, 1},          // before 0x1006
      {{0x1006, 0}, 2000, 4},        //
      {{0x1017, 0}, 0x14, 2},        // ParameterValue, not DefaultValue
      {{0x1800, 1}, 0x80000185, 4},  // the TPDO, by the CiA 301 procedure
      {{0x1A00, 0}, 0, 1},           //
      {{0x1A00, 1}, 0x60410010, 4},  //
      {{0x1A00, 0}, 1, 1},           //
      {{0x1800, 2}, 254, 1},         //
      {{0x1800, 5}, 10, 2},          //
      {{0x1800, 1}, 0x185, 4},       //
      {{0x6060, 0}, 0xFD, 1},        // -3 as INTEGER8; 0x6064 is ro: not written
  };
  REQUIRE(w.count == std::size(expected));
  for (std::size_t i = 0; i < w.count; ++i) {
    CAPTURE(i);
    CHECK(w.writes[i] == expected[i]);
  }
  // Given a node ID, it wins over [DeviceComissioning].
  constexpr ParsedDcf<16> q = parse_dcf<16>(small_dcf, 9);
  CHECK(q.config.writes.writes[3].value == 0x80000189);
}

TEST_CASE("DCF: errors name their line") {
  constexpr ParsedDcf<4> syntax = parse_dcf<4>("[1000]\nDataType=0x0007\nno equals sign here\n");
  CHECK(syntax.status.error == DcfError::syntax);
  CHECK(syntax.status.line == 3);
  constexpr ParsedDcf<4> number = parse_dcf<4>("[6060]\nDataType=0x0002\nAccessType=rw\nParameterValue=0x1G\n");
  CHECK(number.status.error == DcfError::bad_number);
  CHECK(number.status.line == 1);  // the section's
  constexpr ParsedDcf<4> string = parse_dcf<4>("[1008]\nDataType=0x0009\nAccessType=rw\nParameterValue=drive\n");
  CHECK(string.status.error == DcfError::unsupported_type);
  constexpr ParsedDcf<4> node = parse_dcf<4>("[1400sub1]\nDataType=0x0007\nAccessType=rw\nParameterValue=$NODEID+0x200\n");
  CHECK(node.status.error == DcfError::no_node_id);
  constexpr ParsedDcf<1> full =
      parse_dcf<1>("[6060]\nDataType=0x0002\nAccessType=rw\nParameterValue=8\n[6061]\nDataType=0x0002\n"
                   "AccessType=rw\nParameterValue=8\n");
  CHECK(full.status.error == DcfError::too_many_objects);
  CHECK(std::string_view(to_string(DcfError::no_node_id)) == "$NODEID without a node ID");
}
