#pragma once
// NMT commands (master -> slaves, COB-ID 0x000) and the heartbeat protocol
// (slave -> master, COB-ID 0x700 + node), CiA 301 sections 7.2.8.3 / 7.2.8.3.2.
// Both directions are here: the master encodes NMT and consumes heartbeats,
// a simulated slave decodes NMT and produces heartbeats.
#include <array>
#include <cstddef>
#include <cstdint>

#include "loom/platform/can/frame.hpp"
#include "loom/platform/canopen/cob_id.hpp"
#include "loom/platform/canopen/frame_status.hpp"

namespace loom::canopen {

enum class NmtCommand : std::uint8_t {
  start_remote_node = 0x01,
  stop_remote_node = 0x02,
  enter_pre_operational = 0x80,
  reset_node = 0x81,
  reset_communication = 0x82,
};

constexpr bool is_nmt_command(std::uint8_t b) {
  return b == 0x01 || b == 0x02 || b == 0x80 || b == 0x81 || b == 0x82;
}

inline constexpr std::uint8_t nmt_all_nodes = 0;  ///< node 0 addresses every node

/// Frame layout: id 0x000, 2 bytes [command, node].
constexpr can::Frame encode_nmt(NmtCommand cmd, std::uint8_t node) {
  return can::make_frame(cob::nmt, {static_cast<std::uint8_t>(cmd), node});
}

struct NmtRequest {
  NmtCommand command = NmtCommand::stop_remote_node;
  std::uint8_t node = 0;  ///< 0 = all nodes
  /// True if a slave with ID `own` must act on it.
  constexpr bool addresses(std::uint8_t own) const { return node == nmt_all_nodes || node == own; }
};

/// Slave side: parse an NMT frame. Node IDs above 127 are rejected.
constexpr FrameStatus decode_nmt(const can::Frame& f, NmtRequest& out) {
  if (auto s = check_basic(f); s != FrameStatus::ok) return s;
  if (f.id != cob::nmt) return FrameStatus::unexpected_id;
  if (f.len != 2) return FrameStatus::wrong_length;
  if (!is_nmt_command(f.data[0])) return FrameStatus::unknown_command;
  if (f.data[1] > node_id_max) return FrameStatus::node_mismatch;
  out.command = static_cast<NmtCommand>(f.data[0]);
  out.node = f.data[1];
  return FrameStatus::ok;
}

/// NMT states as carried in the heartbeat byte (bit 7, the toggle of node guarding, is 0).
enum class NmtState : std::uint8_t {
  boot_up = 0x00,
  stopped = 0x04,
  operational = 0x05,
  pre_operational = 0x7F,
};

constexpr bool is_nmt_state(std::uint8_t b) {
  return b == 0x00 || b == 0x04 || b == 0x05 || b == 0x7F;
}

constexpr const char* to_string(NmtState s) {
  switch (s) {
    case NmtState::boot_up:
      return "boot-up";
    case NmtState::stopped:
      return "stopped";
    case NmtState::operational:
      return "operational";
    case NmtState::pre_operational:
      return "pre-operational";
  }
  return "unknown";
}

struct Heartbeat {
  std::uint8_t node = 0;
  NmtState state = NmtState::boot_up;
};

/// Slave side: heartbeat / boot-up frame, id 0x700 + node, 1 byte [state].
constexpr can::Frame encode_heartbeat(std::uint8_t node, NmtState state) {
  return can::make_frame(heartbeat_cob_id(node), {static_cast<std::uint8_t>(state)});
}

constexpr FrameStatus decode_heartbeat(const can::Frame& f, Heartbeat& out) {
  if (auto s = check_basic(f); s != FrameStatus::ok) return s;
  const CobIdParts parts = classify_cob_id(f.id);
  if (parts.function != CobFunction::heartbeat) return FrameStatus::unexpected_id;
  if (f.len != 1) return FrameStatus::wrong_length;
  if (!is_nmt_state(f.data[0])) return FrameStatus::unknown_command;
  out.node = parts.node;
  out.state = static_cast<NmtState>(f.data[0]);
  return FrameStatus::ok;
}

enum class Liveness : std::uint8_t {
  waiting,    ///< monitored, no heartbeat yet, still inside the timeout
  alive,      ///< last heartbeat younger than the timeout
  timed_out,  ///< no heartbeat for longer than the timeout (latched until the next heartbeat)
};

constexpr const char* to_string(Liveness l) {
  switch (l) {
    case Liveness::waiting:
      return "waiting";
    case Liveness::alive:
      return "alive";
    case Liveness::timed_out:
      return "timed out";
  }
  return "unknown";
}

struct NodeHealth {
  std::uint8_t node = 0;
  std::uint64_t timeout_ns = 0;
  std::uint64_t last_seen_ns = 0;  ///< time of the last heartbeat, or when monitoring started
  bool seen = false;               ///< at least one heartbeat received
  NmtState state = NmtState::boot_up;
  Liveness liveness = Liveness::waiting;
  std::uint32_t heartbeats = 0;
  std::uint32_t boot_ups = 0;  ///< boot-up messages: a node that reboots mid-run resets its drive
  std::uint32_t timeouts = 0;  ///< times the node went from alive/waiting to timed out
};

/// Heartbeat consumer (CiA 301 object 0x1016): one timeout per monitored node.
/// `Capacity` is the number of nodes it can watch; add_node says false when full.
template <std::size_t Capacity>
class HeartbeatConsumer {
 public:
  /// Start monitoring `node`: it must send a heartbeat within timeout_ns of now_ns.
  bool add_node(std::uint8_t node, std::uint64_t timeout_ns, std::uint64_t now_ns) {
    if (!is_valid_node_id(node) || timeout_ns == 0 || find(node) != nullptr || count_ == Capacity)
      return false;
    NodeHealth& h = nodes_[count_++];
    h = NodeHealth{};
    h.node = node;
    h.timeout_ns = timeout_ns;
    h.last_seen_ns = now_ns;
    return true;
  }

