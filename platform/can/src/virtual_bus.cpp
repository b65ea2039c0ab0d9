// The virtual bus as a discrete-event simulation: three kinds of events
// (end of a transmission, a scheduled late delivery, a bus-off recovery),
// always taken earliest first, so the outcome depends only on the inputs.
#include "loom/platform/can/virtual_bus.hpp"

namespace loom::can {
namespace {

constexpr std::uint64_t never = ~0ull;

// Arbitration order of ISO 11898-1 10.4.2.3: the bits after SOF compared
// MSB first, dominant (0) wins: base identifier, then RTR (base format) or
// SRR (extended, recessive), IDE, identifier extension, RTR (extended format),
// then FDF (a classic frame beats an FD frame with the same identifier).
// RTR / RRS of FD frames is dominant.
std::uint64_t arbitration_key(const Frame& f) {
  const std::uint64_t base = f.extended ? (f.id >> 18) & 0x7FFu : f.id & 0x7FFu;
  const std::uint64_t rtr = (f.rtr && !f.fd) ? 1u : 0u;
  const std::uint64_t fdf = f.fd ? 1u : 0u;
  if (!f.extended) return (base << 22) | (rtr << 21) | fdf;
  return (base << 22) | (1ull << 21) | (1ull << 20) | ((f.id & 0x3FFFFull) << 2) | (rtr << 1) | fdf;
}

BusState state_of(std::uint16_t tec, std::uint16_t rec, bool bus_off) {
  if (bus_off) return BusState::bus_off;
  const std::uint16_t worst = tec > rec ? tec : rec;
  if (worst >= error_passive_limit) return BusState::error_passive;
  if (worst >= error_warning_limit) return BusState::error_warning;
  return BusState::error_active;
}

}  // namespace

// ---------------------------------------------------------------- node

SendResult VirtualBusNode::send(const Frame& frame) {
  if (!is_well_formed(frame) || (frame.fd && !bus_->config_.fd)) {
    ++counters_.rejected;
    return SendResult::rejected;
  }
  if (bus_off_) return SendResult::bus_off;
  detail::QueuedFrame q;
  q.frame = frame;
  q.frame.timestamp_ns = 0;
  q.queued_ns = bus_->now_ns_;
  q.duration_ns = bus_->duration_ns(frame);
  if (!tx_.push(q)) {
    ++counters_.tx_full;
    return SendResult::tx_full;
  }
  ++counters_.sent;
  return SendResult::sent;
}

std::size_t VirtualBusNode::receive(std::span<Frame> out) {
  std::size_t n = 0;
  while (n < out.size() && !rx_.empty()) {
    out[n++] = rx_.front();
    rx_.pop();
  }
  counters_.received += n;
  return n;
}

BusState VirtualBusNode::state() const {
  return state_of(tec_, rec_, bus_off_);
}

bool VirtualBusNode::fd_enabled() const {
  return bus_->config_.fd;
}

bool VirtualBusNode::set_filters(std::span<const Filter> filters) {
  if (filters.size() > max_filters) return false;
  for (std::size_t i = 0; i < filters.size(); ++i) filters_[i] = filters[i];
  filter_count_ = filters.size();
  return true;
}

void VirtualBusNode::restart() {
  if (!bus_off_) return;
  bus_off_ = false;
  tec_ = 0;
  rec_ = 0;
  ++counters_.restarts;
}

// ---------------------------------------------------------------- engine

VirtualBusEngine::VirtualBusEngine(const VirtualBusConfig& config, std::span<VirtualBusNode> nodes,
                                   std::span<detail::QueuedFrame> tx_storage, std::span<Frame> rx_storage,
                                   std::span<detail::ScheduledDelivery> scheduled)
    : config_(config), nodes_(nodes), scheduled_(scheduled) {
  const std::size_t tx_depth = tx_storage.size() / nodes.size();
  const std::size_t rx_depth = rx_storage.size() / nodes.size();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    VirtualBusNode& n = nodes[i];
    n.bus_ = this;
    n.index_ = static_cast<std::uint8_t>(i);
    n.tx_.attach(tx_storage.data() + i * tx_depth, tx_depth);
    n.rx_.attach(rx_storage.data() + i * rx_depth, rx_depth);
    n.filters_[0] = Filter::everything();
    n.filter_count_ = 1;
  }
}

