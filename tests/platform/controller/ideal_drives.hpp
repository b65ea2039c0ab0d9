#pragma once
// "Ideal drives" for the controller tests until sim/drives is wired in: seven
// CiA 402 drives that follow CSP targets exactly (the measured position is the
// last target, latched at SYNC), written only with the slave-side codecs:
// NMT (reset communication -> boot-up, start -> operational), heartbeat
// production once 0x1017 is written, an expedited SDO server that accepts the
// start-up objects and answers the identity reads (0x1000, 0x1018), the statusword state machine (cia402::next_state) and the
// feedback TPDOs on every SYNC while operational. Same shape as
// sim::arm::SimulatedArm for the lockstep harness: (config, buses), power_on(),
// step_cycle(). Test-only; allocates nothing.
#include <array>
#include <cstdint>
#include <span>

#include "loom/platform/can/bus.hpp"
#include "loom/platform/canopen/emcy.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sync.hpp"
#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/cia402/objects.hpp"
#include "loom/platform/cia402/statusword.hpp"
#include "loom/platform/controller/panda_bus_plan.hpp"

namespace loom::test {

struct IdealDrivesConfig {
  controller::PandaBusConfig buses = controller::panda_default_config();
  std::array<Scalar, 7> q0{};  ///< initial joint positions, rad
  std::uint64_t period_ns = 1'000'000;
  int silent_joint = -1;      ///< this joint's drive never answers anything (0-based)
  int refuse_sdo_joint = -1;  ///< this joint's drive aborts every SDO write
  int stuck_joint = -1;       ///< this joint\'s drive ignores controlwords (stays switch-on disabled)
  /// This joint's drive reboots on its own (boot-up message, defaults back) right after it answered
  /// its reboot_after_writes-th SDO write since its last boot, `reboots` times.
  int reboot_joint = -1;
  std::uint32_t reboot_after_writes = 0;
  bool reboot_at_nmt_start = false;  ///< instead: reboots as soon as it is started (NMT start)
  int reboots = 1;
  /// What the drives answer for 0x1000 and 0x1018:01..04 (serial 0: the node ID); by default
  /// the device the Panda plan expects.
  std::uint32_t device_type = controller::panda_drive_identity.device_type;
  std::array<std::uint32_t, 4> identity{controller::panda_drive_identity.vendor_id,
                                        controller::panda_drive_identity.product_code, 0x00010000, 0};
  /// This joint's drive (-2: every drive) reports another device type / vendor-ID.
  int other_device_joint = -1;
  std::uint32_t other_device_type = 0x00000191;  ///< CiA 401, I/O modules
  int other_vendor_joint = -1;
  std::uint32_t other_vendor_id = 0x0000009A;
  /// This joint's drive (-2: every drive) lacks this object: reads and writes of it, and
  /// mapping entries that map it, are aborted 0x06020000 (as a generic CANopen device lacking
  /// the CiA 402 objects answers).
  int lacking_joint = -1;
  std::uint16_t lacking_object = 0;
  /// This joint's drive sends EMCY `emcy_code` right after its `emcy_after_writes`-th SDO write.
  /// The drives go to operational on their own after booting (CiA 302's self-starting devices,
  /// as some generic CANopen devices do), instead of waiting in pre-operational for NMT start.
  bool self_starting = false;
  int emcy_joint = -1;
  std::uint16_t emcy_code = 0x5000;
  std::uint32_t emcy_after_writes = 1;
};

class IdealDrives {
 public:
  struct Drive {
    cia402::DriveConfig cfg{};
    std::uint8_t bus = 0;
    canopen::NmtState nmt = canopen::NmtState::boot_up;
    cia402::DriveState state = cia402::DriveState::switch_on_disabled;
    std::uint16_t previous_cw = 0, latched_cw = 0;
    std::int32_t position = 0, previous_position = 0, latched_target = 0;
    bool has_target = false;
    std::uint16_t heartbeat_ms = 0;
    std::uint64_t last_heartbeat_ns = 0;
    std::uint32_t sdo_writes = 0, sdo_reads = 0, syncs = 0, quick_stops = 0;
    bool identity_read_first = false;  ///< the first SDO request after the last boot read 0x1000
    bool any_sdo_since_boot = false;
    std::uint32_t writes_since_boot = 0;  ///< SDO writes taken since the last boot-up
    int own_reboots = 0;                  ///< reboots of its own (reboot_joint)
    int index = 0;
  };

  IdealDrives(const IdealDrivesConfig& config, std::span<can::Bus* const> buses) : config_(config) {
    for (std::size_t b = 0; b < buses.size() && b < buses_.size(); ++b) buses_[b] = buses[b];
    for (std::size_t j = 0; j < 7; ++j) {
      Drive& d = drives_[j];
      d.cfg = config.buses.joints[j].drive;
      d.bus = config.buses.joints[j].bus;
      d.index = static_cast<int>(j);
      std::int32_t counts = 0;
      // q0 is within the Panda's limits, far inside the counts' range
      (void)cia402::position_to_counts(d.cfg, config.q0[j], counts);
      d.position = d.previous_position = d.latched_target = counts;
    }
  }

