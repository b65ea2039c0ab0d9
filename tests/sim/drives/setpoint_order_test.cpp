// The virtual CiA 402 drive (sim/drives) with set-points that carry the SYNC counter
// (cia402 DriveConfig::sync_counter_overflow): a set-point is applied only by the SYNC it is
// for; one overtaken by the next set-point, or arriving after its SYNC, is dropped, counted and
// bridged as a lost one; without the counter the drive latches the last RPDO received.
// The drive is driven frame by frame (no bus timing): what it applied is read back over SDO
// (0x607A, the target position in effect).
#include <doctest/doctest.h>

#include <cstdint>

#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sdo_sequence.hpp"
#include "loom/platform/canopen/sync.hpp"
#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/cia402/objects.hpp"
#include "loom/sim/drives/virtual_drive.hpp"
#include "recording_bus.hpp"

using namespace loom;

namespace {

constexpr std::uint64_t period_ns = 1'000'000;
constexpr Scalar counts_per_rad = 10000;

struct Rig {
  cia402::DriveConfig cfg{};
  sim::drives::VirtualDrive drive;
  simtest::RecordingBus bus{true};  // what the drive answers
  std::uint64_t now = 0;
  canopen::SyncProducer sync{16};

  explicit Rig(std::uint8_t overflow, bool write_overflow = true) {
    cfg.node_id = 3;
    cfg.counts_per_rad = counts_per_rad;
    cfg.fd = true;
    cfg.sync_counter_overflow = overflow;
    sim::drives::VirtualDriveConfig vc;
    vc.drive = cfg;
    drive.configure(vc);
    drive.power_on(now, bus, 0);
    // RPDO1 as the master maps it (its default is controlword + target): with 0x2F00 if overflow set.
    canopen::SdoWriteList<16> mapping;
    REQUIRE(canopen::append_pdo_mapping_writes(mapping, canopen::PdoKind::rpdo, 1,
                                               canopen::rpdo_cob_id(1, cfg.node_id), cia402::command_mapping(cfg)));
    for (std::size_t i = 0; i < mapping.count; ++i)
      sdo_write(mapping.writes[i].address, mapping.writes[i].value, mapping.writes[i].size);
    if (write_overflow && overflow != 0) sdo_write(cia402::object::sync_counter_overflow, overflow, 1);
    deliver(canopen::encode_nmt(canopen::NmtCommand::start_remote_node, 0));
    for (const std::uint16_t cw : {std::uint16_t{0x06}, std::uint16_t{0x07}, std::uint16_t{0x0F}}) {
      setpoint(cw, 0, sync.upcoming());
      tick();
    }
    REQUIRE(drive.state() == cia402::DriveState::operation_enabled);
  }
  void deliver(const can::Frame& f) { drive.on_frame(f, now, bus, 0, 0); }
  void sdo_write(canopen::ObjectAddress a, std::uint32_t v, std::uint8_t size) {
    deliver(canopen::encode_sdo_download_request(cfg.node_id, a, v, size));
  }
  /// RPDO1 with controlword `cw`, target `counts`, for SYNC `counter`.
  can::Frame rpdo(std::uint16_t cw, std::int32_t counts, std::uint8_t counter) const {
    can::Frame f;
    REQUIRE(cia402::encode_command(cfg, cw, Scalar(counts) / counts_per_rad, counter, f) ==
            cia402::ScaleStatus::ok);
    return f;
  }
  void setpoint(std::uint16_t cw, std::int32_t counts, std::uint8_t counter) { deliver(rpdo(cw, counts, counter)); }
  /// The next SYNC, then time moves on one period.
  void tick() { sync_frame(sync.next()); }
  void sync_frame(const can::Frame& s) {
    deliver(s);
    drive.update(now, bus, 0);
    now += period_ns;
  }
  /// The target position in effect (SDO upload of 0x607A).
  std::int32_t applied() {
    bus.sent.clear();
    deliver(canopen::encode_sdo_upload_request(cfg.node_id, cia402::object::target_position));
    for (const can::Frame& f : bus.sent) {
      canopen::SdoResponse r;
      if (canopen::decode_sdo_response(f, cfg.node_id, r) == canopen::FrameStatus::ok)
        return static_cast<std::int32_t>(r.value);
    }
    FAIL("no SDO answer");
    return 0;
  }
};

}  // namespace

TEST_CASE("counter mirrored: each SYNC applies the set-point carrying its counter, across the wrap") {
  Rig r(16);
  for (int k = 1; k <= 40; ++k) {  // past the wrap 16 -> 1 twice
    r.setpoint(0x0F, 100 * k, r.sync.upcoming());
    r.tick();
    CHECK(r.applied() == 100 * k);
  }
  CHECK(r.drive.stale_setpoints() == 0);
}

