#pragma once
// SDO expedited transfers (CiA 301 7.2.4.3), both directions.
//
// Frame layout (8 bytes, always; multi-byte fields little endian):
//   byte 0      command specifier (see sdo_cs below)
//   bytes 1..2  object index
//   byte 3      sub-index
//   bytes 4..7  data (expedited) or abort code u32, unused bytes 0
// Requests go client -> server on 0x600 + node, responses server -> client on 0x580 + node.
//
// Client side: encode_sdo_download_request / encode_sdo_upload_request /
// encode_sdo_abort, decode_sdo_response, and SdoClient (one transfer per node,
// with a timeout). Server side (simulated drives): decode_sdo_request,
// encode_sdo_download_response / encode_sdo_upload_response / encode_sdo_abort.
#include <array>
#include <cstddef>
#include <cstdint>

#include "loom/platform/can/frame.hpp"
#include "loom/platform/canopen/cob_id.hpp"
#include "loom/platform/canopen/frame_status.hpp"

namespace loom::canopen {

namespace sdo_cs {
// Initiate download, expedited, size indicated: 0x23 | (4 - size) << 2.
inline constexpr std::uint8_t download_4 = 0x23;
inline constexpr std::uint8_t download_3 = 0x27;
inline constexpr std::uint8_t download_2 = 0x2B;
inline constexpr std::uint8_t download_1 = 0x2F;
inline constexpr std::uint8_t download_response = 0x60;
inline constexpr std::uint8_t upload_request = 0x40;
inline constexpr std::uint8_t upload_4 = 0x43;
inline constexpr std::uint8_t upload_3 = 0x47;
inline constexpr std::uint8_t upload_2 = 0x4B;
inline constexpr std::uint8_t upload_1 = 0x4F;
inline constexpr std::uint8_t upload_size_not_indicated = 0x42;  ///< expedited, 4 data bytes, size unknown
inline constexpr std::uint8_t abort = 0x80;
}  // namespace sdo_cs

/// CiA 301 Table 22, SDO abort codes.
namespace sdo_abort {
inline constexpr std::uint32_t toggle_bit_not_alternated = 0x05030000;
inline constexpr std::uint32_t protocol_timed_out = 0x05040000;
inline constexpr std::uint32_t command_specifier_invalid = 0x05040001;
inline constexpr std::uint32_t out_of_memory = 0x05040005;
inline constexpr std::uint32_t unsupported_access = 0x06010000;
inline constexpr std::uint32_t read_of_write_only = 0x06010001;
inline constexpr std::uint32_t write_of_read_only = 0x06010002;
inline constexpr std::uint32_t object_does_not_exist = 0x06020000;
inline constexpr std::uint32_t object_cannot_be_mapped = 0x06040041;
inline constexpr std::uint32_t pdo_length_exceeded = 0x06040042;
inline constexpr std::uint32_t parameter_incompatibility = 0x06040043;
inline constexpr std::uint32_t internal_incompatibility = 0x06040047;
inline constexpr std::uint32_t hardware_error = 0x06060000;
inline constexpr std::uint32_t length_mismatch = 0x06070010;
inline constexpr std::uint32_t length_too_high = 0x06070012;
inline constexpr std::uint32_t length_too_low = 0x06070013;
inline constexpr std::uint32_t sub_index_does_not_exist = 0x06090011;
inline constexpr std::uint32_t invalid_value = 0x06090030;
inline constexpr std::uint32_t value_too_high = 0x06090031;
inline constexpr std::uint32_t value_too_low = 0x06090032;
inline constexpr std::uint32_t max_less_than_min = 0x06090036;
inline constexpr std::uint32_t resource_not_available = 0x060A0023;
inline constexpr std::uint32_t general_error = 0x08000000;
inline constexpr std::uint32_t cannot_store = 0x08000020;
inline constexpr std::uint32_t cannot_store_local_control = 0x08000021;
inline constexpr std::uint32_t cannot_store_device_state = 0x08000022;
inline constexpr std::uint32_t no_object_dictionary = 0x08000023;
inline constexpr std::uint32_t no_data_available = 0x08000024;
}  // namespace sdo_abort

/// Human-readable meaning of an abort code (CiA 301 Table 22).
constexpr const char* sdo_abort_description(std::uint32_t code) {
  switch (code) {
    case sdo_abort::toggle_bit_not_alternated:
      return "toggle bit not alternated";
    case sdo_abort::protocol_timed_out:
      return "SDO protocol timed out";
    case sdo_abort::command_specifier_invalid:
      return "command specifier not valid or unknown";
    case sdo_abort::out_of_memory:
      return "out of memory";
    case sdo_abort::unsupported_access:
      return "unsupported access to an object";
    case sdo_abort::read_of_write_only:
      return "attempt to read a write-only object";
    case sdo_abort::write_of_read_only:
      return "attempt to write a read-only object";
    case sdo_abort::object_does_not_exist:
      return "object does not exist in the object dictionary";
    case sdo_abort::object_cannot_be_mapped:
      return "object cannot be mapped to the PDO";
    case sdo_abort::pdo_length_exceeded:
      return "mapped objects would exceed the PDO length";
    case sdo_abort::parameter_incompatibility:
      return "general parameter incompatibility";
    case sdo_abort::internal_incompatibility:
      return "general internal incompatibility in the device";
    case sdo_abort::hardware_error:
      return "access failed due to a hardware error";
    case sdo_abort::length_mismatch:
      return "data type does not match, length does not match";
    case sdo_abort::length_too_high:
      return "data type does not match, length too high";
    case sdo_abort::length_too_low:
      return "data type does not match, length too low";
    case sdo_abort::sub_index_does_not_exist:
      return "sub-index does not exist";
    case sdo_abort::invalid_value:
      return "invalid value for parameter";
    case sdo_abort::value_too_high:
      return "value of parameter written too high";
    case sdo_abort::value_too_low:
      return "value of parameter written too low";
    case sdo_abort::max_less_than_min:
      return "maximum value is less than minimum value";
    case sdo_abort::resource_not_available:
      return "resource not available: SDO connection";
    case sdo_abort::general_error:
      return "general error";
    case sdo_abort::cannot_store:
      return "data cannot be transferred or stored to the application";
    case sdo_abort::cannot_store_local_control:
      return "data cannot be stored because of local control";
    case sdo_abort::cannot_store_device_state:
      return "data cannot be stored in the present device state";
    case sdo_abort::no_object_dictionary:
      return "object dictionary not present";
    case sdo_abort::no_data_available:
      return "no data available";
    default:
      return "unknown abort code";
  }
}

/// Object address inside a node's object dictionary.
struct ObjectAddress {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  constexpr bool operator==(const ObjectAddress&) const = default;
};

constexpr std::uint8_t sdo_download_cs_for_size(std::uint8_t size) {
  return static_cast<std::uint8_t>(0x23 | ((4 - size) << 2));
}
constexpr std::uint8_t sdo_upload_cs_for_size(std::uint8_t size) {
  return static_cast<std::uint8_t>(0x43 | ((4 - size) << 2));
}

namespace detail {
constexpr can::Frame sdo_frame(std::uint32_t id, std::uint8_t cs, ObjectAddress a, std::uint32_t data) {
  can::Frame f = can::make_frame(id, {});
  f.len = 8;
  f.data[0] = cs;
  put_le(&f.data[1], a.index, 2);
  f.data[3] = a.sub;
  put_le(&f.data[4], data, 4);
  return f;
}
constexpr std::uint32_t mask_to_size(std::uint32_t v, std::uint8_t size) {
  return size >= 4 ? v : v & ((std::uint32_t{1} << (8 * size)) - 1);
}
}  // namespace detail

// ---------------------------------------------------------------- client side

/// Expedited download (write) of `size` (1..4) bytes of `value`. Bytes of
/// value above `size` are not sent (the data field is zero there).
/// Returns a frame with len 0 if node or size is invalid.
constexpr can::Frame encode_sdo_download_request(std::uint8_t node, ObjectAddress a, std::uint32_t value,
                                                 std::uint8_t size) {
  if (!is_valid_node_id(node) || size < 1 || size > 4) return can::Frame{};
  return detail::sdo_frame(sdo_request_cob_id(node), sdo_download_cs_for_size(size), a,
                           detail::mask_to_size(value, size));
}

/// Upload (read) request.
constexpr can::Frame encode_sdo_upload_request(std::uint8_t node, ObjectAddress a) {
  if (!is_valid_node_id(node)) return can::Frame{};
  return detail::sdo_frame(sdo_request_cob_id(node), sdo_cs::upload_request, a, 0);
}

enum class SdoDirection : std::uint8_t { client_to_server, server_to_client };

/// Abort transfer, either direction (client: on its own timeout; server: on error).
constexpr can::Frame encode_sdo_abort(std::uint8_t node, ObjectAddress a, std::uint32_t code,
                                      SdoDirection dir = SdoDirection::client_to_server) {
  if (!is_valid_node_id(node)) return can::Frame{};
  const std::uint32_t id =
      dir == SdoDirection::client_to_server ? sdo_request_cob_id(node) : sdo_response_cob_id(node);
  return detail::sdo_frame(id, sdo_cs::abort, a, code);
}

enum class SdoResponseKind : std::uint8_t { download_ack, upload_data, abort };

struct SdoResponse {
  SdoResponseKind kind = SdoResponseKind::abort;
  ObjectAddress address{};
  std::uint32_t value = 0;  ///< upload data (masked to size), or the abort code
  std::uint8_t size = 0;    ///< 1..4 bytes, 0 if the server did not indicate it (0x42)
};

/// Decode a server -> client frame of `node` (0x580 + node). Segmented and block
/// transfer responses are `unsupported`; other specifiers `unknown_command`.
constexpr FrameStatus decode_sdo_response(const can::Frame& f, std::uint8_t node, SdoResponse& out) {
  if (auto s = check_basic(f); s != FrameStatus::ok) return s;
  const CobIdParts parts = classify_cob_id(f.id);
  if (parts.function != CobFunction::sdo_response) return FrameStatus::unexpected_id;
  if (parts.node != node) return FrameStatus::node_mismatch;
  if (f.len != 8) return FrameStatus::wrong_length;
  const std::uint8_t cs = f.data[0];
  out.address = {static_cast<std::uint16_t>(get_le(&f.data[1], 2)), f.data[3]};
  const auto data = static_cast<std::uint32_t>(get_le(&f.data[4], 4));
  if (cs == sdo_cs::download_response) {
    out.kind = SdoResponseKind::download_ack;
    out.value = 0;
    out.size = 0;
    return FrameStatus::ok;
  }
  if (cs == sdo_cs::abort) {
    out.kind = SdoResponseKind::abort;
    out.value = data;
    out.size = 4;
    return FrameStatus::ok;
  }
  if ((cs & 0xF3) == 0x43) {  // 010n nn11: expedited, size indicated, n = 4 - size
    out.kind = SdoResponseKind::upload_data;
    out.size = static_cast<std::uint8_t>(4 - ((cs >> 2) & 0x3));
    out.value = detail::mask_to_size(data, out.size);
    return FrameStatus::ok;
  }
  if (cs == sdo_cs::upload_size_not_indicated) {
    out.kind = SdoResponseKind::upload_data;
    out.size = 0;
    out.value = data;
    return FrameStatus::ok;
  }
  // 0x41 segmented upload, 0x20 / 0x30 / 0x00 / 0x10 segments, 0xA0.. / 0xC0.. block transfers.
  const std::uint8_t ccs = cs >> 5;
  if (cs == 0x41 || ccs == 0 || ccs == 1 || ccs == 5 || ccs == 6) return FrameStatus::unsupported;
  return FrameStatus::unknown_command;
}

// ---------------------------------------------------------------- server side

enum class SdoRequestKind : std::uint8_t { download, upload, abort };

struct SdoRequest {
  SdoRequestKind kind = SdoRequestKind::upload;
  ObjectAddress address{};
  std::uint32_t value = 0;  ///< download data masked to size, or the abort code
  std::uint8_t size = 0;    ///< download size 1..4 (0 for a download without size, 0x22)
};

/// Decode a client -> server frame addressed to `node` (0x600 + node).
constexpr FrameStatus decode_sdo_request(const can::Frame& f, std::uint8_t node, SdoRequest& out) {
  if (auto s = check_basic(f); s != FrameStatus::ok) return s;
  const CobIdParts parts = classify_cob_id(f.id);
  if (parts.function != CobFunction::sdo_request) return FrameStatus::unexpected_id;
  if (parts.node != node) return FrameStatus::node_mismatch;
  if (f.len != 8) return FrameStatus::wrong_length;
  const std::uint8_t cs = f.data[0];
  out.address = {static_cast<std::uint16_t>(get_le(&f.data[1], 2)), f.data[3]};
  const auto data = static_cast<std::uint32_t>(get_le(&f.data[4], 4));
  if ((cs & 0xF3) == 0x23) {
    out.kind = SdoRequestKind::download;
    out.size = static_cast<std::uint8_t>(4 - ((cs >> 2) & 0x3));
    out.value = detail::mask_to_size(data, out.size);
    return FrameStatus::ok;
  }
  if (cs == 0x22) {
    out.kind = SdoRequestKind::download;
    out.size = 0;
    out.value = data;
    return FrameStatus::ok;
  }
  if (cs == sdo_cs::upload_request) {
    out.kind = SdoRequestKind::upload;
    out.size = 0;
    out.value = 0;
    return FrameStatus::ok;
  }
  if (cs == sdo_cs::abort) {
    out.kind = SdoRequestKind::abort;
    out.size = 4;
    out.value = data;
    return FrameStatus::ok;
  }
  const std::uint8_t ccs = cs >> 5;
  if (cs == 0x21 || cs == 0x20 || ccs == 0 || ccs == 3 || ccs == 5 || ccs == 6)
    return FrameStatus::unsupported;
  return FrameStatus::unknown_command;
}

/// Server's confirmation of a download (0x60).
constexpr can::Frame encode_sdo_download_response(std::uint8_t node, ObjectAddress a) {
  if (!is_valid_node_id(node)) return can::Frame{};
  return detail::sdo_frame(sdo_response_cob_id(node), sdo_cs::download_response, a, 0);
}

/// Server's expedited upload response with `size` 1..4 bytes (0x4F..0x43);
/// size 0 sends 0x42 (size not indicated, 4 bytes).
constexpr can::Frame encode_sdo_upload_response(std::uint8_t node, ObjectAddress a, std::uint32_t value,
                                                std::uint8_t size) {
  if (!is_valid_node_id(node) || size > 4) return can::Frame{};
  const std::uint8_t cs = size == 0 ? sdo_cs::upload_size_not_indicated : sdo_upload_cs_for_size(size);
  return detail::sdo_frame(sdo_response_cob_id(node), cs, a,
                           detail::mask_to_size(value, size == 0 ? 4 : size));
}

// ---------------------------------------------------------------- the client

enum class SdoTransferState : std::uint8_t {
  idle,         ///< nothing requested (or the result was taken with clear())
  in_progress,  ///< request sent, waiting for the response
  succeeded,    ///< download confirmed / upload data in `value`
  aborted,      ///< the server aborted: code in `abort_code`
  timed_out,    ///< no response in time: send abort_frame() to tell the server
};

constexpr const char* to_string(SdoTransferState s) {
  switch (s) {
    case SdoTransferState::idle:
      return "idle";
    case SdoTransferState::in_progress:
      return "in progress";
    case SdoTransferState::succeeded:
      return "succeeded";
    case SdoTransferState::aborted:
      return "aborted by server";
    case SdoTransferState::timed_out:
      return "timed out";
  }
  return "unknown";
}

struct SdoTransfer {
  std::uint8_t node = 0;
  SdoTransferState state = SdoTransferState::idle;
  bool is_download = false;
  ObjectAddress address{};
  std::uint32_t value = 0;       ///< value written, or value read on success
  std::uint8_t size = 0;         ///< bytes written / read (0: server did not indicate)
  std::uint32_t abort_code = 0;  ///< on aborted: the server's code; on timed_out: 0x05040000
  std::uint64_t started_ns = 0;
  std::uint64_t deadline_ns = 0;
  std::uint64_t timeout_ns = 0;  ///< of each attempt
  std::uint8_t attempts = 0;     ///< requests sent for this transfer: 1, plus one per retry()
};

enum class [[nodiscard]] SdoStartStatus : std::uint8_t {
  started,
  busy,              ///< a transfer to that node is still in progress
  unknown_node,      ///< node not registered with add_node
  invalid_argument,  ///< size outside 1..4
  not_timed_out,     ///< retry() of a transfer that did not time out
};

/// Expedited SDO client for up to `Capacity` servers, one transfer per server
/// at a time. It builds frames, the caller sends them; time is passed in.
///
/// Retries and late responses. Expedited SDO carries no sequence number: a
/// response names only its object (index, sub-index) and its kind. After a
/// timeout the caller may retry() the same request; the response to the
/// timed-out attempt may still arrive later (it was delayed, not lost). The
/// client remembers, per node, the request that timed out and how many of its
/// responses may still be on the way, and rejects them as stale_response while
/// another request is in progress or none is:
///   - a response for that object while a transfer to another object, or none,
///     is in progress: stale_response (not multiplexer_mismatch / not_requested);
///   - while the same request is retried: accepted (any attempt's answer
///     confirms that request: a download writes the same value again);
///   - while a different request to the same object is in progress (e.g. the
///     PDO COB-ID written invalid, then valid): the first such response is taken
///     as the stale one. If the earlier attempt's request was lost rather than
///     its response, this swallows the real answer once and costs one timeout and
///     retry, never a wrong confirmation.
/// A server answers its requests in order, and one node's frames of one COB-ID
/// reach the bus in order: once an answer for another object (a later request) is
/// accepted, no answer to the earlier one can still come in order, and it no longer
/// holds up a write to the same object. (Without this, a request lost on the way
/// out -- whose answer never comes -- would leave its object marked for good.) Should
/// one come all the same (a gateway reordering frames), it is still counted as
/// stale_response while no transfer to its object is in progress.
template <std::size_t Capacity>
class SdoClient {
 public:
  bool add_node(std::uint8_t node) {
    if (!is_valid_node_id(node) || find(node) != nullptr || count_ == Capacity) return false;
    stale_[count_] = Stale{};
    transfers_[count_++] = SdoTransfer{node};
    return true;
  }