  void power_on() {
    for (std::size_t j = 0; j < 7; ++j) boot(static_cast<int>(j));
  }

  void step_cycle() {
    std::array<can::Frame, 64> rx{};
    for (std::size_t b = 0; b < buses_.size(); ++b) {
      if (buses_[b] == nullptr) continue;
      for (;;) {
        const std::size_t n = buses_[b]->receive(rx);
        for (std::size_t i = 0; i < n; ++i) handle(b, rx[i]);
        if (n < rx.size()) break;
      }
    }
    for (std::size_t j = 0; j < 7; ++j) {
      Drive& d = drives_[j];
      if (static_cast<int>(j) == config_.silent_joint || d.heartbeat_ms == 0) continue;
      if (now_ns_ - d.last_heartbeat_ns >= std::uint64_t{d.heartbeat_ms} * 1'000'000u) {
        d.last_heartbeat_ns = now_ns_;
        bus(d).send(canopen::encode_heartbeat(d.cfg.node_id, d.nmt));
      }
    }
    now_ns_ += config_.period_ns;
  }

  const Drive& drive(int j) const { return drives_[static_cast<std::size_t>(j)]; }
  Scalar position(int j) const { return cia402::counts_to_position(drives_[j].cfg, drives_[j].position); }

 private:
  can::Bus& bus(const Drive& d) { return *buses_[d.bus]; }

  void boot(int j) {
    if (j == config_.silent_joint) return;
    Drive& d = drives_[static_cast<std::size_t>(j)];
    d.nmt = config_.self_starting ? canopen::NmtState::operational  // after the boot-up message
                                  : canopen::NmtState::pre_operational;
    d.heartbeat_ms = 0;
    d.state = cia402::DriveState::switch_on_disabled;
    d.previous_cw = 0;
    d.has_target = false;
    d.writes_since_boot = 0;
    d.any_sdo_since_boot = false;
    bus(d).send(canopen::encode_heartbeat(d.cfg.node_id, canopen::NmtState::boot_up));
  }

