#pragma once
// Why a received frame was accepted or rejected. Every decoder in canopen/,
// cia402/ and mit/ returns one of these instead of trusting the wire, and the
// consumers count them per status so the supervisor can see a noisy bus.
#include <array>
#include <cstddef>
#include <cstdint>

#include "loom/platform/can/frame.hpp"

namespace loom::canopen {

enum class [[nodiscard]] FrameStatus : std::uint8_t {
  ok = 0,
  wrong_length,          ///< data length not the one the frame kind (or PDO mapping) requires
  rtr,                   ///< remote request where a data frame was expected
  unexpected_id,         ///< identifier is not one this decoder handles
  extended_id,           ///< 29-bit identifier (CANopen here uses 11-bit COB-IDs only)
  fd_not_expected,       ///< CAN FD frame where a classic frame was expected
  malformed,             ///< frame violates ISO 11898-1 (loom::can::is_well_formed is false)
  not_requested,         ///< SDO response while no transfer to that node is in progress
  node_mismatch,         ///< node ID in the identifier or payload differs from the expected one
  multiplexer_mismatch,  ///< SDO response for another index/sub-index than the one requested
  unknown_command,       ///< command specifier / state byte not defined (or not supported here)
  unsupported,           ///< defined by the standard but outside this subset (e.g. segmented SDO)
  invalid_argument,      ///< an encode argument out of its range (node 0, length > 4, ...)
  /// SDO response to the object of a request that timed out and was retried or given up: a late
  /// answer to that earlier request, not the answer to the transfer now in progress.
  stale_response,
};
inline constexpr std::size_t frame_status_count = 14;

constexpr const char* to_string(FrameStatus s) {
  switch (s) {
    case FrameStatus::ok:
      return "ok";
    case FrameStatus::wrong_length:
      return "wrong length";
    case FrameStatus::rtr:
      return "remote request frame";
    case FrameStatus::unexpected_id:
      return "unexpected identifier";
    case FrameStatus::extended_id:
      return "extended identifier";
    case FrameStatus::fd_not_expected:
      return "CAN FD frame where classic expected";
    case FrameStatus::malformed:
      return "malformed frame";
    case FrameStatus::not_requested:
      return "response never requested";
    case FrameStatus::node_mismatch:
      return "node ID mismatch";
    case FrameStatus::multiplexer_mismatch:
      return "SDO index/sub-index mismatch";
    case FrameStatus::unknown_command:
      return "unknown command or state";
    case FrameStatus::unsupported:
      return "unsupported (outside the implemented subset)";
    case FrameStatus::invalid_argument:
      return "invalid argument";
    case FrameStatus::stale_response:
      return "late SDO response to a retried request";
  }
  return "unknown status";
}

/// One counter per FrameStatus, so "how many RTR frames did we drop" is a lookup.
struct FrameCounters {
  std::array<std::uint32_t, frame_status_count> by_status{};
  constexpr FrameStatus record(FrameStatus s) {
    auto& c = by_status[static_cast<std::size_t>(s)];
    if (c != UINT32_MAX) ++c;  // saturate rather than wrap
    return s;
  }
  constexpr std::uint32_t count(FrameStatus s) const { return by_status[static_cast<std::size_t>(s)]; }
  constexpr std::uint32_t rejected() const {
    std::uint32_t n = 0;
    for (std::size_t i = 1; i < frame_status_count; ++i) n += by_status[i];
    return n;
  }
};

/// The checks every classic-CAN CANopen decoder makes first: well formed,
/// 11-bit, data frame, classic unless `allow_fd`. Length and ID come after.
constexpr FrameStatus check_basic(const can::Frame& f, bool allow_fd = false) {
  if (!can::is_well_formed(f)) return FrameStatus::malformed;
  if (f.extended) return FrameStatus::extended_id;
  if (f.rtr) return FrameStatus::rtr;
  if (f.fd && !allow_fd) return FrameStatus::fd_not_expected;
  return FrameStatus::ok;
}

// Little-endian helpers (CiA 301 transmits every multi-byte value LSB first).
constexpr void put_le(std::uint8_t* out, std::uint64_t v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
constexpr std::uint64_t get_le(const std::uint8_t* in, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(in[i]) << (8 * i);
  return v;
}

}  // namespace loom::canopen
