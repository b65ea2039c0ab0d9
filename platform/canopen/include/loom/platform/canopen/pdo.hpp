#pragma once
// Process data objects (CiA 301 7.2.2). A PDO's content is given by its mapping
// table (objects 0x1600.. for RPDOs, 0x1A00.. for TPDOs): entries
// `index << 16 | sub << 8 | bits`, packed in order, bit-contiguous, least
// significant bit first (CiA 301 7.4.8.8 Table 75: byte 0 bit 0 first).
// Entries may have any length 1..64 bits, so odd mappings (1, 3, 12 bits) work.
// Classic PDOs carry up to 64 bits; CANopen FD (CiA 1301) up to 512.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "loom/platform/can/frame.hpp"
#include "loom/platform/canopen/frame_status.hpp"

namespace loom::canopen {

constexpr std::uint32_t pdo_mapping_entry(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
  return static_cast<std::uint32_t>(index) << 16 | static_cast<std::uint32_t>(sub) << 8 | bits;
}
constexpr std::uint16_t pdo_entry_index(std::uint32_t e) {
  return static_cast<std::uint16_t>(e >> 16);
}
constexpr std::uint8_t pdo_entry_sub(std::uint32_t e) {
  return static_cast<std::uint8_t>(e >> 8);
}
constexpr std::uint8_t pdo_entry_bits(std::uint32_t e) {
  return static_cast<std::uint8_t>(e);
}

inline constexpr std::uint16_t pdo_classic_max_bits = 64;
inline constexpr std::uint16_t pdo_fd_max_bits = 512;

/// Smallest CAN FD length (DLC step) that holds n bytes; 0 if n > 64.
constexpr std::uint8_t fd_length_for(std::size_t n) {
  constexpr std::uint8_t steps[] = {12, 16, 20, 24, 32, 48, 64};
  if (n <= 8) return static_cast<std::uint8_t>(n);
  for (std::uint8_t s : steps)
    if (n <= s) return s;
  return 0;
}

enum class [[nodiscard]] PdoMappingStatus : std::uint8_t { ok, full, bad_entry_length, too_long };

/// A PDO mapping table of up to `MaxEntries` entries (CiA 301 allows 64).
template <std::size_t MaxEntries>
struct PdoMapping {
  std::array<std::uint32_t, MaxEntries> entries{};
  std::size_t count = 0;
  bool fd = false;  ///< CANopen FD PDO: up to 512 bits instead of 64

  constexpr std::uint16_t max_bits() const { return fd ? pdo_fd_max_bits : pdo_classic_max_bits; }

