#pragma once
// An in-process CAN bus with any number of nodes, driven by explicit virtual
// time. Each node is a `Bus` endpoint, so a controller or a simulated drive
// runs unchanged on it or on SocketCAN. Storage is static (template capacities),
// there is no heap and no OS header: it builds for bare metal.
//
// Time: nothing moves until advance_to(t_ns) is called. Frames sent at the
// current time `now_ns()` queue at their node; the bus then runs its events in
// time order: arbitration (lowest identifier wins, ISO 11898-1 bitwise
// arbitration), transmission for the frame's length in bit times, delivery at
// the end of frame to every other connected node whose filters pass it.
// With `timed = false` frames take no time (an ideal bus); arbitration still
// decides the order of frames queued at the same instant.
//
// Determinism: the same sends at the same virtual times with the same
// configuration and fault seed give the same deliveries, bit for bit.
// Ties: equal arbitration keys are broken by node index, equal delivery times
// by the order in which deliveries were scheduled.
//
// Faults (seeded, per transmission attempt, probabilities in parts per million):
//   drop        the frame completes but no node receives it (a lost frame)
//   delay       delivery postponed by delay_ns (a slow gateway); may reorder
//   duplicate   a second copy arrives one frame time later (the CAN "double
//               receive" when the last EOF bit is disturbed, ISO 11898-1 10.7)
//   corrupt     one payload bit flipped that the CRC did not catch (what a
//               protocol's own checks must handle)
//   error_frame the transmission is destroyed by an error frame: transmit
//               error counter +8, receive counters +1, automatic retransmission
//   bus_off     the transmitting node goes bus-off at once; its queue is flushed
// Every injected fault is counted in fault_counters().
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "loom/platform/can/bit_timing.hpp"
#include "loom/platform/can/bus.hpp"
#include "loom/platform/can/frame.hpp"

namespace loom::can {

struct VirtualBusConfig {
  BitRates rates{};                       ///< 1 Mbit/s nominal, 5 Mbit/s FD data phase
  Stuffing stuffing = Stuffing::exact;    ///< how frame lengths are counted
  bool timed = true;                      ///< false: frames take zero time
  bool fd = true;                         ///< the bus carries CAN FD frames
  bool auto_restart = true;               ///< bus-off nodes rejoin after the recovery time
  std::uint64_t bus_off_recovery_ns = 0;  ///< 0: 128 x 11 nominal bit times (ISO 11898-1 12.1.4.2)
};

struct FaultConfig {
  std::uint64_t seed = 1;
  std::uint32_t drop_ppm = 0;
  std::uint32_t delay_ppm = 0;
  std::uint32_t duplicate_ppm = 0;
  std::uint32_t corrupt_ppm = 0;
  std::uint32_t error_frame_ppm = 0;
  std::uint32_t bus_off_ppm = 0;
  std::uint64_t delay_ns = 500'000;  ///< extra delivery delay of a delayed frame
  /// Only frames with (id & id_mask) == (id_match & id_mask) are faulted
  /// (mask 0: every frame).
  std::uint32_t id_mask = 0;
  std::uint32_t id_match = 0;
  /// Only frames sent by this node (its index on the bus) are faulted; -1: every node's.
  int sender = -1;
  /// Stop after this many frames were faulted (0: no limit): "the first such frame" even when
  /// several of them go out in one cycle. Counted from set_faults().
  std::uint32_t max_faults = 0;
};

/// What the fault injector did (not what the nodes noticed).
struct FaultCounters {
  std::uint64_t dropped = 0;
  std::uint64_t delayed = 0;
  std::uint64_t duplicated = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t error_frames = 0;
  std::uint64_t bus_offs = 0;
  constexpr std::uint64_t total() const {
    return dropped + delayed + duplicated + corrupted + error_frames + bus_offs;
  }
};

/// ISO 11898-1 fault confinement thresholds (12.1.4); 96 is the customary
/// error-warning limit of CAN controllers (e.g. SJA1000 EWL reset value).
inline constexpr std::uint16_t error_warning_limit = 96;
inline constexpr std::uint16_t error_passive_limit = 128;
inline constexpr std::uint16_t bus_off_limit = 256;

namespace detail {

struct QueuedFrame {
  Frame frame;
  std::uint64_t queued_ns = 0;
  std::uint64_t duration_ns = 0;  ///< computed once at send: the bit-time model is the costly part
};

struct ScheduledDelivery {
  Frame frame;
  std::uint64_t deliver_ns = 0;
  std::uint64_t order = 0;
  std::uint8_t from_node = 0;
  bool used = false;
};

/// Fixed-capacity FIFO over storage it does not own.
template <class T>
class Ring {
 public:
  void attach(T* storage, std::size_t capacity) {
    data_ = storage;
    capacity_ = capacity;
    head_ = count_ = 0;
  }
  bool push(const T& v) {
    if (count_ == capacity_) return false;
    data_[(head_ + count_) % capacity_] = v;
    ++count_;
    return true;
  }
  T& front() { return data_[head_]; }
  const T& front() const { return data_[head_]; }
  void pop() {
    head_ = (head_ + 1) % capacity_;
    --count_;
  }
  void clear() { head_ = count_ = 0; }
  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  std::size_t capacity() const { return capacity_; }