  /// Start a write; `request` receives the frame to send.
  SdoStartStatus start_download(std::uint8_t node, ObjectAddress a, std::uint32_t value, std::uint8_t size,
                                std::uint64_t now_ns, std::uint64_t timeout_ns, can::Frame& request) {
    if (size < 1 || size > 4) return SdoStartStatus::invalid_argument;
    SdoTransfer* t = find(node);
    if (t == nullptr) return SdoStartStatus::unknown_node;
    if (t->state == SdoTransferState::in_progress) return SdoStartStatus::busy;
    note_abandoned(*t);
    *t = SdoTransfer{
        node,   SdoTransferState::in_progress, true,       a, detail::mask_to_size(value, size), size, 0,
        now_ns, now_ns + timeout_ns,           timeout_ns, 1};
    request = encode_sdo_download_request(node, a, value, size);
    return SdoStartStatus::started;
  }

  /// Start a read; `request` receives the frame to send.
  SdoStartStatus start_upload(std::uint8_t node, ObjectAddress a, std::uint64_t now_ns,
                              std::uint64_t timeout_ns, can::Frame& request) {
    SdoTransfer* t = find(node);
    if (t == nullptr) return SdoStartStatus::unknown_node;
    if (t->state == SdoTransferState::in_progress) return SdoStartStatus::busy;
    note_abandoned(*t);
    *t = SdoTransfer{node,   SdoTransferState::in_progress, false,      a, 0, 0, 0,
                     now_ns, now_ns + timeout_ns,           timeout_ns, 1};
    request = encode_sdo_upload_request(node, a);
    return SdoStartStatus::started;
  }

