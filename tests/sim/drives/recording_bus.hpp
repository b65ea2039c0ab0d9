#pragma once
// A can::Bus that records what is sent and never receives: a simulated device's side of the
// wire for its tests (frames are handed to the device directly). Host-only test helper.
#include <span>
#include <vector>

#include "loom/platform/can/bus.hpp"

namespace loom::simtest {

class RecordingBus final : public can::Bus {
 public:
  explicit RecordingBus(bool fd = false) : fd_(fd) {}
  can::SendResult send(const can::Frame& f) override {
    sent.push_back(f);
    return can::SendResult::sent;
  }
  std::size_t receive(std::span<can::Frame>) override { return 0; }
  can::BusState state() const override { return can::BusState::error_active; }
  can::BusCounters counters() const override { return {}; }
  bool fd_enabled() const override { return fd_; }
  /// What was sent since the last take().
  std::vector<can::Frame> take() {
    std::vector<can::Frame> out;
    out.swap(sent);
    return out;
  }
  std::vector<can::Frame> sent;

 private:
  bool fd_;
};

}  // namespace loom::simtest