 private:
  T* data_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t head_ = 0;
  std::size_t count_ = 0;
};

}  // namespace detail

class VirtualBusEngine;

/// One node's endpoint on a virtual bus.
class VirtualBusNode final : public Bus {
 public:
  SendResult send(const Frame& frame) override;
  std::size_t receive(std::span<Frame> out) override;
  BusState state() const override;
  BusCounters counters() const override { return counters_; }
  bool fd_enabled() const override;
  bool set_filters(std::span<const Filter> filters) override;

  std::uint16_t transmit_error_count() const { return tec_; }
  std::uint16_t receive_error_count() const { return rec_; }
  /// Frames of this node that completed on the bus.
  std::uint64_t transmitted() const { return transmitted_; }
  /// Frames of this node the duplicate fault delivers a second time (part of
  /// fault_counters().duplicated, which sums every node).
  std::uint64_t duplicated() const { return duplicated_; }
  std::size_t pending_tx() const { return tx_.size(); }
  std::size_t pending_rx() const { return rx_.size(); }
  /// Leave bus-off now (as `ip link set canX type can restart`).
  void restart();
  std::size_t index() const { return index_; }

 private:
  friend class VirtualBusEngine;
  VirtualBusEngine* bus_ = nullptr;
  std::uint8_t index_ = 0;
  detail::Ring<detail::QueuedFrame> tx_;
  detail::Ring<Frame> rx_;
  std::array<Filter, max_filters> filters_{};
  std::size_t filter_count_ = 0;
  std::uint16_t tec_ = 0;
  std::uint16_t rec_ = 0;
  bool bus_off_ = false;
  std::uint64_t bus_off_at_ns_ = 0;
  std::uint64_t transmitted_ = 0;
  std::uint64_t duplicated_ = 0;
  BusCounters counters_{};
};

/// The bus logic over storage provided by VirtualBus<...>.
class VirtualBusEngine {
 public:
  VirtualBusEngine(const VirtualBusEngine&) = delete;
  VirtualBusEngine& operator=(const VirtualBusEngine&) = delete;

  /// Run every bus event up to and including time t_ns; returns the number of
  /// frames delivered into receive queues. Time never goes back: an earlier
  /// t_ns does nothing.
  std::size_t advance_to(std::uint64_t t_ns);
  std::size_t advance_by(std::uint64_t dt_ns) { return advance_to(now_ns_ + dt_ns); }
  /// Advance until nothing is queued or scheduled (or `limit_ns` is reached);
  /// returns the number of frames delivered.
  std::size_t run_until_idle(std::uint64_t limit_ns = ~0ull);
  /// Time of the next bus event, or ~0 if the bus is idle.
  std::uint64_t next_event_ns() const;
  bool idle() const { return next_event_ns() == ~0ull; }

  std::uint64_t now_ns() const { return now_ns_; }
  /// Total time the bus carried frames or error frames (for the bus load).
  std::uint64_t busy_ns() const { return busy_ns_; }
  std::size_t node_count() const { return nodes_.size(); }
  VirtualBusNode& node(std::size_t i) { return nodes_[i]; }
  const VirtualBusConfig& config() const { return config_; }

