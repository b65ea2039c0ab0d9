// sim/drives' virtual CiA 402 drive on its own, as a master sees it: its object dictionary
// against its EDS (sim/drives/loom_virtual_drive.eds), SDO abort codes, EMCY and the error
// register, the NMT states, the watchdogs taken from 0x1006 / 0x1400:05, PDO transmission
// types. Frames are compared byte for byte with frames written out from CiA 301 / CiA 402.
#include <doctest/doctest.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "loom/platform/controller/panda_bus_plan.hpp"
#include "recording_bus.hpp"
#include "loom/platform/canopen/emcy.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sync.hpp"
#include "loom/sim/drives/virtual_drive.hpp"

using namespace loom;
using sim::drives::VirtualDrive;

namespace {

constexpr std::uint64_t ms = 1'000'000;

using simtest::RecordingBus;  // what the drive sends; frames reach it through on_frame

can::Frame bytes(std::uint32_t id, std::vector<std::uint8_t> b) {
  can::Frame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(b.size());
  for (std::size_t i = 0; i < b.size(); ++i) f.data[i] = b[i];
  return f;
}
std::vector<std::uint8_t> payload(const can::Frame& f) {
  return std::vector<std::uint8_t>(f.data.begin(), f.data.begin() + f.len);
}

/// One drive of the Panda plan (joint 1, node 1, classic CAN, CSP) with a bus and a clock.
struct Rig {
  VirtualDrive drive;
  RecordingBus bus{true};
  std::uint64_t now = 0;
  Scalar q = Scalar(0.25), qd = 0;
  explicit Rig(bool fd = false) {
    sim::drives::VirtualDriveConfig c;
    c.drive = controller::make_panda_config(2, fd, busplan::Protocol::cia402).joints[0].drive;
    drive.configure(c);
    drive.power_on(now, bus, q);
    bus.take();
  }
  std::uint8_t node() const { return drive.node_id(); }
  std::vector<can::Frame> send(const can::Frame& f) {
    drive.on_frame(f, now, bus, q, qd);
    return bus.take();
  }
  /// One SDO request, its single answer.
  can::Frame sdo(const can::Frame& request) {
    const auto out = send(request);
    REQUIRE(out.size() == 1);
    return out[0];
  }
  canopen::SdoResponse read(std::uint16_t index, std::uint8_t sub) {
    canopen::SdoResponse r;
    REQUIRE(canopen::decode_sdo_response(sdo(canopen::encode_sdo_upload_request(node(), {index, sub})), node(), r) ==
            canopen::FrameStatus::ok);
    return r;
  }
  canopen::SdoResponse write(std::uint16_t index, std::uint8_t sub, std::uint32_t value, std::uint8_t size) {
    canopen::SdoResponse r;
    REQUIRE(canopen::decode_sdo_response(sdo(canopen::encode_sdo_download_request(node(), {index, sub}, value, size)),
                                         node(), r) == canopen::FrameStatus::ok);
    return r;
  }
  void nmt(canopen::NmtCommand c) { send(canopen::encode_nmt(c, node())); }
  /// Advance the clock by `dt` (update() once, as the simulator does every cycle).
  std::vector<can::Frame> advance(std::uint64_t dt) {
    now += dt;
    drive.update(now, bus, q);
    drive.torque(q, qd, now);
    return bus.take();
  }
  std::vector<can::Frame> sync() { return send(canopen::encode_sync()); }
  std::vector<can::Frame> rpdo(std::uint16_t cw, std::int32_t target) {
    return send(bytes(0x200 + node(), {static_cast<std::uint8_t>(cw), static_cast<std::uint8_t>(cw >> 8),
                                      static_cast<std::uint8_t>(target), static_cast<std::uint8_t>(target >> 8),
                                      static_cast<std::uint8_t>(target >> 16), static_cast<std::uint8_t>(target >> 24)}));
  }
  /// NMT start, then shutdown / switch on / enable operation, one RPDO + SYNC per 1 ms.
  void enable() {
    nmt(canopen::NmtCommand::start_remote_node);
    const auto target = static_cast<std::int32_t>(std::lround(q * drive.config().drive.counts_per_rad));
    for (std::uint16_t cw : {0x06, 0x07, 0x0F}) {
      rpdo(cw, target);
      sync();
      advance(ms);
    }
    REQUIRE(drive.state() == cia402::DriveState::operation_enabled);
  }
};

std::vector<canopen::EmcyMessage> emcys(const std::vector<can::Frame>& frames) {
  std::vector<canopen::EmcyMessage> out;
  for (const can::Frame& f : frames) {
    canopen::EmcyMessage m;
    if (canopen::decode_emcy(f, m) == canopen::FrameStatus::ok) out.push_back(m);
  }
  return out;
}

// ------------------------------------------------------------------ the EDS, read as a tool would

struct EdsEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint16_t data_type = 0;
  std::string access;
  bool has_default = false;
  std::string default_value;
  bool pdo = false;
  bool has_limits = false;
  std::string low, high;
};
struct Eds {
  std::map<std::string, std::map<std::string, std::string>> sections;
  std::vector<EdsEntry> entries;
};