  void handle(std::size_t b, const can::Frame& f) {
    canopen::NmtRequest nmt;
    canopen::SyncMessage sync;
    if (canopen::decode_nmt(f, nmt) == canopen::FrameStatus::ok) {
      for (std::size_t j = 0; j < 7; ++j) {
        Drive& d = drives_[j];
        if (d.bus != b || !nmt.addresses(d.cfg.node_id) || static_cast<int>(j) == config_.silent_joint)
          continue;
        switch (nmt.command) {
          case canopen::NmtCommand::reset_communication:
          case canopen::NmtCommand::reset_node:
            boot(static_cast<int>(j));
            break;
          case canopen::NmtCommand::start_remote_node:
            d.nmt = canopen::NmtState::operational;
            if (static_cast<int>(j) == config_.reboot_joint && config_.reboot_at_nmt_start &&
                d.own_reboots < config_.reboots) {
              ++d.own_reboots;
              boot(static_cast<int>(j));
            }
            break;
          case canopen::NmtCommand::stop_remote_node:
            d.nmt = canopen::NmtState::stopped;
            break;
          case canopen::NmtCommand::enter_pre_operational:
            d.nmt = canopen::NmtState::pre_operational;
            break;
        }
      }
      return;
    }
    if (canopen::decode_sync(f, sync) == canopen::FrameStatus::ok) {
      for (std::size_t j = 0; j < 7; ++j) {
        Drive& d = drives_[j];
        if (d.bus != b || static_cast<int>(j) == config_.silent_joint) continue;
        on_sync(d);
      }
      return;
    }
    for (std::size_t j = 0; j < 7; ++j) {
      Drive& d = drives_[j];
      if (d.bus != b || static_cast<int>(j) == config_.silent_joint) continue;
      canopen::SdoRequest req;
      cia402::DriveCommand cmd;
      if (canopen::decode_sdo_request(f, d.cfg.node_id, req) == canopen::FrameStatus::ok) {
        if (!d.any_sdo_since_boot) d.identity_read_first = req.kind == canopen::SdoRequestKind::upload &&
                                                           req.address == canopen::ObjectAddress{0x1000, 0};
        d.any_sdo_since_boot = true;
        const auto picked = [&](int which) { return which == -2 || which == static_cast<int>(j); };
        const bool lacks = picked(config_.lacking_joint) &&
                           (req.address.index == config_.lacking_object ||
                            (req.kind == canopen::SdoRequestKind::download &&
                             ((req.address.index >= 0x1600 && req.address.index <= 0x17FF) ||
                              (req.address.index >= 0x1A00 && req.address.index <= 0x1BFF)) &&
                             req.address.sub != 0 && (req.value >> 16) == config_.lacking_object));
        if (lacks) {
          bus(d).send(canopen::encode_sdo_abort(d.cfg.node_id, req.address,
                                                canopen::sdo_abort::object_does_not_exist,
                                                canopen::SdoDirection::server_to_client));
        } else if (req.kind == canopen::SdoRequestKind::upload) {
          ++d.sdo_reads;
          const canopen::ObjectAddress a = req.address;
          std::uint32_t v = 0;
          std::uint8_t size = 4;
          bool known = true;
          if (a == canopen::ObjectAddress{0x1000, 0}) {
            v = picked(config_.other_device_joint) ? config_.other_device_type : config_.device_type;
          } else if (a.index == 0x1018 && a.sub == 0) {
            v = 4;
            size = 1;
          } else if (a.index == 0x1018 && a.sub >= 1 && a.sub <= 4) {
            v = config_.identity[a.sub - 1u];
            if (a.sub == 1 && picked(config_.other_vendor_joint)) v = config_.other_vendor_id;
            if (a.sub == 4 && v == 0) v = d.cfg.node_id;
          } else {
            known = false;
          }
          bus(d).send(known ? canopen::encode_sdo_upload_response(d.cfg.node_id, a, v, size)
                            : canopen::encode_sdo_abort(d.cfg.node_id, a, canopen::sdo_abort::object_does_not_exist,
                                                        canopen::SdoDirection::server_to_client));
        } else if (req.kind != canopen::SdoRequestKind::download) {
          bus(d).send(canopen::encode_sdo_abort(d.cfg.node_id, req.address,
                                                canopen::sdo_abort::unsupported_access,
                                                canopen::SdoDirection::server_to_client));
        } else if (static_cast<int>(j) == config_.refuse_sdo_joint) {
          bus(d).send(canopen::encode_sdo_abort(d.cfg.node_id, req.address,
                                                canopen::sdo_abort::object_does_not_exist,
                                                canopen::SdoDirection::server_to_client));
        } else {
          ++d.sdo_writes;
          if (req.address.index == cia402::object::producer_heartbeat_time.index)
            d.heartbeat_ms = static_cast<std::uint16_t>(req.value);
          bus(d).send(canopen::encode_sdo_download_response(d.cfg.node_id, req.address));
          ++d.writes_since_boot;
          if (static_cast<int>(j) == config_.emcy_joint && d.writes_since_boot == config_.emcy_after_writes) {
            canopen::EmcyMessage m;
            m.node = d.cfg.node_id;
            m.error_code = config_.emcy_code;
            m.error_register = 0x01;
            bus(d).send(canopen::encode_emcy(m));
          }
          if (static_cast<int>(j) == config_.reboot_joint && d.own_reboots < config_.reboots &&
              d.writes_since_boot == config_.reboot_after_writes) {
            ++d.own_reboots;
            boot(static_cast<int>(j));  // its boot-up follows the answer
          }
        }
        return;
      }
      if (d.nmt == canopen::NmtState::operational &&
          cia402::decode_command(d.cfg, f, cmd) == canopen::FrameStatus::ok) {
        d.latched_cw = cmd.controlword;  // CiA 301 synchronous RPDO: takes effect at the next SYNC
        d.latched_target = cmd.target_position_counts;
        d.has_target = true;
        return;
      }
    }
  }

  void on_sync(Drive& d) {
    ++d.syncs;
    if (d.nmt != canopen::NmtState::operational) return;
    d.previous_position = d.position;
    if (d.has_target) {
      const cia402::DriveState before = d.state;
      if (d.index != config_.stuck_joint)
        d.state = cia402::next_state(d.state, cia402::decode_command(d.previous_cw, d.latched_cw));
      d.previous_cw = d.latched_cw;
      if (d.state == cia402::DriveState::quick_stop_active && before != d.state) ++d.quick_stops;
      // Ideal CSP: the joint is exactly where it was told to be.
      if (d.state == cia402::DriveState::operation_enabled) d.position = d.latched_target;
    }
    const auto velocity =
        static_cast<std::int32_t>(static_cast<std::int64_t>(d.position - d.previous_position) *
                                  1'000'000'000 / static_cast<std::int64_t>(config_.period_ns));
    std::array<can::Frame, 2> out{};
    const unsigned k =
        cia402::encode_feedback(d.cfg, cia402::encode_statusword(d.state), d.position, velocity, 0, out);
    for (unsigned i = 0; i < k; ++i) {
      out[i].brs = out[i].fd;  // data phase at the data bit rate, as the bus plan assumes
      bus(d).send(out[i]);
    }
  }

  IdealDrivesConfig config_;
  std::array<can::Bus*, controller::panda_max_buses> buses_{};
  std::array<Drive, 7> drives_{};
  std::uint64_t now_ns_ = 0;
};

}  // namespace loom::test