  /// Send the request of a timed-out transfer again (same object, value and
  /// timeout, a new deadline from now); `request` receives the frame. The timed-out
  /// attempt's response, should it still come, is then a stale one (see above).
  /// Counted in retries(); the transfer's `attempts` goes up by one.
  SdoStartStatus retry(std::uint8_t node, std::uint64_t now_ns, can::Frame& request) {
    SdoTransfer* t = find(node);
    if (t == nullptr) return SdoStartStatus::unknown_node;
    if (t->state != SdoTransferState::timed_out) return SdoStartStatus::not_timed_out;
    note_unanswered(*t);
    t->state = SdoTransferState::in_progress;
    t->abort_code = 0;
    t->deadline_ns = now_ns + t->timeout_ns;
    if (t->attempts < UINT8_MAX) ++t->attempts;
    if (retries_ != UINT32_MAX) ++retries_;
    request = t->is_download ? encode_sdo_download_request(node, t->address, t->value, t->size)
                             : encode_sdo_upload_request(node, t->address);
    return SdoStartStatus::started;
  }

  /// Feed a received frame. Frames that are not SDO responses give unexpected_id;
  /// a late response to a request that timed out gives stale_response (see above);
  /// otherwise a response from a node with no transfer in progress gives not_requested,
  /// a response to another object multiplexer_mismatch, a download ack to an
  /// upload (or data to a download) unknown_command. Rejected frames leave the
  /// transfer untouched (it may still time out).
  FrameStatus on_frame(const can::Frame& f, std::uint64_t now_ns) {
    (void)now_ns;
    if (auto s = check_basic(f); s != FrameStatus::ok) return counters_.record(s);
    const CobIdParts parts = classify_cob_id(f.id);
    if (parts.function != CobFunction::sdo_response) return counters_.record(FrameStatus::unexpected_id);
    SdoTransfer* t = find(parts.node);
    if (t == nullptr) return counters_.record(FrameStatus::node_mismatch);
    SdoResponse r;
    const FrameStatus s = decode_sdo_response(f, parts.node, r);
    if (s != FrameStatus::ok) return counters_.record(s);
    Stale& stale = stale_[static_cast<std::size_t>(t - transfers_.data())];
    const bool for_stale = r.address == stale.request.address;
    const bool current = t->state == SdoTransferState::in_progress && r.address == t->address;
    if (for_stale && stale.pending > 0 && (!current || !stale.request.same_request(*t))) {
      --stale.pending;
      return counters_.record(FrameStatus::stale_response);
    }
    if (for_stale && stale.out_of_order > 0 && !current) {
      --stale.out_of_order;
      return counters_.record(FrameStatus::stale_response);
    }
    if (t->state != SdoTransferState::in_progress) return counters_.record(FrameStatus::not_requested);
    // CiA 301: an abort may carry the multiplexer of the transfer; we require it to match too.
    if (!current) return counters_.record(FrameStatus::multiplexer_mismatch);
    switch (r.kind) {
      case SdoResponseKind::abort:
        t->state = SdoTransferState::aborted;
        t->abort_code = r.value;
        break;
      case SdoResponseKind::download_ack:
        if (!t->is_download) return counters_.record(FrameStatus::unknown_command);
        t->state = SdoTransferState::succeeded;
        break;
      case SdoResponseKind::upload_data:
        if (t->is_download) return counters_.record(FrameStatus::unknown_command);
        t->state = SdoTransferState::succeeded;
        t->value = r.value;
        t->size = r.size;
        break;
    }
    if (stale.pending > 0 && !(stale.request.address == t->address)) {  // in order: see above
      const unsigned n = unsigned{stale.out_of_order} + stale.pending;
      stale.out_of_order = static_cast<std::uint8_t>(n < UINT8_MAX ? n : UINT8_MAX);
      stale.pending = 0;
    }
    return counters_.record(FrameStatus::ok);
  }