std::string trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  std::size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return s.substr(i);
}
std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

/// CiA 306 integer: decimal, 0x hex, with an optional $NODEID+ term.
std::int64_t eds_value(const std::string& text, std::uint8_t node) {
  std::string t = upper(trim(text));
  std::int64_t base = 0;
  if (t.rfind("$NODEID", 0) == 0) {
    base = node;
    t = trim(t.substr(7));
    if (t.empty()) return base;
    REQUIRE(t[0] == '+');
    t = trim(t.substr(1));
  }
  return base + std::strtoll(t.c_str(), nullptr, 0);
}

Eds read_eds(const char* path) {
  std::ifstream in(path);
  REQUIRE_MESSAGE(in.good(), "cannot open " << path);
  Eds eds;
  std::string line, section;
  while (std::getline(in, line)) {
    line = trim(line);
    if (line.empty() || line[0] == ';') continue;
    if (line.front() == '[') {
      section = upper(line.substr(1, line.find(']') - 1));
      eds.sections[section];
      continue;
    }
    const std::size_t eq = line.find('=');
    REQUIRE_MESSAGE(eq != std::string::npos, "not key=value: " << line);
    eds.sections[section][upper(trim(line.substr(0, eq)))] = trim(line.substr(eq + 1));
  }
  for (const auto& [name, keys] : eds.sections) {
    const bool is_sub = name.size() > 7 && name.compare(4, 3, "SUB") == 0;
    if (name.size() < 4 || (name.size() != 4 && !is_sub) ||
        !std::all_of(name.begin(), name.begin() + 4, [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); }))
      continue;
    const std::uint16_t index = static_cast<std::uint16_t>(std::strtoul(name.substr(0, 4).c_str(), nullptr, 16));
    if (!is_sub && std::strtoul(keys.at("OBJECTTYPE").c_str(), nullptr, 0) != 7) continue;  // a record's header
    EdsEntry e;
    e.index = index;
    e.sub = is_sub ? static_cast<std::uint8_t>(std::strtoul(name.substr(name.find("SUB") + 3).c_str(), nullptr, 16)) : 0;
    e.data_type = static_cast<std::uint16_t>(std::strtoul(keys.at("DATATYPE").c_str(), nullptr, 0));
    e.access = keys.at("ACCESSTYPE");
    e.pdo = keys.count("PDOMAPPING") && keys.at("PDOMAPPING") == "1";
    if (keys.count("DEFAULTVALUE")) {
      e.has_default = true;
      e.default_value = keys.at("DEFAULTVALUE");
    }
    if (keys.count("LOWLIMIT") && keys.count("HIGHLIMIT")) {
      e.has_limits = true;
      e.low = keys.at("LOWLIMIT");
      e.high = keys.at("HIGHLIMIT");
    }
    eds.entries.push_back(e);
  }
  return eds;
}

const char* eds_path = "sim/drives/loom_virtual_drive.eds";

}  // namespace

