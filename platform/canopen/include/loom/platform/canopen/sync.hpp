#pragma once
// SYNC (CiA 301 7.2.5): id 0x080, either no data or one counter byte that runs
// 1..overflow and wraps to 1 (object 0x1019 "synchronous counter overflow value",
// 2..240; 0 or 1 means no counter).
#include <cstdint>

#include "loom/platform/can/frame.hpp"
#include "loom/platform/canopen/cob_id.hpp"
#include "loom/platform/canopen/frame_status.hpp"

namespace loom::canopen {

inline constexpr std::uint8_t sync_counter_overflow_min = 2;
inline constexpr std::uint8_t sync_counter_overflow_max = 240;

constexpr can::Frame encode_sync() {
  return can::make_frame(cob::sync, {});
}
constexpr can::Frame encode_sync(std::uint8_t counter) {
  return can::make_frame(cob::sync, {counter});
}

struct SyncMessage {
  bool has_counter = false;
  std::uint8_t counter = 0;
};

constexpr FrameStatus decode_sync(const can::Frame& f, SyncMessage& out) {
  if (auto s = check_basic(f); s != FrameStatus::ok) return s;
  if (f.id != cob::sync) return FrameStatus::unexpected_id;
  if (f.len > 1) return FrameStatus::wrong_length;
  out.has_counter = f.len == 1;
  out.counter = out.has_counter ? f.data[0] : 0;
  if (out.has_counter && out.counter == 0) return FrameStatus::unknown_command;  // counter starts at 1
  return FrameStatus::ok;
}

/// The SYNC producer. overflow 0 (or 1) = no counter; 2..240 = counter 1..overflow.
class SyncProducer {
 public:
  constexpr SyncProducer() = default;
  /// Values above 240 are clamped to 240 (CiA 301 range of 0x1019).
  constexpr explicit SyncProducer(std::uint8_t counter_overflow)
      : overflow_(counter_overflow < sync_counter_overflow_min   ? 0
                  : counter_overflow > sync_counter_overflow_max ? sync_counter_overflow_max
                                                                 : counter_overflow) {}
  /// The next SYNC frame to send.
  constexpr can::Frame next() {
    ++produced_;
    if (overflow_ == 0) return encode_sync();
    const std::uint8_t c = counter_;
    counter_ = counter_ >= overflow_ ? 1 : static_cast<std::uint8_t>(counter_ + 1);
    return encode_sync(c);
  }
  /// The counter the next SYNC will carry (0 without a counter): what a set-point sent before
  /// that SYNC carries to say which SYNC is to apply it (cia402 DriveConfig::sync_counter_overflow).
  constexpr std::uint8_t upcoming() const { return overflow_ == 0 ? std::uint8_t{0} : counter_; }
  constexpr std::uint8_t overflow() const { return overflow_; }
  /// Restart the counter at 1 (CiA 301: on NMT start the counter is reset).
  constexpr void reset() { counter_ = 1; }
  constexpr bool has_counter() const { return overflow_ != 0; }
  constexpr std::uint64_t produced() const { return produced_; }

 private:
  std::uint8_t overflow_ = 0;
  std::uint8_t counter_ = 1;
  std::uint64_t produced_ = 0;
};

}  // namespace loom::canopen