  /// Time out transfers whose deadline passed. Returns how many timed out now;
  /// for each, retry(node) sends the request again, or abort_frame(node) is the
  /// abort the caller should send when it gives up.
  std::size_t update(std::uint64_t now_ns) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < count_; ++i) {
      SdoTransfer& t = transfers_[i];
      if (t.state == SdoTransferState::in_progress && now_ns > t.deadline_ns) {
        t.state = SdoTransferState::timed_out;
        t.abort_code = sdo_abort::protocol_timed_out;
        ++n;
      }
    }
    return n;
  }

  /// Abort frame (client -> server, 0x05040000) for the transfer of `node`.
  can::Frame abort_frame(std::uint8_t node) const {
    const SdoTransfer* t = transfer(node);
    if (t == nullptr) return can::Frame{};
    return encode_sdo_abort(node, t->address, sdo_abort::protocol_timed_out);
  }

  const SdoTransfer* transfer(std::uint8_t node) const {
    for (std::size_t i = 0; i < count_; ++i)
      if (transfers_[i].node == node) return &transfers_[i];
    return nullptr;
  }
  /// Forget a finished transfer (state back to idle). An in-progress one is kept.
  /// A timed-out one given up this way leaves its response expected as stale.
  void clear(std::uint8_t node) {
    SdoTransfer* t = find(node);
    if (t == nullptr || t->state == SdoTransferState::in_progress) return;
    note_abandoned(*t);
    *t = SdoTransfer{node};
  }
  /// Give up the transfer of `node` whatever its state: the server rebooted (boot-up
  /// message), so its answer to the request in flight, if any, is no answer to a later
  /// request. That answer may still come -- the request may have reached the server after
  /// its reboot -- and is then rejected as stale, as after a timeout (see above).
  void cancel(std::uint8_t node) {
    SdoTransfer* t = find(node);
    if (t == nullptr) return;
    if (t->state == SdoTransferState::in_progress)
      note_unanswered(*t);
    else
      note_abandoned(*t);
    *t = SdoTransfer{node};
  }
  const FrameCounters& counters() const { return counters_; }
  /// Requests sent again by retry(), all nodes, since construction.
  std::uint32_t retries() const { return retries_; }
  /// Late responses rejected (the same as counters().count(FrameStatus::stale_response)).
  std::uint32_t stale_responses() const { return counters_.count(FrameStatus::stale_response); }

 private:
  /// The request of a timed-out attempt and how many of its responses may still arrive.
  struct StaleRequest {
    ObjectAddress address{};
    bool is_download = false;
    std::uint32_t value = 0;
    std::uint8_t size = 0;
    constexpr bool same_request(const SdoTransfer& t) const {
      return address == t.address && is_download == t.is_download &&
             (!is_download || (value == t.value && size == t.size));
    }
  };
  struct Stale {
    StaleRequest request{};
    std::uint8_t pending = 0;       ///< answers that may still come, in order
    std::uint8_t out_of_order = 0;  ///< answers that could only come out of order (see above)
  };
  Stale& stale_of(const SdoTransfer& t) { return stale_[static_cast<std::size_t>(&t - transfers_.data())]; }
  /// One more attempt of `t` went unanswered in its time: its response may still come.
  void note_unanswered(const SdoTransfer& t) {
    Stale& st = stale_of(t);
    if (st.pending == 0 || !st.request.same_request(t)) {
      st.request = StaleRequest{t.address, t.is_download, t.value, t.size};
      st.pending = 0;
      st.out_of_order = 0;
    }
    if (st.pending < UINT8_MAX) ++st.pending;
  }
  /// `t` is replaced: if it timed out, its last attempt is unanswered too.
  void note_abandoned(const SdoTransfer& t) {
    if (t.state == SdoTransferState::timed_out) note_unanswered(t);
  }
  SdoTransfer* find(std::uint8_t node) {
    for (std::size_t i = 0; i < count_; ++i)
      if (transfers_[i].node == node) return &transfers_[i];
    return nullptr;
  }
  std::array<SdoTransfer, Capacity> transfers_{};
  std::array<Stale, Capacity> stale_{};
  std::size_t count_ = 0;
  FrameCounters counters_{};
  std::uint32_t retries_ = 0;
};

}  // namespace loom::canopen
