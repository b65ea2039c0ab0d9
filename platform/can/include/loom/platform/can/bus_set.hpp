#pragma once
// The buses a controller drives, with per-bus traffic counters: frames go out
// through send() (counted, refusals counted), and receive() drains every bus in
// bounded batches, offering each frame to the caller, which says what became of
// it (FrameUse). Several protocol groups (a CiA 402 drive group, an MIT-mode
// group) can share one BusSet: the caller offers each frame to each group in
// turn and only a frame nobody takes counts as unexpected.
// Freestanding: fixed capacity, no heap, no OS.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "loom/platform/can/bus.hpp"
#include "loom/platform/can/frame.hpp"

namespace loom::can {

/// What a receiver did with a frame offered to it.
enum class FrameUse : std::uint8_t {
  not_ours,   ///< not addressed to this receiver (offer it to the next one)
  taken,      ///< decoded and used
  duplicate,  ///< a repeat of a frame already taken in this period: dropped
  rejected,   ///< addressed to this receiver but malformed or unsolicited: dropped
};

/// Per bus: what went out and what came in, as the controller saw it.
struct BusTraffic {
  std::uint64_t sent = 0;           ///< frames handed to the bus
  std::uint64_t send_failures = 0;  ///< frames the bus refused (tx_full, bus-off, ...) or that found no room
  std::uint64_t received = 0;       ///< frames read from the bus
  std::uint64_t unexpected = 0;     ///< received frames nobody took (rejected or not ours): counted, ignored
  /// Running cycles in which a joint's feedback did not arrive (counted by the protocol groups).
  std::uint64_t feedback_missing = 0;
  /// Frames dropped as repeats (FrameUse::duplicate; each protocol group says what a repeat is).
  std::uint64_t duplicates = 0;
};

template <std::size_t MaxBuses>
class BusSet {
 public:
  /// Frames read per receive() call of a bus, and calls per bus per drain: a babbling node
  /// cannot keep the cycle in receive() for more than receive_batch * max_batches frames per bus.
  static constexpr std::size_t receive_batch = 32;
  static constexpr int max_batches = 16;

  BusSet() = default;

  /// Use `buses`: valid if there are 1..MaxBuses and none is null (the first MaxBuses are kept
  /// either way, so that what there is can still be inspected).
  bool assign(std::span<Bus* const> buses) {
    count_ = buses.size() < MaxBuses ? buses.size() : MaxBuses;
    valid_ = buses.size() >= 1 && buses.size() <= MaxBuses;
    for (std::size_t b = 0; b < count_; ++b) {
      buses_[b] = buses[b];
      valid_ = valid_ && buses[b] != nullptr;
    }
    return valid_;
  }
  /// Every operation below except pointer() needs a valid set.
  bool valid() const { return valid_; }
  std::size_t count() const { return count_; }
  Bus& bus(std::size_t b) const { return *buses_[b]; }
  /// Bus `b` or null (also for b >= count()).
  Bus* pointer(std::size_t b) const { return b < count_ ? buses_[b] : nullptr; }
  const BusTraffic& traffic(std::size_t b) const { return traffic_[b]; }
  BusTraffic& traffic(std::size_t b) { return traffic_[b]; }

  /// Send on bus `b`, counted. An FD frame goes with bit-rate switch: its data phase at the
  /// bus's data bit rate, as the bus plan assumes (busplan FrameSpec::brs).
  void send(std::size_t b, const Frame& frame) {
    Frame f = frame;
    if (f.fd) f.brs = true;
    if (buses_[b]->send(f) == SendResult::sent)
      ++traffic_[b].sent;
    else
      ++traffic_[b].send_failures;
  }
  /// A frame that could not even be queued for bus `b` (a full transmit queue of the caller).
  void count_send_failure(std::size_t b) { ++traffic_[b].send_failures; }

  /// Drain every bus: `offer(bus, frame)` -> FrameUse for each frame read. Duplicates and
  /// frames nobody took (rejected, not_ours) are counted.
  template <class Offer>
  void receive(Offer&& offer) {
    if (!valid_) return;
    for (std::size_t b = 0; b < count_; ++b) {
      for (int batch = 0; batch < max_batches; ++batch) {
        const std::size_t n = buses_[b]->receive(rx_);
        traffic_[b].received += n;
        for (std::size_t i = 0; i < n; ++i) {
          const FrameUse use = offer(b, static_cast<const Frame&>(rx_[i]));
          if (use == FrameUse::duplicate)
            ++traffic_[b].duplicates;
          else if (use != FrameUse::taken)
            ++traffic_[b].unexpected;
        }
        if (n < rx_.size()) break;
      }
    }
  }

  bool any_bus_off() const {
    if (!valid_) return false;
    for (std::size_t b = 0; b < count_; ++b)
      if (buses_[b]->state() == BusState::bus_off) return true;
    return false;
  }

 private:
  std::array<Bus*, MaxBuses> buses_{};
  std::size_t count_ = 0;
  bool valid_ = false;
  std::array<BusTraffic, MaxBuses> traffic_{};
  std::array<Frame, receive_batch> rx_{};
};

}  // namespace loom::can
