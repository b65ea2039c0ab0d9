#pragma once
// A can::Bus endpoint that keeps every frame sent through it and delivers nothing: what a
// simulated drive or actuator answers, frame by frame, without bus timing. Test code: allocates.
#include <span>
#include <vector>

#include "loom/platform/can/bus.hpp"

namespace loom::test {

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
  std::vector<can::Frame> sent;

 private:
  bool fd_;
};

}  // namespace loom::test
