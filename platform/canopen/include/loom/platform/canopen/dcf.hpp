#pragma once
// A node's start-up configuration from its DCF (CiA 306 device configuration file: the
// device's EDS with a ParameterValue for every configured object), without heap and as
// constexpr, so that a DCF can become a table at build time (cmake: loom_add_dcf_header)
// or be read at run time into fixed storage.
//
// What is taken from the file:
//   - the expected identity: 0x1000 and 0x1018:01..04, ParameterValue or else DefaultValue
//     (CiA 302's "expected" objects; a field without either is not checked);
//   - the writes: every other sub-object with a ParameterValue and a writable AccessType
//     (rw, wo, rww, rwr), with the length of its DataType (1..4 bytes: expedited SDO), in the
//     order of the file's sections, except that
//       * each PDO's parameters (0x1400+n / 0x1600+n, 0x1800+n / 0x1A00+n) are written, at
//         the place of its first section, by the CiA 301 procedure: COB-ID with bit 31 (invalid),
//         mapping count 0, the mapping entries, the count, transmission type, inhibit time,
//         event timer, the COB-ID as configured;
//       * 0x1019 goes before 0x1006 (CiA 301: it may change only while 0x1006 is 0).
// Values: decimal, 0x hexadecimal or 0 octal, negative for signed types, and $NODEID+x or
// x+$NODEID (the node ID from the argument, else [DeviceComissioning] NodeID).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "loom/platform/canopen/identity.hpp"
#include "loom/platform/canopen/sdo_sequence.hpp"