  /// Append an entry; refuses (and leaves the table unchanged) when the table is
  /// full, the entry length is 0 or > 64 bits, or the PDO would get too long.
  constexpr PdoMappingStatus add(std::uint32_t entry) {
    if (count == MaxEntries) return PdoMappingStatus::full;
    const std::uint8_t bits = pdo_entry_bits(entry);
    if (bits == 0 || bits > 64) return PdoMappingStatus::bad_entry_length;
    if (total_bits() + bits > max_bits()) return PdoMappingStatus::too_long;
    entries[count++] = entry;
    return PdoMappingStatus::ok;
  }
  constexpr PdoMappingStatus add(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
    return add(pdo_mapping_entry(index, sub, bits));
  }
  constexpr std::uint16_t total_bits() const {
    std::uint16_t n = 0;
    for (std::size_t i = 0; i < count; ++i) n = static_cast<std::uint16_t>(n + pdo_entry_bits(entries[i]));
    return n;
  }
  /// Bytes the PDO carries: ceil(bits / 8).
  constexpr std::uint8_t byte_length() const { return static_cast<std::uint8_t>((total_bits() + 7) / 8); }
  /// Length on the wire: byte_length, rounded up to a CAN FD length for FD PDOs.
  constexpr std::uint8_t frame_length() const { return fd ? fd_length_for(byte_length()) : byte_length(); }
  /// Position of entry i (0-based) in the mapping, or count if absent.
  constexpr std::size_t find(std::uint16_t index, std::uint8_t sub) const {
    for (std::size_t i = 0; i < count; ++i)
      if (pdo_entry_index(entries[i]) == index && pdo_entry_sub(entries[i]) == sub) return i;
    return count;
  }
};

namespace detail {
constexpr void put_bits(std::uint8_t* out, std::size_t bit_pos, std::uint64_t v, std::uint8_t bits) {
  for (std::uint8_t i = 0; i < bits; ++i, ++bit_pos) {
    const auto mask = static_cast<std::uint8_t>(1u << (bit_pos % 8));
    if ((v >> i) & 1u)
      out[bit_pos / 8] = static_cast<std::uint8_t>(out[bit_pos / 8] | mask);
    else
      out[bit_pos / 8] = static_cast<std::uint8_t>(out[bit_pos / 8] & ~mask);
  }
}
constexpr std::uint64_t get_bits(const std::uint8_t* in, std::size_t bit_pos, std::uint8_t bits) {
  std::uint64_t v = 0;
  for (std::uint8_t i = 0; i < bits; ++i, ++bit_pos)
    if ((in[bit_pos / 8] >> (bit_pos % 8)) & 1u) v |= std::uint64_t{1} << i;
  return v;
}
}  // namespace detail

/// Sign-extend the low `bits` bits of a raw PDO value (for INTEGERn entries).
constexpr std::int64_t pdo_sign_extend(std::uint64_t raw, std::uint8_t bits) {
  if (bits == 0 || bits >= 64) return static_cast<std::int64_t>(raw);
  const std::uint64_t m = std::uint64_t{1} << (bits - 1);
  raw &= (m << 1) - 1;
  return static_cast<std::int64_t>((raw ^ m) - m);
}

/// Pack `values` (one raw value per mapping entry, in mapping order; bits above an
/// entry's length are dropped) into a PDO frame with identifier `cob_id`.
/// Returns invalid_argument (and an empty frame) if values.size() != mapping.count.
template <std::size_t N>
constexpr FrameStatus encode_pdo(std::uint32_t cob_id, const PdoMapping<N>& mapping,
                                 std::span<const std::uint64_t> values, can::Frame& out) {
  out = can::Frame{};
  if (values.size() != mapping.count || cob_id > can::standard_id_max) return FrameStatus::invalid_argument;
  out.id = cob_id;
  out.fd = mapping.fd && mapping.frame_length() > 0;
  out.len = mapping.frame_length();
  std::size_t pos = 0;
  for (std::size_t i = 0; i < mapping.count; ++i) {
    const std::uint8_t bits = pdo_entry_bits(mapping.entries[i]);
    detail::put_bits(out.data.data(), pos, values[i], bits);
    pos += bits;
  }
  return FrameStatus::ok;
}

/// Unpack a received PDO into `values` (raw, zero-extended; use pdo_sign_extend for
/// signed entries). The frame must have exactly the mapped length (CiA 301 EMCY
/// 0x8210 / 0x8220 are the slave-side equivalents), an FD frame only for an FD mapping.
template <std::size_t N>
constexpr FrameStatus decode_pdo(const can::Frame& f, std::uint32_t cob_id, const PdoMapping<N>& mapping,
                                 std::span<std::uint64_t> values) {
  if (auto s = check_basic(f, mapping.fd); s != FrameStatus::ok) return s;
  if (f.id != cob_id) return FrameStatus::unexpected_id;
  if (values.size() < mapping.count) return FrameStatus::invalid_argument;
  const bool length_ok = f.fd ? f.len == mapping.frame_length() : f.len == mapping.byte_length();
  if (!length_ok) return FrameStatus::wrong_length;
  std::size_t pos = 0;
  for (std::size_t i = 0; i < mapping.count; ++i) {
    const std::uint8_t bits = pdo_entry_bits(mapping.entries[i]);
    values[i] = detail::get_bits(f.data.data(), pos, bits);
    pos += bits;
  }
  return FrameStatus::ok;
}

}  // namespace loom::canopen