void VirtualBusEngine::set_faults(const FaultConfig& faults) {
  faults_ = faults;
  // splitmix64 needs no particular seed; mixing the seed once makes seeds 0, 1, 2 unrelated.
  rng_state_ = faults.seed ^ 0x9E3779B97F4A7C15ull;
  faulted_ = 0;
  faults_active_ = faults.drop_ppm || faults.delay_ppm || faults.duplicate_ppm || faults.corrupt_ppm ||
                   faults.error_frame_ppm || faults.bus_off_ppm;
}

// splitmix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number
// generators", OOPSLA 2014): small, fast, and good enough for fault dice.
std::uint64_t VirtualBusEngine::random() {
  std::uint64_t z = (rng_state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

bool VirtualBusEngine::roll(std::uint32_t ppm) {
  const bool hit = (random() % 1'000'000u) < ppm;
  return hit;
}

std::uint64_t VirtualBusEngine::bits_ns(std::uint32_t bits) const {
  return config_.timed ? bits_to_ns(bits, config_.rates.nominal_bps) : 0;
}

std::uint64_t VirtualBusEngine::duration_ns(const Frame& f) const {
  return config_.timed ? frame_duration_ns(f, config_.stuffing, config_.rates) : 0;
}

void VirtualBusEngine::note_state_change(VirtualBusNode& n, BusState before) {
  const BusState after = n.state();
  if (after == before) return;
  if (after == BusState::error_warning && before == BusState::error_active)
    ++n.counters_.error_warning_events;
  if (after == BusState::error_passive) ++n.counters_.error_passive_events;
}

void VirtualBusEngine::enter_bus_off(VirtualBusNode& n, std::uint64_t at_ns) {
  if (n.bus_off_) return;
  n.bus_off_ = true;
  n.bus_off_at_ns_ = at_ns;
  n.tec_ = bus_off_limit;
  ++n.counters_.bus_off_events;
  n.counters_.tx_aborted += n.tx_.size();
  n.tx_.clear();
}

void VirtualBusEngine::force_bus_off(std::size_t i) {
  if (i >= nodes_.size() || nodes_[i].bus_off_) return;
  ++injected_.bus_offs;
  enter_bus_off(nodes_[i], now_ns_);
}

// The frame is hit in its last bit of end of frame (the longest it can take
// to be destroyed): an error frame follows, then the bus is free again.
void VirtualBusEngine::destroy_by_error_frame(VirtualBusNode& tx, std::uint64_t start_ns,
                                              std::uint64_t frame_ns) {
  const std::uint64_t end = start_ns + frame_ns - bits_ns(intermission_bits) + bits_ns(error_frame_bits);
  busy_ns_ += end - start_ns;
  bus_free_ns_ = end;
  for (VirtualBusNode& n : nodes_) {
    if (n.bus_off_) continue;
    const BusState before = n.state();
    ++n.counters_.error_frames;
    if (&n == &tx) {
      n.tec_ = static_cast<std::uint16_t>(n.tec_ + 8);  // ISO 11898-1 12.1.4.2 rule 3
    } else if (n.rec_ < error_passive_limit) {
      n.rec_ = static_cast<std::uint16_t>(n.rec_ + 1);  // rule 1
    }
    if (n.tec_ >= bus_off_limit) {
      enter_bus_off(n, end);
    } else {
      note_state_change(n, before);
    }
  }
}

VirtualBusEngine::Candidate VirtualBusEngine::next_transmission() const {
  // The bus starts the next frame when it is free and some frame is queued;
  // every head queued by then takes part in the arbitration.
  std::uint64_t earliest = never;
  for (const VirtualBusNode& n : nodes_)
    if (!n.bus_off_ && !n.tx_.empty() && n.tx_.front().queued_ns < earliest)
      earliest = n.tx_.front().queued_ns;
  Candidate c;
  if (earliest == never) return c;
  c.start_ns = earliest > bus_free_ns_ ? earliest : bus_free_ns_;
  std::uint64_t best = never;
  for (VirtualBusNode& n : nodes_) {
    if (n.bus_off_ || n.tx_.empty() || n.tx_.front().queued_ns > c.start_ns) continue;
    const std::uint64_t key = arbitration_key(n.tx_.front().frame);
    if (key < best) {
      best = key;
      c.node = &n;
    }
  }
  return c;
}

std::uint64_t VirtualBusEngine::next_scheduled_ns(std::size_t* which) const {
  std::uint64_t best = never;
  std::uint64_t best_order = never;
  if (scheduled_count_ == 0) return never;
  for (std::size_t i = 0; i < scheduled_.size(); ++i) {
    const detail::ScheduledDelivery& s = scheduled_[i];
    if (!s.used) continue;
    if (s.deliver_ns < best || (s.deliver_ns == best && s.order < best_order)) {
      best = s.deliver_ns;
      best_order = s.order;
      *which = i;
    }
  }
  return best;
}

std::uint64_t VirtualBusEngine::next_recovery_ns(std::size_t* which) const {
  if (!config_.auto_restart) return never;
  const std::uint64_t recovery = config_.bus_off_recovery_ns
                                     ? config_.bus_off_recovery_ns
                                     : bits_to_ns(bus_off_recovery_bits, config_.rates.nominal_bps);
  std::uint64_t best = never;
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (!nodes_[i].bus_off_) continue;
    const std::uint64_t t = nodes_[i].bus_off_at_ns_ + recovery;
    if (t < best) {
      best = t;
      *which = i;
    }
  }
  return best;
}

std::uint64_t VirtualBusEngine::next_event_ns() const {
  std::size_t unused = 0;
  std::uint64_t t = next_scheduled_ns(&unused);
  const std::uint64_t r = next_recovery_ns(&unused);
  if (r < t) t = r;
  const Candidate c = next_transmission();
  if (c.node != nullptr) {
    const std::uint64_t end = c.start_ns + c.node->tx_.front().duration_ns;
    if (end < t) t = end;
  }
  return t;
}

bool VirtualBusEngine::schedule(const Frame& f, std::uint8_t from, std::uint64_t at_ns) {
  for (detail::ScheduledDelivery& s : scheduled_) {
    if (s.used) continue;
    s.frame = f;
    s.deliver_ns = at_ns;
    s.order = schedule_order_++;
    s.from_node = from;
    s.used = true;
    ++scheduled_count_;
    return true;
  }
  return false;
}

std::size_t VirtualBusEngine::deliver(const Frame& f, std::uint8_t from, std::uint64_t at_ns) {
  std::size_t delivered = 0;
  for (VirtualBusNode& n : nodes_) {
    if (n.index_ == from || n.bus_off_) continue;
    if (!passes_any(std::span<const Filter>(n.filters_.data(), n.filter_count_), f)) continue;
    Frame copy = f;
    copy.timestamp_ns = at_ns;
    if (n.rx_.push(copy)) {
      ++delivered;
    } else {
      ++n.counters_.dropped;
    }
  }
  return delivered;
}

std::size_t VirtualBusEngine::transmit(const Candidate& c) {
  VirtualBusNode& tx = *c.node;
  Frame f = tx.tx_.front().frame;
  const std::uint64_t frame_ns = tx.tx_.front().duration_ns;
  const bool eligible = faults_active_ && (f.id & faults_.id_mask) == (faults_.id_match & faults_.id_mask) &&
                        (faults_.sender < 0 || faults_.sender == static_cast<int>(tx.index_)) &&
                        (faults_.max_faults == 0 || faulted_ < faults_.max_faults);

  // Always the same dice in the same order for an eligible attempt, so one
  // fault's outcome never shifts the random stream of the others.
  bool error_frame = false, bus_off = false, drop = false, corrupt = false, duplicate = false, delay = false;
  std::uint64_t corrupt_bit = 0;
  if (eligible) {
    error_frame = roll(faults_.error_frame_ppm);
    bus_off = roll(faults_.bus_off_ppm);
    drop = roll(faults_.drop_ppm);
    corrupt = roll(faults_.corrupt_ppm);
    corrupt_bit = random();
    duplicate = roll(faults_.duplicate_ppm);
    delay = roll(faults_.delay_ppm);
    if (error_frame || bus_off || drop || corrupt || duplicate || delay) ++faulted_;
  }

  if (bus_off) {
    ++injected_.bus_offs;
    const std::uint64_t end = c.start_ns + frame_ns - bits_ns(intermission_bits) + bits_ns(error_frame_bits);
    busy_ns_ += end - c.start_ns;
    bus_free_ns_ = end;
    for (VirtualBusNode& n : nodes_)
      if (!n.bus_off_) ++n.counters_.error_frames;
    enter_bus_off(tx, end);
    return 0;
  }
  if (error_frame) {
    ++injected_.error_frames;
    destroy_by_error_frame(tx, c.start_ns, frame_ns);
    return 0;
  }

  // Success: ISO 11898-1 12.1.4.2 rules 7 and 8 lower the error counters.
  tx.tx_.pop();
  ++tx.transmitted_;
  {
    const BusState before = tx.state();
    if (tx.tec_ > 0) --tx.tec_;
    note_state_change(tx, before);
  }
  for (VirtualBusNode& n : nodes_) {
    if (&n == &tx || n.bus_off_) continue;
    if (n.rec_ > error_passive_limit - 1) {
      n.rec_ = error_passive_limit - 1;
    } else if (n.rec_ > 0) {
      --n.rec_;
    }
  }
  busy_ns_ += frame_ns;
  bus_free_ns_ = c.start_ns + frame_ns;
  const std::uint64_t end_of_frame = bus_free_ns_ - bits_ns(intermission_bits);

  if (drop) {
    ++injected_.dropped;
    return 0;
  }
  if (corrupt && !f.rtr && f.len > 0) {
    const auto bit = static_cast<std::size_t>(corrupt_bit % (8u * f.len));
    f.data[bit / 8] = static_cast<std::uint8_t>(f.data[bit / 8] ^ (1u << (bit % 8)));
    ++injected_.corrupted;
  }
  std::size_t delivered = 0;
  if (delay && schedule(f, tx.index_, end_of_frame + faults_.delay_ns)) {
    ++injected_.delayed;
  } else {
    delivered += deliver(f, tx.index_, end_of_frame);
  }
  if (duplicate && schedule(f, tx.index_, end_of_frame + (frame_ns ? frame_ns : 1))) {
    ++injected_.duplicated;
    ++tx.duplicated_;
  }
  return delivered;
}

std::size_t VirtualBusEngine::advance_to(std::uint64_t t_ns) {
  if (t_ns < now_ns_) return 0;
  std::size_t delivered = 0;
  for (;;) {
    std::size_t scheduled_index = 0;
    std::size_t recovery_index = 0;
    const std::uint64_t scheduled_at = next_scheduled_ns(&scheduled_index);
    const std::uint64_t recovery_at = next_recovery_ns(&recovery_index);
    const Candidate c = next_transmission();
    std::uint64_t delivery_at = never;
    if (c.node != nullptr)
      delivery_at = c.start_ns + c.node->tx_.front().duration_ns - bits_ns(intermission_bits);

    // Earliest event first; at equal times: recoveries, then late deliveries,
    // then the transmission (a fixed, documented order).
    if (recovery_at <= t_ns && recovery_at <= scheduled_at && recovery_at <= delivery_at) {
      VirtualBusNode& n = nodes_[recovery_index];
      n.restart();
      continue;
    }
    if (scheduled_at <= t_ns && scheduled_at <= delivery_at) {
      detail::ScheduledDelivery& s = scheduled_[scheduled_index];
      s.used = false;
      --scheduled_count_;
      delivered += deliver(s.frame, s.from_node, s.deliver_ns);
      continue;
    }
    // A transmission counts once its end of frame is reached by t_ns.
    if (c.node != nullptr && delivery_at <= t_ns) {
      delivered += transmit(c);
      continue;
    }
    break;
  }
  now_ns_ = t_ns;
  return delivered;
}

std::size_t VirtualBusEngine::run_until_idle(std::uint64_t limit_ns) {
  std::size_t delivered = 0;
  for (;;) {
    const std::uint64_t t = next_event_ns();
    if (t == never || t > limit_ns) break;
    // End of a transmission means its end of frame plus the intermission.
    delivered += advance_to(t > now_ns_ ? t : now_ns_);
  }
  return delivered;
}

}  // namespace loom::can