TEST_CASE("the EDS lists exactly the drive's objects, with their types, access and PDO mapping") {
  const Eds eds = read_eds(eds_path);
  const auto od = VirtualDrive::object_dictionary();
  CHECK(eds.entries.size() == od.size());
  for (const sim::drives::ObjectEntry& o : od) {
    const auto it = std::find_if(eds.entries.begin(), eds.entries.end(),
                                 [&](const EdsEntry& e) { return e.index == o.index && e.sub == o.sub; });
    INFO("0x" << std::hex << o.index << ":" << int(o.sub));
    REQUIRE(it != eds.entries.end());
    CHECK(it->data_type == o.data_type);
    CHECK(it->pdo == o.pdo_mappable);
    const std::string a = it->access;
    switch (o.access) {
      case sim::drives::ObjectAccess::constant:
        CHECK(a == "const");
        break;
      case sim::drives::ObjectAccess::ro:
        CHECK(a == "ro");
        break;
      case sim::drives::ObjectAccess::rw:
        CHECK((a == "rw" || a == "rww" || a == "rwr"));
        break;
    }
  }
  // The object lists name every index once, 0x1000, 0x1001 and 0x1018 as mandatory (CiA 301).
  std::vector<std::uint16_t> listed;
  for (const char* list : {"MANDATORYOBJECTS", "OPTIONALOBJECTS", "MANUFACTUREROBJECTS"}) {
    const auto& keys = eds.sections.at(list);
    const long n = std::strtol(keys.at("SUPPORTEDOBJECTS").c_str(), nullptr, 0);
    for (long i = 1; i <= n; ++i)
      listed.push_back(static_cast<std::uint16_t>(std::strtoul(keys.at(std::to_string(i)).c_str(), nullptr, 0)));
  }
  std::vector<std::uint16_t> indices;
  for (const sim::drives::ObjectEntry& o : od)
    if (indices.empty() || indices.back() != o.index) indices.push_back(o.index);
  std::vector<std::uint16_t> sorted = listed;
  std::sort(sorted.begin(), sorted.end());
  CHECK(sorted == indices);
  CHECK(eds.sections.at("MANDATORYOBJECTS").at("1") == "0x1000");
  // A record's SubNumber counts its sub-index sections.
  for (std::uint16_t index : indices) {
    char name[8];
    std::snprintf(name, sizeof name, "%04X", index);
    const auto& keys = eds.sections.at(name);
    if (std::strtoul(keys.at("OBJECTTYPE").c_str(), nullptr, 0) == 7) continue;
    const auto subs = std::count_if(od.begin(), od.end(), [&](const sim::drives::ObjectEntry& o) { return o.index == index; });
    CHECK(std::strtol(keys.at("SUBNUMBER").c_str(), nullptr, 0) == subs);
  }
}

