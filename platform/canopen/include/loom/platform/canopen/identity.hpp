#pragma once
// What a master checks before it configures a node (as CiA 302-2's boot-up of a
// slave does with 0x1F84..0x1F88): the device type 0x1000, read first, and the
// identity 0x1018 (vendor-ID, product code, revision, serial number), each against
// the expected device; and the names of the objects in a start-up failure, where a
// PDO mapping entry (0x1600:01 = 0x60400010) is named by the object it maps (0x6040:00).
#include <cstddef>
#include <cstdint>

#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sdo_sequence.hpp"

namespace loom::canopen {

namespace identity_object {
inline constexpr ObjectAddress device_type{0x1000, 0};
inline constexpr ObjectAddress vendor_id{0x1018, 1};
inline constexpr ObjectAddress product_code{0x1018, 2};
inline constexpr ObjectAddress revision_number{0x1018, 3};
inline constexpr ObjectAddress serial_number{0x1018, 4};
}  // namespace identity_object

/// The device a node must be. 0 means "not checked" for each field (CiA 302's convention for
/// 0x1F84..0x1F88); the device type is compared under `device_type_mask` (0x0000FFFF: any
/// device of the profile in the low 16 bits, e.g. 402).
struct ExpectedIdentity {
  std::uint32_t device_type = 0;
  std::uint32_t device_type_mask = 0xFFFFFFFFu;
  std::uint32_t vendor_id = 0;
  std::uint32_t product_code = 0;
  std::uint32_t revision_number = 0;
  std::uint32_t serial_number = 0;
  constexpr bool operator==(const ExpectedIdentity&) const = default;
};

/// The reads append_identity_checks adds at most.
inline constexpr std::size_t identity_check_count = 5;

/// Append the identity checks: 0x1000 always (first: with device_type 0 any value passes, but
/// the object must answer), then each 0x1018 field that is not 0. False if the list is full.
template <std::size_t C>
constexpr bool append_identity_checks(SdoWriteList<C>& list, const ExpectedIdentity& e) {
  bool ok = list.add_verify(identity_object::device_type, e.device_type, e.device_type == 0 ? 0 : e.device_type_mask);
  const std::uint32_t fields[4] = {e.vendor_id, e.product_code, e.revision_number, e.serial_number};
  for (std::uint8_t i = 0; i < 4; ++i)
    if (fields[i] != 0) ok = list.add_verify({0x1018, static_cast<std::uint8_t>(i + 1)}, fields[i]) && ok;
  return ok;
}

/// "device type", "vendor-ID", ... for the identity objects; nullptr for any other.
constexpr const char* identity_field_name(ObjectAddress a) {
  if (a == identity_object::device_type) return "device type";
  if (a == identity_object::vendor_id) return "vendor-ID";
  if (a == identity_object::product_code) return "product code";
  if (a == identity_object::revision_number) return "revision number";
  if (a == identity_object::serial_number) return "serial number";
  return nullptr;
}

/// True if `a` is an entry of a PDO mapping record (RPDO 0x1600-0x17FF, TPDO 0x1A00-0x1BFF,
/// sub-index 1..64) and `value` maps an object: `mapped` is then that object.
constexpr bool mapped_object_of(ObjectAddress a, std::uint32_t value, ObjectAddress& mapped) {
  const bool mapping = (a.index >= 0x1600 && a.index <= 0x17FF) || (a.index >= 0x1A00 && a.index <= 0x1BFF);
  if (!mapping || a.sub < 1 || a.sub > 64 || value == 0) return false;
  mapped = ObjectAddress{static_cast<std::uint16_t>(value >> 16), static_cast<std::uint8_t>(value >> 8)};
  return true;
}

/// The PDO a mapping or communication record belongs to: 1-based number, and whether it is
/// received by the node (RPDO). 0 if `index` is no PDO record.
constexpr unsigned pdo_number_of(std::uint16_t index, bool& receive) {
  receive = index < 0x1800;
  if (index >= 0x1400 && index <= 0x15FF) return index - 0x1400u + 1;
  if (index >= 0x1600 && index <= 0x17FF) return index - 0x1600u + 1;
  if (index >= 0x1800 && index <= 0x19FF) return index - 0x1800u + 1;
  if (index >= 0x1A00 && index <= 0x1BFF) return index - 0x1A00u + 1;
  return 0;
}

}  // namespace loom::canopen
