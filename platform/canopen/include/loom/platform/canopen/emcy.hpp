#pragma once
// Emergency objects (CiA 301 7.2.7): id 0x080 + node, 8 bytes
// [error code u16 LE, error register (object 0x1001), 5 manufacturer bytes].
// Error code 0x0000 means "error reset / no error".
#include <array>
#include <cstddef>
#include <cstdint>

#include "loom/platform/can/frame.hpp"
#include "loom/platform/canopen/cob_id.hpp"
#include "loom/platform/canopen/frame_status.hpp"

namespace loom::canopen {

/// Error register 0x1001 bits (CiA 301 7.5.2.2), byte 2 of every EMCY. Bit 0 is set
/// whenever any other is.
namespace error_register {
inline constexpr std::uint8_t generic = 0x01;
inline constexpr std::uint8_t current = 0x02;
inline constexpr std::uint8_t voltage = 0x04;
inline constexpr std::uint8_t temperature = 0x08;
inline constexpr std::uint8_t communication = 0x10;
inline constexpr std::uint8_t device_profile = 0x20;
inline constexpr std::uint8_t manufacturer = 0x80;
}  // namespace error_register

struct EmcyMessage {
  std::uint8_t node = 0;
  std::uint16_t error_code = 0;
  std::uint8_t error_register = 0;
  std::array<std::uint8_t, 5> vendor{};
  constexpr bool is_error_reset() const { return error_code == 0; }
};

/// Error code classes (upper byte of the code, CiA 301 Table 21) for messages.
constexpr const char* emcy_error_class(std::uint16_t code) {
  if (code == 0) return "error reset / no error";
  switch (code >> 8) {
    case 0x10:
      return "generic error";
    case 0x20:
    case 0x21:
    case 0x22:
    case 0x23:
      return "current";
    case 0x30:
    case 0x31:
    case 0x32:
    case 0x33:
      return "voltage";
    case 0x40:
    case 0x41:
    case 0x42:
      return "temperature";
    case 0x50:
      return "device hardware";
    case 0x60:
    case 0x61:
    case 0x62:
    case 0x63:
      return "device software";
    case 0x70:
      return "additional modules";
    case 0x80:
    case 0x81:
    case 0x82:
      return "monitoring / communication";
    case 0x90:
      return "external error";
    case 0xF0:
      return "additional functions";
    case 0xFF:
      return "device specific";
    default:
      return "unknown class";
  }
}

/// Slave side: build an EMCY frame.
constexpr can::Frame encode_emcy(const EmcyMessage& m) {
  can::Frame f = can::make_frame(emcy_cob_id(m.node), {});
  f.len = 8;
  put_le(&f.data[0], m.error_code, 2);
  f.data[2] = m.error_register;
  for (std::size_t i = 0; i < 5; ++i) f.data[3 + i] = m.vendor[i];
  return f;
}

/// Master side. Note that 0x080 itself is SYNC, not an EMCY (unexpected_id).
constexpr FrameStatus decode_emcy(const can::Frame& f, EmcyMessage& out) {
  if (auto s = check_basic(f); s != FrameStatus::ok) return s;
  const CobIdParts parts = classify_cob_id(f.id);
  if (parts.function != CobFunction::emcy) return FrameStatus::unexpected_id;
  if (f.len != 8) return FrameStatus::wrong_length;
  out.node = parts.node;
  out.error_code = static_cast<std::uint16_t>(get_le(&f.data[0], 2));
  out.error_register = f.data[2];
  for (std::size_t i = 0; i < 5; ++i) out.vendor[i] = f.data[3 + i];
  return FrameStatus::ok;
}

/// The class of an EMCY error code, from its high byte (CiA 301 v4.2, table 21
/// "Emergency error codes"; 0x86xx is CiA 402's "following error" group), for
/// operators' messages.
constexpr const char* emcy_class_name(std::uint16_t code) {
  if (code == 0) return "error reset";
  if ((code & 0xFF00u) == 0x8600u) return "monitoring: following error (CiA 402)";
  switch (code >> 12) {
    case 0x1: return "generic";
    case 0x2: return "current";
    case 0x3: return "voltage";
    case 0x4: return "temperature";
    case 0x5: return "device hardware";
    case 0x6: return "device software";
    case 0x7: return "additional modules";
    case 0x8: return (code & 0xFF00u) == 0x8100u ? "monitoring: communication" : "monitoring";
    case 0x9: return "external error";
    case 0xF: return (code & 0xFF00u) == 0xFF00u ? "device specific" : "additional functions";
    default: return "unknown";
  }
}

/// Per-node EMCY record for the supervisor: the latest message, whether an
/// error is active and how many EMCYs arrived. An error is active while the latest
/// EMCY names one (code != 0) or is an error reset (0x0000) whose error register still
/// shows errors (CiA 301 7.2.7.1: a reset of one error carries the errors that remain).
struct EmcyRecord {
  std::uint8_t node = 0;
  EmcyMessage latest{};
  bool active = false;
  std::uint32_t count = 0;
  std::uint64_t received_ns = 0;
};

/// EMCY consumer for up to `Capacity` nodes.
template <std::size_t Capacity>
class EmcyConsumer {
 public:
  bool add_node(std::uint8_t node) {
    if (!is_valid_node_id(node) || find(node) != nullptr || count_ == Capacity) return false;
    records_[count_++] = EmcyRecord{node, {}, false, 0, 0};
    return true;
  }
  /// ok for an EMCY of a watched node, node_mismatch for another node's, the decode status otherwise.
  FrameStatus on_frame(const can::Frame& f, std::uint64_t now_ns) {
    EmcyMessage m;
    const FrameStatus s = decode_emcy(f, m);
    if (s != FrameStatus::ok) return counters_.record(s);
    EmcyRecord* r = find(m.node);
    if (r == nullptr) return counters_.record(FrameStatus::node_mismatch);
    r->latest = m;
    r->active = !m.is_error_reset() || m.error_register != 0;
    ++r->count;
    r->received_ns = now_ns;
    ++total_;
    return counters_.record(FrameStatus::ok);
  }
  const EmcyRecord* record(std::uint8_t node) const {
    for (std::size_t i = 0; i < count_; ++i)
      if (records_[i].node == node) return &records_[i];
    return nullptr;
  }
  /// True if any watched node's latest EMCY is an error (not an error reset).
  bool any_active() const {
    for (std::size_t i = 0; i < count_; ++i)
      if (records_[i].active) return true;
    return false;
  }
  std::uint32_t total() const { return total_; }
  const FrameCounters& counters() const { return counters_; }

 private:
  EmcyRecord* find(std::uint8_t node) {
    for (std::size_t i = 0; i < count_; ++i)
      if (records_[i].node == node) return &records_[i];
    return nullptr;
  }
  std::array<EmcyRecord, Capacity> records_{};
  std::size_t count_ = 0;
  std::uint32_t total_ = 0;
  FrameCounters counters_{};
};

}  // namespace loom::canopen