  /// Feed any received frame. Returns ok for a heartbeat of a monitored node,
  /// node_mismatch for a heartbeat of an unmonitored node, the decode status otherwise.
  FrameStatus on_frame(const can::Frame& f, std::uint64_t now_ns) {
    Heartbeat hb;
    const FrameStatus s = decode_heartbeat(f, hb);
    if (s != FrameStatus::ok) return counters_.record(s);
    NodeHealth* h = find(hb.node);
    if (h == nullptr) return counters_.record(FrameStatus::node_mismatch);
    h->seen = true;
    h->state = hb.state;
    h->last_seen_ns = now_ns;
    h->liveness = Liveness::alive;
    ++h->heartbeats;
    if (hb.state == NmtState::boot_up) ++h->boot_ups;
    return counters_.record(FrameStatus::ok);
  }

  /// Check every node's timeout at now_ns. Returns how many nodes are timed out.
  std::size_t update(std::uint64_t now_ns) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < count_; ++i) {
      NodeHealth& h = nodes_[i];
      // now_ns before last_seen_ns (clock handed in out of order) counts as age 0.
      const std::uint64_t age = now_ns > h.last_seen_ns ? now_ns - h.last_seen_ns : 0;
      if (age > h.timeout_ns) {
        if (h.liveness != Liveness::timed_out) ++h.timeouts;
        h.liveness = Liveness::timed_out;
      }
      if (h.liveness == Liveness::timed_out) ++n;
    }
    return n;
  }

  /// Health of `node`, or nullptr if it is not monitored.
  const NodeHealth* health(std::uint8_t node) const {
    for (std::size_t i = 0; i < count_; ++i)
      if (nodes_[i].node == node) return &nodes_[i];
    return nullptr;
  }
  /// True if every monitored node is alive (seen and not timed out).
  bool all_alive() const {
    for (std::size_t i = 0; i < count_; ++i)
      if (nodes_[i].liveness != Liveness::alive) return false;
    return count_ > 0;
  }
  std::size_t size() const { return count_; }
  const FrameCounters& counters() const { return counters_; }

 private:
  NodeHealth* find(std::uint8_t node) {
    for (std::size_t i = 0; i < count_; ++i)
      if (nodes_[i].node == node) return &nodes_[i];
    return nullptr;
  }
  std::array<NodeHealth, Capacity> nodes_{};
  std::size_t count_ = 0;
  FrameCounters counters_{};
};