TEST_CASE("the drive answers every EDS entry: its length, its default value, and its access") {
  const Eds eds = read_eds(eds_path);
  Rig r;
  for (const EdsEntry& e : eds.entries) {
    INFO("0x" << std::hex << e.index << ":" << int(e.sub) << " " << e.access);
    const std::uint8_t size = e.data_type == 0x02 || e.data_type == 0x05 ? 1 : e.data_type == 0x03 || e.data_type == 0x06 ? 2 : 4;
    const canopen::SdoResponse got = r.read(e.index, e.sub);
    REQUIRE(got.kind == canopen::SdoResponseKind::upload_data);
    CHECK(got.size == size);
    const std::uint32_t mask = size == 4 ? 0xFFFFFFFFu : (1u << (8 * size)) - 1;
    if (e.has_default) CHECK(got.value == (static_cast<std::uint32_t>(eds_value(e.default_value, r.node())) & mask));
    if (e.access == "ro" || e.access == "const") {
      const canopen::SdoResponse w = r.write(e.index, e.sub, got.value, size);
      CHECK(w.kind == canopen::SdoResponseKind::abort);
      CHECK(w.value == canopen::sdo_abort::write_of_read_only);
      continue;
    }
    // Writable: the wrong length is refused (CiA 301 0x06070012 / 0x06070013) before the value is looked at.
    if (size < 4) {
      const canopen::SdoResponse w = r.write(e.index, e.sub, got.value, static_cast<std::uint8_t>(size + 1));
      CHECK(w.kind == canopen::SdoResponseKind::abort);
      CHECK(w.value == canopen::sdo_abort::length_too_high);
    }
    if (size > 1) {
      const canopen::SdoResponse w = r.write(e.index, e.sub, got.value, static_cast<std::uint8_t>(size - 1));
      CHECK(w.kind == canopen::SdoResponseKind::abort);
      CHECK(w.value == canopen::sdo_abort::length_too_low);
    }
    if (e.has_limits) {  // one past either limit is refused, the limits themselves are taken
      const std::int64_t low = eds_value(e.low, r.node()), high = eds_value(e.high, r.node());
      if (low > 0 || e.data_type <= 0x04) {
        const canopen::SdoResponse w = r.write(e.index, e.sub, static_cast<std::uint32_t>(low - 1) & mask, size);
        CHECK(w.kind == canopen::SdoResponseKind::abort);
      }
      CHECK(r.write(e.index, e.sub, static_cast<std::uint32_t>(high + 1) & mask, size).kind ==
            canopen::SdoResponseKind::abort);
    }
  }
}

TEST_CASE("golden SDO frames: identity 0x1018, device type, and the CiA 301 abort codes") {
  Rig r;  // node 1: requests on 0x601, answers on 0x581
  using Bytes = std::vector<std::uint8_t>;
  struct Exchange {
    const char* what;
    Bytes request, answer;
  };
  const Exchange golden[] = {
      {"upload 0x1018:01: expedited, 4 bytes indicated, the vendor-ID",
       {0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0}, {0x43, 0x18, 0x10, 0x01, 0x4D, 0x4F, 0x4F, 0x4C}},
      {"0x1018:00, the highest sub-index: 1 byte, 4", {0x40, 0x18, 0x10, 0x00, 0, 0, 0, 0},
       {0x4F, 0x18, 0x10, 0x00, 0x04, 0, 0, 0}},
      {"0x1000 = 0x00020192", {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}, {0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}},
      {"0x6060 (INTEGER8) written with 2 bytes: length too high", {0x2B, 0x60, 0x60, 0x00, 0x08, 0x00, 0, 0},
       {0x80, 0x60, 0x60, 0x00, 0x12, 0x00, 0x07, 0x06}},
      {"0x607A (INTEGER32) written with 2 bytes: length too low", {0x2B, 0x7A, 0x60, 0x00, 0x10, 0x00, 0, 0},
       {0x80, 0x7A, 0x60, 0x00, 0x13, 0x00, 0x07, 0x06}},
      {"0x6060 without a size (0x22), a value that does not fit one byte: length mismatch",
       {0x22, 0x60, 0x60, 0x00, 0x08, 0x01, 0, 0}, {0x80, 0x60, 0x60, 0x00, 0x10, 0x00, 0x07, 0x06}},
      {"... and one that fits is taken", {0x22, 0x60, 0x60, 0x00, 0x08, 0x00, 0, 0}, {0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0}},
      {"a missing object, whatever the sub-index: 0x06020000", {0x40, 0x00, 0x20, 0x03, 0, 0, 0, 0},
       {0x80, 0x00, 0x20, 0x03, 0x00, 0x00, 0x02, 0x06}},
      {"a missing sub-index of an object: 0x06090011", {0x40, 0x18, 0x10, 0x05, 0, 0, 0, 0},
       {0x80, 0x18, 0x10, 0x05, 0x11, 0x00, 0x09, 0x06}},
      {"0x1400:00, the highest sub-index of an RPDO record: 5 (event timer)", {0x40, 0x00, 0x14, 0x00, 0, 0, 0, 0},
       {0x4F, 0x00, 0x14, 0x00, 0x05, 0, 0, 0}},
      {"0x1800:00, the same for a TPDO", {0x40, 0x00, 0x18, 0x00, 0, 0, 0, 0}, {0x4F, 0x00, 0x18, 0x00, 0x05, 0, 0, 0}},
  };
  for (const Exchange& x : golden) {
    CAPTURE(x.what);
    const can::Frame a = r.sdo(bytes(0x601, x.request));
    CHECK(a.id == 0x581);
    CHECK(payload(a) == x.answer);
  }
}