  void set_faults(const FaultConfig& faults);
  const FaultConfig& faults() const { return faults_; }
  FaultCounters fault_counters() const { return injected_; }
  /// Put node i into bus-off now (counted as an injected bus-off).
  void force_bus_off(std::size_t i);

 protected:
  VirtualBusEngine(const VirtualBusConfig& config, std::span<VirtualBusNode> nodes,
                   std::span<detail::QueuedFrame> tx_storage, std::span<Frame> rx_storage,
                   std::span<detail::ScheduledDelivery> scheduled);

 private:
  friend class VirtualBusNode;
  struct Candidate {
    VirtualBusNode* node = nullptr;
    std::uint64_t start_ns = 0;
  };
  Candidate next_transmission() const;
  std::uint64_t next_scheduled_ns(std::size_t* which) const;
  std::uint64_t next_recovery_ns(std::size_t* which) const;
  std::uint64_t duration_ns(const Frame& f) const;
  std::uint64_t bits_ns(std::uint32_t bits) const;
  std::size_t transmit(const Candidate& c);
  std::size_t deliver(const Frame& f, std::uint8_t from, std::uint64_t at_ns);
  void destroy_by_error_frame(VirtualBusNode& tx, std::uint64_t start_ns, std::uint64_t frame_ns);
  void enter_bus_off(VirtualBusNode& n, std::uint64_t at_ns);
  void note_state_change(VirtualBusNode& n, BusState before);
  bool schedule(const Frame& f, std::uint8_t from, std::uint64_t at_ns);
  bool roll(std::uint32_t ppm);
  std::uint64_t random();

  VirtualBusConfig config_;
  FaultConfig faults_{};
  FaultCounters injected_{};
  bool faults_active_ = false;
  std::uint32_t faulted_ = 0;  ///< frames faulted since set_faults (for FaultConfig::max_faults)
  std::uint64_t rng_state_ = 0;
  std::span<VirtualBusNode> nodes_;
  std::span<detail::ScheduledDelivery> scheduled_;
  std::uint64_t schedule_order_ = 0;
  std::size_t scheduled_count_ = 0;  ///< used entries of scheduled_ (skip the scan when 0)
  std::uint64_t now_ns_ = 0;
  std::uint64_t bus_free_ns_ = 0;
  std::uint64_t busy_ns_ = 0;
};

namespace detail {
template <std::size_t Nodes, std::size_t TxDepth, std::size_t RxDepth, std::size_t ScheduledDepth>
struct VirtualBusStorage {
  std::array<VirtualBusNode, Nodes> nodes{};
  std::array<QueuedFrame, Nodes * TxDepth> tx{};
  std::array<Frame, Nodes * RxDepth> rx{};
  std::array<ScheduledDelivery, ScheduledDepth> scheduled{};
};
}  // namespace detail

/// A virtual bus with `Nodes` endpoints, each with a transmit queue of
/// `TxDepth` frames and a receive queue of `RxDepth` frames; `ScheduledDepth`
/// bounds the frames in flight through delay / duplicate faults.
/// Memory: about 88 bytes per frame slot; VirtualBus<4> is ~110 KiB.
template <std::size_t Nodes, std::size_t TxDepth = 32, std::size_t RxDepth = 256,
          std::size_t ScheduledDepth = 32>
class VirtualBus : private detail::VirtualBusStorage<Nodes, TxDepth, RxDepth, ScheduledDepth>,
                   public VirtualBusEngine {
  static_assert(Nodes >= 1 && Nodes <= 255, "a virtual bus has 1..255 nodes");
  static_assert(TxDepth >= 1 && RxDepth >= 1 && ScheduledDepth >= 1, "queues need room");
  using Storage = detail::VirtualBusStorage<Nodes, TxDepth, RxDepth, ScheduledDepth>;

 public:
  explicit VirtualBus(const VirtualBusConfig& config = {})
      : Storage(), VirtualBusEngine(config, Storage::nodes, Storage::tx, Storage::rx, Storage::scheduled) {}
};

}  // namespace loom::can