/// Time the master waits for a node's boot-up message after an NMT reset command
/// before it sends the command again (ns). CiA 301 (7.2.8, network management) sets
/// no such time: NMT module control is unconfirmed, and the only sign that a reset
/// took effect is the boot-up message (COB-ID 0x700 + node, one byte 0x00), sent once
/// when the node leaves Initialisation for Pre-operational; neither is repeated by the
/// node. Reset communication only re-initialises the communication objects
/// (0x1000-0x1FFF): the virtual drives (sim/drives) answer within their next 1 ms
/// cycle. 300 ms is 300 such cycles; with the retries below the start-up gives up after
/// 6 x 300 ms = 1.8 s, inside the single 2 s wait it had before it retried. A slow node
/// is not hurt by a retry: CiA 301's NMT state diagram leaves Initialisation only for
/// Pre-operational, with the boot-up message, so a reset reaching a node still
/// initialising is not acted on and the boot-up that follows counts; one reaching it just
/// after its boot-up resets it once more, before any start-up SDO write (those start only
/// once every boot-up is in and go out after the reset, from the same sender on the same
/// bus). Its second boot-up is ignored here; should it come once the SDO configuration has
/// begun, the configuration takes it for a reboot and runs that node's list again
/// (SdoSequence::on_boot_up): one write list more, never a node left half configured.
inline constexpr std::uint64_t boot_up_timeout_ns = 300'000'000;

/// Times an NMT reset is sent again to a node whose boot-up message has not arrived
/// (at most 1 + 5 resets per node). A node fails to boot when its reset or its boot-up
/// is lost, q = 1 - (1 - p)^2 at a frame loss rate p; N nodes fail with about
/// N q^(1 + retries): for the Panda's 7 drives 3.3e-4 at p = 10 % and 4e-10 at p = 1 %
/// (the same count as sdo_max_retries, with the same reasoning).
inline constexpr std::uint8_t nmt_reset_max_retries = 5;

enum class [[nodiscard]] BootUpStatus : std::uint8_t {
  idle,     ///< not started
  waiting,  ///< resets sent, boot-up messages outstanding
  done,     ///< every node sent its boot-up message after a reset of ours
  failed,   ///< a node sent none after 1 + max_retries resets: failed_node()
};

/// Per node: resets sent and whether its boot-up came.
struct BootUpNode {
  std::uint8_t node = 0;
  std::uint8_t resets = 0;             ///< NMT resets sent to this node
  std::uint64_t reset_ns = 0;          ///< when the last one was sent
  bool booted = false;                 ///< a boot-up message arrived after the first reset
  std::uint32_t ignored_boot_ups = 0;  ///< boot-up messages before any reset of ours (not counted as booted)
};

/// The NMT master's start-up: reset every node, wait for each boot-up message, and send
/// the reset again, addressed to the node, to a node whose boot-up has not arrived within
/// timeout_ns, up to max_retries times. The first reset is one frame to all nodes (node 0,
/// CiA 301 7.2.8: `send` gets node nmt_all_nodes and puts it on every bus) unless
/// `broadcast_first` is false, then one addressed frame per node: on a bus of several
/// nodes the broadcast takes one frame's bus time instead of one per node. A boot-up counts
/// only after the node's first reset: one sent before (a power-on boot-up still queued)
/// says nothing about the reset. Fixed capacity, no heap.
template <std::size_t Capacity>
class BootUpSequence {
 public:
  constexpr BootUpSequence() = default;
  explicit constexpr BootUpSequence(NmtCommand reset, std::uint64_t timeout_ns = boot_up_timeout_ns,
                                    std::uint8_t max_retries = nmt_reset_max_retries,
                                    bool broadcast_first = true)
      : reset_(reset),
        timeout_ns_(timeout_ns),
        max_retries_(max_retries),
        broadcast_first_(broadcast_first) {}