TEST_CASE("EMCY: the error register byte is 0x1001, and a fault reset sends EMCY 0x0000") {
  Rig r;
  r.enable();
  r.drive.faults().fault_at_ns = r.now;
  const auto out = emcys(r.advance(ms));
  REQUIRE(out.size() == 1);
  CHECK(out[0].error_code == sim::drives::emcy_code::injected);
  CHECK(out[0].error_register == 0x81);  // generic + manufacturer specific
  // Golden: 0x081, FF00 LE, register, five zero bytes.
  CHECK(r.drive.state() == cia402::DriveState::fault_reaction_active);
  CHECK(r.read(0x1001, 0).value == 0x81);
  CHECK(r.read(0x603F, 0).value == 0xFF00);
  CHECK((r.read(0x6041, 0).value & 0x4F) == 0x0F);  // fault reaction active, as such
  r.advance(ms);
  CHECK(r.drive.state() == cia402::DriveState::fault);
  CHECK((r.read(0x6041, 0).value & 0x4F) == 0x08);
  r.rpdo(0x80, 0);  // fault reset, taken at the SYNC
  const std::vector<can::Frame> at_sync = r.sync();
  const auto reset = emcys(at_sync);
  REQUIRE(reset.size() == 1);
  CHECK(reset[0].error_code == 0);
  CHECK(reset[0].error_register == 0);
  bool golden = false;
  for (const can::Frame& f : at_sync)
    golden = golden || (f.id == 0x081 && payload(f) == std::vector<std::uint8_t>{0, 0, 0, 0, 0, 0, 0, 0});
  CHECK(golden);
  CHECK(r.drive.state() == cia402::DriveState::switch_on_disabled);
  CHECK(r.read(0x1001, 0).value == 0);
  CHECK(r.read(0x603F, 0).value == 0);
}

TEST_CASE("no EMCY while NMT-stopped: the error shows in 0x1001 once pre-operational again") {
  Rig r;
  r.nmt(canopen::NmtCommand::stop_remote_node);
  r.drive.faults().fault_at_ns = r.now;
  const auto out = r.advance(ms);
  CHECK(emcys(out).empty());
  CHECK(r.send(canopen::encode_sdo_upload_request(r.node(), {0x1001, 0})).empty());  // no SDO either
  r.nmt(canopen::NmtCommand::enter_pre_operational);
  CHECK(r.read(0x1001, 0).value == 0x81);
}

TEST_CASE("reset communication keeps the application objects (0x6060); reset node restores them") {
  Rig r;
  CHECK(r.write(0x6060, 0, 10, 1).kind == canopen::SdoResponseKind::download_ack);
  CHECK(r.write(0x1017, 0, 50, 2).kind == canopen::SdoResponseKind::download_ack);
  CHECK(r.write(0x1400, 1, 0x80000201, 4).kind == canopen::SdoResponseKind::download_ack);
  const auto boot = r.send(canopen::encode_nmt(canopen::NmtCommand::reset_communication, r.node()));
  REQUIRE(boot.size() == 1);
  CHECK(boot[0].id == 0x701);
  CHECK(payload(boot[0]) == std::vector<std::uint8_t>{0x00});
  CHECK(r.read(0x6060, 0).value == 10);          // application object: kept
  CHECK(r.read(0x1017, 0).value == 0);           // communication objects: defaults
  CHECK(r.read(0x1400, 1).value == 0x00000201);  // RPDO1 valid again
  r.send(canopen::encode_nmt(canopen::NmtCommand::reset_node, r.node()));
  CHECK(r.read(0x6060, 0).value == 8);
}