TEST_CASE("an overtaken set-point is dropped: the newer one it arrived after is applied") {
  Rig r(16);
  r.setpoint(0x0F, 100, r.sync.upcoming());
  r.tick();
  const std::uint8_t late = r.sync.upcoming();
  const can::Frame older = r.rpdo(0x0F, 200, late);  // held back on the way ...
  r.tick();                                           // ... its SYNC goes by without it (bridged)
  CHECK(r.applied() == 100);
  r.setpoint(0x0F, 300, r.sync.upcoming());  // the next set-point arrives first,
  r.deliver(older);                          // then the older one
  CHECK(r.drive.stale_setpoints() == 1);
  r.tick();
  CHECK(r.applied() == 300);
  // Overtaken before its own SYNC came: the newer one is for the SYNC after it.
  const std::uint8_t c = r.sync.upcoming();
  const can::Frame a = r.rpdo(0x0F, 400, c);
  const can::Frame b = r.rpdo(0x0F, 500, static_cast<std::uint8_t>(c % 16 + 1));
  r.deliver(b);
  r.deliver(a);
  CHECK(r.drive.stale_setpoints() == 2);
  r.tick();  // SYNC c: the set-point latched is for the next SYNC: kept, not applied
  CHECK(r.applied() == 300);
  r.tick();  // SYNC c + 1 applies it
  CHECK(r.applied() == 500);
}

TEST_CASE("a set-point arriving after its SYNC is dropped; a repeat of the latched one is no news") {
  Rig r(16);
  r.setpoint(0x0F, 100, r.sync.upcoming());
  r.tick();
  const can::Frame late = r.rpdo(0x0F, 200, r.sync.upcoming());
  r.tick();
  r.deliver(late);  // for the SYNC that just went
  CHECK(r.drive.stale_setpoints() == 1);
  r.tick();
  CHECK(r.applied() == 100);
  // Delayed by five periods: still stale (the counter's half period is 8).
  const can::Frame five = r.rpdo(0x0F, 700, r.sync.upcoming());
  for (int k = 0; k < 5; ++k) r.tick();
  r.deliver(five);
  CHECK(r.drive.stale_setpoints() == 2);
  // An identical repeat of the latched set-point (a duplicated frame) is taken, not counted.
  const can::Frame now = r.rpdo(0x0F, 800, r.sync.upcoming());
  r.deliver(now);
  r.deliver(now);
  CHECK(r.drive.stale_setpoints() == 2);
  r.tick();
  CHECK(r.applied() == 800);
}

TEST_CASE("a late SYNC does not apply the next SYNC's set-point, nor move the counter back") {
  Rig r(16);
  r.setpoint(0x0F, 100, r.sync.upcoming());
  r.tick();
  const can::Frame sync_k = r.sync.next();  // SYNC k held back
  r.setpoint(0x0F, 200, r.sync.upcoming());  // the set-point for SYNC k + 1
  r.sync_frame(sync_k);                      // SYNC k arrives late, after it
  CHECK(r.applied() == 100);
  r.tick();  // SYNC k + 1
  CHECK(r.applied() == 200);
  CHECK(r.drive.stale_setpoints() == 0);
}

TEST_CASE("0x1019 not written: only a set-point for the SYNC just gone is known to be stale") {
  Rig r(16, false);
  // A SYNC with a counter byte where 0x1019 is 0 has the wrong length (CiA 301): EMCY 0x8240.
  CHECK(r.drive.last_emcy() == sim::drives::emcy_code::sync_length);
  r.setpoint(0x0F, 100, r.sync.upcoming());
  r.tick();
  const can::Frame late = r.rpdo(0x0F, 200, r.sync.upcoming());
  r.tick();
  r.deliver(late);
  CHECK(r.drive.stale_setpoints() == 1);
  r.setpoint(0x0F, 300, r.sync.upcoming());
  r.tick();
  CHECK(r.applied() == 300);
}

TEST_CASE("without the counter the drive latches the last RPDO received, whichever it is") {
  Rig r(0);
  r.setpoint(0x0F, 100, 0);
  r.tick();
  const can::Frame older = r.rpdo(0x0F, 200, 0);
  r.tick();
  r.setpoint(0x0F, 300, 0);
  r.deliver(older);
  r.tick();
  CHECK(r.applied() == 200);  // the older set-point: what the counter is there to prevent
  CHECK(r.drive.stale_setpoints() == 0);
}

TEST_CASE("0x1019 over SDO: 0 and 2..240 accepted, 1 and above 240 refused (CiA 301)") {
  Rig r(16);
  for (std::uint32_t v : {0u, 2u, 240u}) {
    r.bus.sent.clear();
    r.sdo_write(cia402::object::sync_counter_overflow, v, 1);
    REQUIRE(r.bus.sent.size() == 1);
    CHECK(r.bus.sent[0].data[0] == 0x60);  // download response
  }
  for (std::uint32_t v : {1u, 241u}) {
    r.bus.sent.clear();
    r.sdo_write(cia402::object::sync_counter_overflow, v, 1);
    REQUIRE(r.bus.sent.size() == 1);
    CHECK(r.bus.sent[0].data[0] == 0x80);  // abort
  }
}
