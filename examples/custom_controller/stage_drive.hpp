#pragma once
// The other end of the bus for this example: a CiA 402 drive reduced to what
// the controller talks to (the way libfranka tests against a mock robot).
// It answers NMT reset communication with its boot-up message, its device type
// (0x1000) to the master's identity check, confirms every SDO write, follows NMT start, runs the CiA 402 state machine on the controlwords it receives, and on each SYNC while operational
// takes the latest set-point as its position (an ideal position loop) and
// answers with its feedback PDOs. Drive side of loom's codecs throughout.
#include <array>
#include <cstdint>

#include "loom/platform/can/bus.hpp"
#include "loom/platform/canopen/identity.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sync.hpp"
#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/cia402/statusword.hpp"

namespace stage {

class StageDrive {
 public:
  StageDrive(loom::can::Bus& bus, const loom::cia402::DriveConfig& config, std::int32_t start_counts)
      : bus_(bus), config_(config), position_(start_counts), target_(start_counts) {}

  /// Handle everything that arrived.
  void step() {
    std::array<loom::can::Frame, 16> frames;
    for (std::size_t n; (n = bus_.receive(frames)) != 0;)
      for (std::size_t i = 0; i < n; ++i) on_frame(frames[i]);
  }

  loom::cia402::DriveState state() const { return state_; }
  std::uint32_t sdo_writes() const { return sdo_writes_; }

 private:
  void on_frame(const loom::can::Frame& f) {
    namespace canopen = loom::canopen;
    canopen::SdoRequest sdo;
    if (canopen::decode_sdo_request(f, config_.node_id, sdo) == canopen::FrameStatus::ok) {
      if (sdo.kind == canopen::SdoRequestKind::download) {
        ++sdo_writes_;
        bus_.send(canopen::encode_sdo_download_response(config_.node_id, sdo.address));
      } else if (sdo.kind == canopen::SdoRequestKind::upload) {
        // The master reads the device type first (0x1000): a CiA 402 servo drive.
        if (sdo.address == canopen::identity_object::device_type)
          bus_.send(canopen::encode_sdo_upload_response(config_.node_id, sdo.address, 0x00020192, 4));
        else
          bus_.send(canopen::encode_sdo_abort(config_.node_id, sdo.address, canopen::sdo_abort::object_does_not_exist,
                                              canopen::SdoDirection::server_to_client));
      }
      return;
    }
    canopen::NmtRequest nmt;
    if (canopen::decode_nmt(f, nmt) == canopen::FrameStatus::ok) {
      if (!nmt.addresses(config_.node_id)) return;
      if (nmt.command == canopen::NmtCommand::reset_communication)
        bus_.send(canopen::encode_heartbeat(config_.node_id, canopen::NmtState::boot_up));
      if (nmt.command == canopen::NmtCommand::start_remote_node) operational_ = true;
      return;
    }
    loom::cia402::DriveCommand command;
    if (loom::cia402::decode_command(config_, f, command) == canopen::FrameStatus::ok) {
      controlword_ = command.controlword;
      target_ = command.target_position_counts;
      return;
    }
    canopen::SyncMessage sync;
    if (operational_ && canopen::decode_sync(f, sync) == canopen::FrameStatus::ok) on_sync();
  }

  void on_sync() {
    state_ = loom::cia402::next_state(state_, loom::cia402::decode_command(previous_controlword_, controlword_));
    previous_controlword_ = controlword_;
    const std::int32_t before = position_;
    if (state_ == loom::cia402::DriveState::operation_enabled) position_ = target_;
    const auto per_s = static_cast<std::int32_t>(std::int64_t(position_ - before) * 1'000'000 /
                                                 std::int64_t(config_.cycle_us));
    std::array<loom::can::Frame, 2> out;
    const unsigned n =
        loom::cia402::encode_feedback(config_, loom::cia402::encode_statusword(state_), position_, per_s, 0, out);
    for (unsigned i = 0; i < n; ++i) bus_.send(out[i]);
  }

  loom::can::Bus& bus_;
  loom::cia402::DriveConfig config_;
  bool operational_ = false;
  loom::cia402::DriveState state_ = loom::cia402::DriveState::switch_on_disabled;
  std::uint16_t controlword_ = 0, previous_controlword_ = 0;
  std::int32_t position_ = 0, target_ = 0;
  std::uint32_t sdo_writes_ = 0;
};

}  // namespace stage