namespace loom::canopen {

enum class [[nodiscard]] DcfError : std::uint8_t {
  none,
  syntax,            ///< a line that is neither [section], key=value, nor a ; comment
  bad_number,        ///< a value that is no CiA 306 integer
  unsupported_type,  ///< a configured object longer than 4 bytes (strings, domains, 64-bit)
  too_many_objects,  ///< more configured objects than the capacity
  no_node_id,        ///< $NODEID used, and no node ID given or in [DeviceComissioning]
};
constexpr const char* to_string(DcfError e) {
  switch (e) {
    case DcfError::none:
      return "none";
    case DcfError::syntax:
      return "not a [section], key=value or ; comment line";
    case DcfError::bad_number:
      return "not a number (decimal, 0x hex, 0 octal, $NODEID+)";
    case DcfError::unsupported_type:
      return "configured object longer than 4 bytes (expedited SDO only)";
    case DcfError::too_many_objects:
      return "more configured objects than the capacity";
    case DcfError::no_node_id:
      return "$NODEID without a node ID";
  }
  return "unknown";
}

struct [[nodiscard]] DcfStatus {
  DcfError error = DcfError::none;
  std::size_t line = 0;  ///< 1-based line of the error
  constexpr bool ok() const { return error == DcfError::none; }
};

/// A node's start-up configuration: what it must be, and what is written to it.
template <std::size_t Capacity>
struct DeviceConfiguration {
  ExpectedIdentity identity{};
  SdoWriteList<Capacity> writes{};
  std::uint8_t node_id = 0;  ///< the node ID the values were resolved with
};

template <std::size_t Capacity>
struct ParsedDcf {
  DeviceConfiguration<Capacity> config{};
  DcfStatus status{};
};

namespace dcf_detail {

constexpr char lower(char c) {
  return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
}
constexpr bool equal_nocase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (lower(a[i]) != lower(b[i])) return false;
  return true;
}
constexpr std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}
constexpr int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  c = lower(c);
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}
/// A plain integer: [-]decimal, [-]0x hex, [-]0 octal.
constexpr bool parse_plain(std::string_view s, std::int64_t& out) {
  s = trim(s);
  bool negative = false;
  if (!s.empty() && (s.front() == '-' || s.front() == '+')) {
    negative = s.front() == '-';
    s.remove_prefix(1);
  }
  if (s.empty()) return false;
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && lower(s[1]) == 'x') {
    base = 16;
    s.remove_prefix(2);
  } else if (s.size() > 1 && s[0] == '0') {
    base = 8;
    s.remove_prefix(1);
  }
  std::int64_t v = 0;
  for (char c : s) {
    const int d = hex_digit(c);
    if (d < 0 || d >= base) return false;
    v = v * base + d;
    if (v > 0xFFFFFFFFll) return false;
  }
  out = negative ? -v : v;
  return true;
}
/// A CiA 306 value: a plain integer, $NODEID, or the sum of the two in either order.
constexpr bool parse_value(std::string_view s, std::uint8_t node, bool& uses_node, std::int64_t& out) {
  s = trim(s);
  constexpr std::string_view tag = "$NODEID";
  std::int64_t sum = 0;
  uses_node = false;
  while (!s.empty()) {
    std::size_t plus = s.find('+', 1);
    const std::string_view term = trim(s.substr(0, plus));
    if (equal_nocase(term, tag)) {
      uses_node = true;
      sum += node;
    } else {
      std::int64_t v = 0;
      if (!parse_plain(term, v)) return false;
      sum += v;
    }
    if (plus == std::string_view::npos) break;
    s = s.substr(plus + 1);
  }
  out = sum;
  return true;
}
/// Bytes of a CiA 301 basic data type; 0 for the others (strings, domains, 40..64-bit).
constexpr std::uint8_t type_size(std::uint32_t type) {
  switch (type) {
    case 0x0001:  // BOOLEAN
    case 0x0002:  // INTEGER8
    case 0x0005:  // UNSIGNED8
      return 1;
    case 0x0003:  // INTEGER16
    case 0x0006:  // UNSIGNED16
      return 2;
    case 0x0010:  // INTEGER24
    case 0x0016:  // UNSIGNED24
      return 3;
    case 0x0004:  // INTEGER32
    case 0x0007:  // UNSIGNED32
    case 0x0008:  // REAL32 (the value is then its bit pattern)
      return 4;
    default:
      return 0;
  }
}
constexpr bool writable(std::string_view access) {
  return equal_nocase(access, "rw") || equal_nocase(access, "wo") || equal_nocase(access, "rww") ||
         equal_nocase(access, "rwr");
}
/// "1018" -> 0x1018, sub 0; "1018sub1" -> 0x1018, sub 1 (CiA 306: hex). False for other sections.
constexpr bool object_section(std::string_view name, std::uint16_t& index, std::uint8_t& sub) {
  if (name.size() < 4) return false;
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const int d = hex_digit(name[i]);
    if (d < 0) return false;
    v = v * 16 + static_cast<std::uint32_t>(d);
  }
  index = static_cast<std::uint16_t>(v);
  sub = 0;
  if (name.size() == 4) return true;
  if (name.size() < 8 || !equal_nocase(name.substr(4, 3), "sub")) return false;
  std::uint32_t s = 0;
  for (char c : name.substr(7)) {
    const int d = hex_digit(c);
    if (d < 0) return false;
    s = s * 16 + static_cast<std::uint32_t>(d);
    if (s > 0xFF) return false;
  }
  sub = static_cast<std::uint8_t>(s);
  return true;
}

/// One object section as read: what the writes and the identity need of it.
struct Section {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  bool is_object = false;
  std::uint32_t data_type = 0;
  std::string_view access{};
  std::string_view parameter_value{};
  std::string_view default_value{};
  std::uint32_t object_type = 7;
  std::size_t line = 0;
};

/// A configured sub-object, in file order.
struct Configured {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t size = 4;
  std::uint32_t value = 0;
  bool written = false;  ///< already emitted (PDO procedure)
};

template <std::size_t Cap>
struct Work {
  std::array<Configured, Cap> items{};
  std::size_t count = 0;
};

constexpr bool is_pdo_record(std::uint16_t index) {
  return index >= 0x1400 && index <= 0x1BFF;
}

}  // namespace dcf_detail

