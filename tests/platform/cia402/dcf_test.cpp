// A DCF of the simulated drive with loom's built-in start-up values
// (tests/data/canopen/loom_panda_joint1.dcf), parsed at build time into a table
// (loom_add_dcf_header): it gives exactly the built-in writes, and the start-up sequence
// built from it checks the identity the file names before it writes.
#include <doctest/doctest.h>

#include "loom/dcf/panda_joint1.hpp"
#include "loom/platform/cia402/startup.hpp"
#include "loom/platform/controller/panda_bus_plan.hpp"

using namespace loom;

TEST_CASE("a DCF of loom's own configuration gives the built-in start-up writes, byte for byte") {
  const cia402::DriveConfig joint1 = controller::make_panda_config(2, false, busplan::Protocol::cia402).joints[0].drive;
  const cia402::StartupWrites built_in = cia402::make_startup_writes(joint1);
  const canopen::SdoWriteList<43>& from_dcf = dcf::panda_joint1.writes;
  REQUIRE(from_dcf.count == built_in.count);
  for (std::size_t i = 0; i < built_in.count; ++i) {
    CAPTURE(i);
    CHECK(from_dcf.writes[i] == built_in.writes[i]);
  }
  CHECK(dcf::panda_joint1.node_id == 1);
  CHECK(dcf::panda_joint1.identity.device_type == 0x00020192);
  CHECK(dcf::panda_joint1.identity.vendor_id == 0x4C4F4F4D);
  CHECK(dcf::panda_joint1.identity.product_code == 0x402);
  CHECK(dcf::panda_joint1.identity.revision_number == 0x00010000);
  CHECK(dcf::panda_joint1.identity.serial_number == 1);
}

TEST_CASE("the start-up sequence: identity reads first, then the configuration given (or the built-in one)") {
  cia402::DriveConfig c = controller::make_panda_config(2, false, busplan::Protocol::cia402).joints[0].drive;
  c.identity = dcf::panda_joint1.identity;
  c.configuration = std::span<const canopen::SdoWrite>(dcf::panda_joint1.writes.writes.data(),
                                                       dcf::panda_joint1.writes.count);
  const cia402::StartupWrites s = cia402::make_startup_sequence(c);
  CHECK_FALSE(s.overflowed);
  REQUIRE(s.count == 5 + dcf::panda_joint1.writes.count);
  CHECK(s.writes[0].address == canopen::ObjectAddress{0x1000, 0});
  CHECK(s.writes[0].access == canopen::SdoAccess::verify);
  CHECK(s.writes[4].address == canopen::ObjectAddress{0x1018, 4});
  CHECK(s.writes[5] == dcf::panda_joint1.writes.writes[0]);
  // Without a configuration: the built-in writes behind the checks of the default identity
  // (any CiA 402 device: 0x1000 under the mask 0x0000FFFF).
  cia402::DriveConfig d;
  const cia402::StartupWrites t = cia402::make_startup_sequence(d);
  REQUIRE(t.count == 1 + cia402::make_startup_writes(d).count);
  CHECK(t.writes[0].value == 0x192);
  CHECK(t.writes[0].mask == 0xFFFF);
  CHECK(t.writes[1] == cia402::make_startup_writes(d).writes[0]);
}