  /// Watch `node` (1..127); false if invalid, already added, full, or started.
  constexpr bool add_node(std::uint8_t node) {
    if (!is_valid_node_id(node) || find(node) != nullptr || count_ == Capacity ||
        status_ != BootUpStatus::idle)
      return false;
    nodes_[count_] = BootUpNode{};
    nodes_[count_++].node = node;
    return true;
  }

  /// A decoded heartbeat: a boot-up of a node whose reset was sent marks it booted.
  /// Returns true if it did (a repeat of an already counted one returns false).
  constexpr bool on_heartbeat(const Heartbeat& hb) {
    if (hb.state != NmtState::boot_up) return false;
    BootUpNode* n = find(hb.node);
    if (n == nullptr || n->booted) return false;
    if (n->resets == 0) {
      ++n->ignored_boot_ups;
      return false;
    }
    n->booted = true;
    return true;
  }

  /// Advance at now_ns: `send(node, frame)` is called for every reset due (the first
  /// one(s), node nmt_all_nodes for the broadcast, and the retries of nodes that timed
  /// out). Call every cycle after feeding the received heartbeats.
  template <class Send>
  constexpr BootUpStatus step(std::uint64_t now_ns, Send&& send) {
    if (status_ == BootUpStatus::done || status_ == BootUpStatus::failed) return status_;
    if (count_ == 0) return status_;
    if (status_ == BootUpStatus::idle && broadcast_first_) {
      send(nmt_all_nodes, encode_nmt(reset_, nmt_all_nodes));
      for (std::size_t i = 0; i < count_; ++i) {
        nodes_[i].resets = 1;
        nodes_[i].reset_ns = now_ns;
      }
      return status_ = BootUpStatus::waiting;
    }
    bool all = true;
    for (std::size_t i = 0; i < count_; ++i) {
      BootUpNode& n = nodes_[i];
      if (n.booted) continue;
      all = false;
      const bool due = n.resets == 0 || (now_ns > n.reset_ns && now_ns - n.reset_ns > timeout_ns_);
      if (!due) continue;
      if (n.resets > max_retries_) {
        failed_ = i;
        return status_ = BootUpStatus::failed;
      }
      if (n.resets > 0) ++retries_;
      ++n.resets;
      n.reset_ns = now_ns;
      send(n.node, encode_nmt(reset_, n.node));
    }
    return status_ = all ? BootUpStatus::done : BootUpStatus::waiting;
  }

  constexpr BootUpStatus status() const { return status_; }
  /// Resets sent again after a timeout, over every node.
  constexpr std::uint32_t retries() const { return retries_; }
  /// After failed: the node that sent no boot-up, and the resets it was sent (1 + max_retries).
  constexpr std::uint8_t failed_node() const {
    return status_ == BootUpStatus::failed ? nodes_[failed_].node : 0;
  }
  constexpr std::uint8_t failed_attempts() const {
    return status_ == BootUpStatus::failed ? nodes_[failed_].resets : 0;
  }
  constexpr const BootUpNode* node(std::uint8_t id) const {
    for (std::size_t i = 0; i < count_; ++i)
      if (nodes_[i].node == id) return &nodes_[i];
    return nullptr;
  }
  constexpr std::size_t size() const { return count_; }
  constexpr std::uint8_t max_retries() const { return max_retries_; }
  constexpr std::uint64_t timeout_ns() const { return timeout_ns_; }

 private:
  constexpr BootUpNode* find(std::uint8_t id) {
    for (std::size_t i = 0; i < count_; ++i)
      if (nodes_[i].node == id) return &nodes_[i];
    return nullptr;
  }
  NmtCommand reset_ = NmtCommand::reset_communication;
  std::uint64_t timeout_ns_ = boot_up_timeout_ns;
  std::uint8_t max_retries_ = nmt_reset_max_retries;
  bool broadcast_first_ = true;
  std::array<BootUpNode, Capacity> nodes_{};
  std::size_t count_ = 0;
  std::size_t failed_ = 0;
  std::uint32_t retries_ = 0;
  BootUpStatus status_ = BootUpStatus::idle;
};

}  // namespace loom::canopen