TEST_CASE("watchdogs come from 0x1006 and 0x1400:05: a 20 ms master runs, a silent one trips them") {
  for (const bool silence_sync : {true, false}) {
    CAPTURE(silence_sync);
    Rig r;
    CHECK(r.write(0x1006, 0, 20'000, 4).kind == canopen::SdoResponseKind::download_ack);  // 20 ms SYNC period
    CHECK(r.write(0x1400, 5, 60, 2).kind == canopen::SdoResponseKind::download_ack);      // RPDO deadline 60 ms
    CHECK(r.write(0x60C2, 1, 20, 1).kind == canopen::SdoResponseKind::download_ack);      // 20 ms interpolation
    r.enable();
    const auto target = static_cast<std::int32_t>(std::lround(r.q * r.drive.config().drive.counts_per_rad));
    std::vector<canopen::EmcyMessage> seen;
    for (int k = 0; k < 50; ++k) {  // one second at 20 ms: nothing trips
      r.rpdo(0x0F, target);
      r.sync();
      for (int i = 0; i < 20; ++i) {
        const auto e = emcys(r.advance(ms));
        seen.insert(seen.end(), e.begin(), e.end());
      }
    }
    CHECK(seen.empty());
    CHECK(r.drive.state() == cia402::DriveState::operation_enabled);
    // Now only one of the two keeps coming.
    std::uint64_t tripped_after = 0;
    for (int i = 1; i <= 100 && seen.empty(); ++i) {
      if (i % 20 == 0) {
        if (silence_sync) r.rpdo(0x0F, target);
        else r.sync();
      }
      seen = emcys(r.advance(ms));
      tripped_after = static_cast<std::uint64_t>(i);
    }
    REQUIRE(seen.size() == 1);
    CHECK(seen[0].error_code == (silence_sync ? sim::drives::emcy_code::sync_lost : sim::drives::emcy_code::rpdo_timeout));
    CHECK(seen[0].error_register == 0x11);  // generic + communication
    // SYNC: more than 3 x 20 ms after the last one (20 ms before the loop), RPDO: more than its 60 ms deadline.
    CHECK(tripped_after == 41);
    CHECK(r.drive.state() == cia402::DriveState::fault_reaction_active);  // 0x6007 = 1: fault
  }
}

TEST_CASE("without 0x1006 and 0x1400:05 no watchdog runs; 0x6007 = 3 makes a trip a quick stop") {
  Rig r;
  r.enable();
  CHECK(emcys(r.advance(500 * ms)).empty());
  CHECK(r.drive.state() == cia402::DriveState::operation_enabled);
  Rig s;
  CHECK(s.write(0x1400, 5, 3, 2).kind == canopen::SdoResponseKind::download_ack);
  CHECK(s.write(0x6007, 0, 3, 2).kind == canopen::SdoResponseKind::download_ack);
  CHECK(s.write(0x605A, 0, 6, 2).kind == canopen::SdoResponseKind::download_ack);
  s.enable();
  std::vector<canopen::EmcyMessage> seen;
  for (int i = 0; i < 5; ++i) {
    const auto e = emcys(s.advance(ms));
    seen.insert(seen.end(), e.begin(), e.end());
  }
  REQUIRE(seen.size() == 1);
  CHECK(seen[0].error_code == sim::drives::emcy_code::rpdo_timeout);
  CHECK(s.drive.state() == cia402::DriveState::quick_stop_active);
  // The next RPDO ends the communication error: EMCY 0x0000.
  const auto back = emcys(s.rpdo(0x02, 0));
  REQUIRE(back.size() == 1);
  CHECK(back[0].error_code == 0);
  CHECK(back[0].error_register == 0);
}

TEST_CASE("a short RPDO is not processed and answered with EMCY 0x8210; a long one is used, EMCY 0x8220") {
  Rig r;
  r.nmt(canopen::NmtCommand::start_remote_node);
  auto e = emcys(r.send(bytes(0x201, {0x06, 0x00, 0x01, 0x02})));  // 4 of the 6 mapped bytes
  REQUIRE(e.size() == 1);
  CHECK(e[0].error_code == 0x8210);
  CHECK(e[0].error_register == 0x11);
  r.sync();
  CHECK(r.drive.state() == cia402::DriveState::switch_on_disabled);  // the shutdown was not taken
  e = emcys(r.send(bytes(0x201, {0x06, 0x00, 0, 0, 0, 0, 0xAA, 0xBB})));  // 8 bytes: the first 6 used
  REQUIRE(e.size() == 2);
  CHECK(e[0].error_code == 0);       // the short-PDO error is gone ...
  CHECK(e[1].error_code == 0x8220);  // ... and a new one
  r.sync();
  CHECK(r.drive.state() == cia402::DriveState::ready_to_switch_on);
  e = emcys(r.rpdo(0x06, 0));
  REQUIRE(e.size() == 1);
  CHECK(e[0].error_code == 0);
  CHECK(r.read(0x1001, 0).value == 0);
}

TEST_CASE("SYNC of the wrong length for 0x1019 gives EMCY 0x8240; 0x1019 changes only while 0x1006 is 0") {
  Rig r;
  auto e = emcys(r.send(canopen::encode_sync(1)));  // a counter, but 0x1019 = 0
  REQUIRE(e.size() == 1);
  CHECK(e[0].error_code == 0x8240);
  CHECK(r.write(0x1019, 0, 16, 1).kind == canopen::SdoResponseKind::download_ack);
  e = emcys(r.send(canopen::encode_sync(2)));
  REQUIRE(e.size() == 1);
  CHECK(e[0].error_code == 0);
  CHECK(r.write(0x1006, 0, 1000, 4).kind == canopen::SdoResponseKind::download_ack);
  const canopen::SdoResponse w = r.write(0x1019, 0, 0, 1);
  CHECK(w.kind == canopen::SdoResponseKind::abort);
  CHECK(w.value == canopen::sdo_abort::cannot_store_device_state);
}

TEST_CASE("CSP statusword: bit 12 while enabled, bit 10 (reserved in CSP) never") {
  Rig r;
  r.enable();
  const auto target = static_cast<std::int32_t>(std::lround(r.q * r.drive.config().drive.counts_per_rad));
  for (int k = 0; k < 20; ++k) {
    r.rpdo(0x0F, target + 100 * k);
    for (const can::Frame& f : r.sync())
      if (f.id == 0x181) {
        const std::uint16_t sw = static_cast<std::uint16_t>(f.data[0] | f.data[1] << 8);
        CHECK((sw & (1u << 10)) == 0);
        CHECK((sw & (1u << 12)) != 0);
        CHECK((sw & 0x6F) == 0x27);
      }
    r.advance(ms);
  }
}

TEST_CASE("TPDO transmission types: type 2 on every second SYNC, type 254 on its event timer") {
  Rig r;
  CHECK(r.write(0x1800, 2, 2, 1).kind == canopen::SdoResponseKind::download_ack);
  CHECK(r.write(0x1801, 2, 254, 1).kind == canopen::SdoResponseKind::download_ack);
  CHECK(r.write(0x1801, 5, 5, 2).kind == canopen::SdoResponseKind::download_ack);
  CHECK(r.write(0x1801, 2, 241, 1).value == canopen::sdo_abort::invalid_value);  // reserved type
  // The CAN-ID of a valid PDO cannot change (CiA 301): invalidate it first.
  CHECK(r.write(0x1800, 1, 0x190, 4).value == canopen::sdo_abort::invalid_value);
  r.nmt(canopen::NmtCommand::start_remote_node);
  int tpdo1 = 0, tpdo2 = 0;
  for (int k = 0; k < 20; ++k) {
    for (const can::Frame& f : r.sync()) {
      tpdo1 += f.id == 0x181;
      tpdo2 += f.id == 0x281;
    }
    for (const can::Frame& f : r.advance(ms)) {
      tpdo1 += f.id == 0x181;
      tpdo2 += f.id == 0x281;
    }
  }
  CHECK(tpdo1 == 10);
  CHECK(tpdo2 == 4);  // every 5 ms of the 20
}