/// Parse a DCF. `node_id` resolves $NODEID (0: take [DeviceComissioning] NodeID).
template <std::size_t Capacity>
constexpr ParsedDcf<Capacity> parse_dcf(std::string_view text, std::uint8_t node_id = 0) {
  using namespace dcf_detail;
  ParsedDcf<Capacity> result{};
  const auto fail = [&](DcfError e, std::size_t line) {
    result.status = DcfStatus{e, line};
    return result;
  };
  // Pass 1: the node ID of [DeviceComissioning], unless given.
  if (node_id == 0) {
    std::string_view section{};
    std::size_t pos = 0;
    while (pos <= text.size()) {
      const std::size_t end = text.find('\n', pos);
      const std::string_view line = trim(text.substr(pos, end == std::string_view::npos ? text.size() - pos : end - pos));
      pos = end == std::string_view::npos ? text.size() + 1 : end + 1;
      if (!line.empty() && line.front() == '[' && line.back() == ']') {
        section = line.substr(1, line.size() - 2);
      } else if (equal_nocase(section, "DeviceComissioning")) {
        const std::size_t eq = line.find('=');
        std::int64_t v = 0;
        if (eq != std::string_view::npos && equal_nocase(trim(line.substr(0, eq)), "NodeID") &&
            parse_plain(line.substr(eq + 1), v) && v >= 1 && v <= 127)
          node_id = static_cast<std::uint8_t>(v);
      }
    }
  }
  result.config.node_id = node_id;
  // Pass 2: the object sections, one at a time.
  Work<Capacity> work{};
  Section current{};
  std::uint32_t identity[5] = {0, 0, 0, 0, 0};  // 0x1000, 0x1018:01..04
  DcfStatus error{};
  const auto finish = [&](const Section& s) {
    if (!s.is_object || !error.ok()) return;
    if (s.object_type != 7) return;  // a record's or array's header: its entries are the subN sections
    const bool identity_object = s.index == 0x1000 || (s.index == 0x1018 && s.sub >= 1 && s.sub <= 4);
    const std::string_view value_text = !s.parameter_value.empty() ? s.parameter_value : s.default_value;
    if (identity_object) {
      if (value_text.empty()) return;
      bool uses_node = false;
      std::int64_t v = 0;
      if (!parse_value(value_text, node_id, uses_node, v)) error = DcfStatus{DcfError::bad_number, s.line};
      else if (uses_node && node_id == 0) error = DcfStatus{DcfError::no_node_id, s.line};
      else identity[s.index == 0x1000 ? 0 : s.sub] = static_cast<std::uint32_t>(v);
      return;
    }
    if (s.parameter_value.empty() || !writable(s.access)) return;
    const std::uint8_t size = type_size(s.data_type);
    if (size == 0) {
      error = DcfStatus{DcfError::unsupported_type, s.line};
      return;
    }
    bool uses_node = false;
    std::int64_t v = 0;
    if (!parse_value(s.parameter_value, node_id, uses_node, v)) {
      error = DcfStatus{DcfError::bad_number, s.line};
      return;
    }
    if (uses_node && node_id == 0) {
      error = DcfStatus{DcfError::no_node_id, s.line};
      return;
    }
    if (work.count == Capacity) {
      error = DcfStatus{DcfError::too_many_objects, s.line};
      return;
    }
    const std::uint32_t mask = size == 4 ? 0xFFFFFFFFu : (std::uint32_t{1} << (8 * size)) - 1;
    work.items[work.count++] = Configured{s.index, s.sub, size, static_cast<std::uint32_t>(v) & mask, false};
  };
  std::size_t pos = 0, line_no = 0;
  while (pos <= text.size() && error.ok()) {
    const std::size_t end = text.find('\n', pos);
    const std::string_view line = trim(text.substr(pos, end == std::string_view::npos ? text.size() - pos : end - pos));
    pos = end == std::string_view::npos ? text.size() + 1 : end + 1;
    ++line_no;
    if (line.empty() || line.front() == ';' || line.front() == '#') continue;
    if (line.front() == '[') {
      if (line.back() != ']') return fail(DcfError::syntax, line_no);
      finish(current);
      current = Section{};
      current.line = line_no;
      current.is_object = object_section(line.substr(1, line.size() - 2), current.index, current.sub);
      continue;
    }
    const std::size_t eq = line.find('=');
    if (eq == std::string_view::npos) return fail(DcfError::syntax, line_no);
    if (!current.is_object) continue;
    const std::string_view key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
    std::int64_t n = 0;
    if (equal_nocase(key, "DataType")) {
      if (!parse_plain(value, n)) return fail(DcfError::bad_number, line_no);
      current.data_type = static_cast<std::uint32_t>(n);
    } else if (equal_nocase(key, "ObjectType")) {
      if (!parse_plain(value, n)) return fail(DcfError::bad_number, line_no);
      current.object_type = static_cast<std::uint32_t>(n);
    } else if (equal_nocase(key, "AccessType")) {
      current.access = value;
    } else if (equal_nocase(key, "ParameterValue")) {
      current.parameter_value = value;
    } else if (equal_nocase(key, "DefaultValue")) {
      current.default_value = value;
    }
  }
  finish(current);
  if (!error.ok()) return fail(error.error, error.line);
  ExpectedIdentity& id = result.config.identity;
  id.device_type = identity[0];
  id.vendor_id = identity[1];
  id.product_code = identity[2];
  id.revision_number = identity[3];
  id.serial_number = identity[4];

  // The writes, in file order; a PDO's parameters as the CiA 301 procedure at its first section.
  SdoWriteList<Capacity>& out = result.config.writes;
  const auto find = [&](std::uint16_t index, std::uint8_t sub) -> Configured* {
    for (std::size_t i = 0; i < work.count; ++i)
      if (work.items[i].index == index && work.items[i].sub == sub) return &work.items[i];
    return nullptr;
  };
  const auto emit = [&](Configured* c) {
    if (c == nullptr || c->written) return;
    c->written = true;
    out.add({c->index, c->sub}, c->value, c->size);
  };
  for (std::size_t i = 0; i < work.count; ++i) {
    Configured& c = work.items[i];
    if (c.written) continue;
    if (is_pdo_record(c.index)) {
      const bool receive = c.index < 0x1800;
      const std::uint16_t k = static_cast<std::uint16_t>((c.index - (receive ? 0x1400 : 0x1800)) & 0x1FF);
      const std::uint16_t comm = static_cast<std::uint16_t>((receive ? 0x1400 : 0x1800) + k);
      const std::uint16_t map = static_cast<std::uint16_t>((receive ? 0x1600 : 0x1A00) + k);
      Configured* cob = find(comm, 1);
      if (cob != nullptr) out.add({comm, 1}, cob->value | pdo_cob_id_invalid_bit, 4);
      Configured* count = find(map, 0);
      if (count != nullptr) {
        out.add({map, 0}, 0, 1);
        for (unsigned s = 1; s <= 64 && s <= count->value; ++s) emit(find(map, static_cast<std::uint8_t>(s)));
        emit(count);
      }
      for (unsigned s = 1; s <= 64; ++s) emit(find(map, static_cast<std::uint8_t>(s)));  // entries beyond the count
      for (unsigned s = 2; s <= 0xFE; ++s) emit(find(comm, static_cast<std::uint8_t>(s)));  // type, inhibit, timer
      emit(cob);
      continue;
    }
    if (c.index == 0x1006) emit(find(0x1019, 0));  // 0x1019 only while 0x1006 is 0
    emit(&c);
  }
  if (out.overflowed) return fail(DcfError::too_many_objects, line_no);
  return result;
}

}  // namespace loom::canopen
