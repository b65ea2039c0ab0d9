#pragma once
// A fixed list of SDO accesses run one after another against one node: the
// start-up of a drive -- the checks of what it is (device type 0x1000, identity
// 0x1018: reads compared with the expected values) and its configuration (PDO
// mappings, heartbeat time 0x1017, mode of operation 0x6060, interpolation period
// 0x60C2 ...: writes).
#include <array>
#include <cstddef>
#include <cstdint>

#include "loom/platform/can/frame.hpp"
#include "loom/platform/canopen/pdo.hpp"
#include "loom/platform/canopen/sdo.hpp"

namespace loom::canopen {

enum class SdoAccess : std::uint8_t {
  download,  ///< write `value`
  verify,    ///< read, and require (read & mask) == (value & mask)
};

struct SdoWrite {
  ObjectAddress address{};
  std::uint32_t value = 0;  ///< written, or expected (verify)
  std::uint8_t size = 4;    ///< 1..4 bytes
  SdoAccess access = SdoAccess::download;
  std::uint32_t mask = 0xFFFFFFFFu;  ///< verify: the bits compared (0: any value, the object must exist)
  constexpr bool operator==(const SdoWrite&) const = default;
};

template <std::size_t Capacity>
struct SdoWriteList {
  std::array<SdoWrite, Capacity> writes{};
  std::size_t count = 0;
  bool overflowed = false;  ///< an add() was refused because the list was full

  constexpr bool add(ObjectAddress a, std::uint32_t value, std::uint8_t size) {
    if (count == Capacity || size < 1 || size > 4) {
      overflowed = overflowed || count == Capacity;
      return false;
    }
    writes[count++] = SdoWrite{a, value, size};
    return true;
  }
  /// A read of `a` whose value must equal `expected` in the bits of `mask`.
  constexpr bool add_verify(ObjectAddress a, std::uint32_t expected, std::uint32_t mask = 0xFFFFFFFFu) {
    if (count == Capacity) {
      overflowed = true;
      return false;
    }
    writes[count++] = SdoWrite{a, expected, 4, SdoAccess::verify, mask};
    return true;
  }
  /// Append `w` (either kind).
  constexpr bool append(const SdoWrite& w) {
    if (count == Capacity) {
      overflowed = true;
      return false;
    }
    writes[count++] = w;
    return true;
  }
};

enum class PdoKind : std::uint8_t { rpdo, tpdo };

inline constexpr std::uint32_t pdo_cob_id_invalid_bit = 0x80000000u;  ///< CiA 301 0x1400 sub 1 bit 31
inline constexpr std::uint8_t pdo_transmission_synchronous = 1;       ///< act / send on every SYNC

/// Append the CiA 301 mapping procedure for RPDO/TPDO `number` (1..4):
/// invalidate the COB-ID, clear the mapping, write the entries, set the entry
/// count, set the transmission type, validate the COB-ID. False if it does not fit.
/// `event_timer_ms` >= 0 also writes sub-index 5 (RPDO: the deadline, TPDO: the event time)
/// before the COB-ID is made valid.
template <std::size_t C, std::size_t N>
constexpr bool append_pdo_mapping_writes(SdoWriteList<C>& list, PdoKind kind, unsigned number,
                                         std::uint32_t cob_id, const PdoMapping<N>& mapping,
                                         std::uint8_t transmission_type = pdo_transmission_synchronous,
                                         std::int32_t event_timer_ms = -1) {
  if (number < 1 || number > 4) return false;
  if (C - list.count < mapping.count + 5 + (event_timer_ms >= 0 ? 1 : 0)) {
    list.overflowed = true;
    return false;
  }
  const auto comm = static_cast<std::uint16_t>((kind == PdoKind::rpdo ? 0x1400 : 0x1800) + number - 1);
  const auto map = static_cast<std::uint16_t>((kind == PdoKind::rpdo ? 0x1600 : 0x1A00) + number - 1);
  list.add({comm, 1}, cob_id | pdo_cob_id_invalid_bit, 4);
  list.add({map, 0}, 0, 1);
  for (std::size_t i = 0; i < mapping.count; ++i)
    list.add({map, static_cast<std::uint8_t>(i + 1)}, mapping.entries[i], 4);
  list.add({map, 0}, static_cast<std::uint32_t>(mapping.count), 1);
  list.add({comm, 2}, transmission_type, 1);
  if (event_timer_ms >= 0) list.add({comm, 5}, static_cast<std::uint32_t>(event_timer_ms), 2);
  list.add({comm, 1}, cob_id, 4);
  return true;
}

/// Time a start-up write waits for its confirmation before it is retried (ns).
/// CiA 301 sets no SDO timeout. A drive answers an expedited write from its object
/// dictionary within its own cycle (the virtual drives: the next 1 ms cycle), and the
/// two 8-byte frames take at most 2 x 135 bits = 0.27 ms at 1 Mbit/s (busplan.hpp,
/// worst-case stuffing): 100 ms is about 100 round trips, room for a drive busy with
/// its own start-up, while six attempts (below) still fit well inside a second.
inline constexpr std::uint64_t sdo_write_timeout_ns = 100'000'000;

/// Times a timed-out start-up write is sent again before the start-up fails (so at
/// most 1 + 5 requests per write). A write is lost when its request or its response is,
/// q = 1 - (1 - p)^2 at a frame loss rate p; a write list of W writes fails with about
/// W q^(1 + retries). The Panda start-up is 7 drives x 20 writes (FD plan, startup.hpp):
/// with 5 retries that is 140 * 0.19^6 = 0.7 % at p = 10 % (the loss the campaign's
/// running phase no longer tolerates) and 1e-8 at p = 1 %; 3 retries would give 18 % and
/// 2e-5. Worst case a write takes 6 x sdo_write_timeout_ns = 0.6 s; the drives' lists
/// run in parallel.
inline constexpr std::uint8_t sdo_max_retries = 5;

/// Times a write list is begun again because its node sent a boot-up message in the middle of
/// it (on_boot_up), before the sequence fails. CiA 301 (7.2.8.3.2.1) sends the boot-up once each
/// time a node leaves Initialisation, which restores its communication objects (0x1000-0x1FFF:
/// the PDO configuration, the heartbeat time): during the configuration it says the node
/// rebooted on its own (a watchdog, a brown-out) or acted on a reset sent just as its earlier
/// boot-up arrived (BootUpSequence's retry, nmt.hpp), and what was written may be gone. One
/// restart covers one such event; a node that reboots three more times within its own
/// configuration (a few tens of ms for the Panda's lists, startup.hpp) is in a reset loop that a
/// fifth configuration would not end. So at most 1 + 3 runs of the list per node, then failed()
/// with rebooted().
inline constexpr std::uint8_t sdo_max_reconfigurations = 3;

enum class [[nodiscard]] SdoSequenceStatus : std::uint8_t {
  idle,     ///< not started, or begun again after a boot-up (the next step() sends the first write)
  send,     ///< `out` holds a request: send it this cycle
  waiting,  ///< a request is in flight
  done,     ///< every write confirmed
  failed,   ///< an access was aborted, or timed out 1 + max_retries times: see failed_write / abort_code;
            ///< or a verified read gave another value: mismatch(), read_value();
            ///< or the node rebooted more than max_reconfigurations times: rebooted()
};

/// Runs a write list through an SdoClient (any capacity), one access at a time (a verify is an
/// upload whose value is compared; a mismatch fails the sequence like an abort).
/// A write that times out is sent again (SdoClient::retry) up to `max_retries`
/// times; an abort by the server fails at once (the server said no: asking again
/// gets the same answer). A boot-up message of the node, fed with on_boot_up, begins the
/// list again from its first write, up to `max_reconfigurations` times.
template <std::size_t Capacity>
class SdoSequence {
 public:
  constexpr SdoSequence() = default;
  constexpr SdoSequence(std::uint8_t node, const SdoWriteList<Capacity>& list, std::uint64_t timeout_ns,
                        std::uint8_t max_retries = sdo_max_retries,
                        std::uint8_t max_reconfigurations = sdo_max_reconfigurations)
      : node_(node),
        list_(list),
        timeout_ns_(timeout_ns),
        max_retries_(max_retries),
        max_reconfigurations_(max_reconfigurations) {}

  /// The node sent a boot-up message (NMT state 0x00): it went through Initialisation and the
  /// writes confirmed so far may be lost (see sdo_max_reconfigurations), whether the list is
  /// under way or done. The list is run again from its first write, which the next step() sends;
  /// the request in flight, if any, is given up (SdoClient::cancel: its answer, should it still
  /// come, is stale). Counted in reconfigurations(). A boot-up beyond max_reconfigurations fails
  /// the sequence instead (rebooted(); failed_write() is the write under way, abort_code() 0,
  /// nothing to send: the node did not lose a transfer of ours, it lost its state). Returns true
  /// if it restarted or failed the sequence; false before the first step() or before the first
  /// step() after a restart (nothing written since: a second boot-up there changes nothing), and
  /// after a failure.
  template <class Client>
  bool on_boot_up(Client& client) {
    if (status_ == SdoSequenceStatus::idle || status_ == SdoSequenceStatus::failed) return false;
    client.cancel(node_);
    if (reconfigurations_ >= max_reconfigurations_) {
      rebooted_ = true;
      (void)fail(next_, 0);  // status() is failed from now on
      return true;
    }
    ++reconfigurations_;
    next_ = 0;
    attempts_ = 0;
    status_ = SdoSequenceStatus::idle;
    return true;
  }

  /// Advance: call every cycle after feeding received frames to the client.
  /// Returns send when `out` must be transmitted: the next request, a retry of a
  /// timed-out one, or, once, the abort that tells the server a write timed out for
  /// the last time (status() is then failed).
  template <class Client>
  SdoSequenceStatus step(Client& client, std::uint64_t now_ns, can::Frame& out) {
    if (status_ == SdoSequenceStatus::done || status_ == SdoSequenceStatus::failed) return status_;
    client.update(now_ns);
    const SdoTransfer* t = client.transfer(node_);
    if (t == nullptr) return fail(0, sdo_abort::general_error);
    if (status_ == SdoSequenceStatus::waiting) {
      if (t->state == SdoTransferState::in_progress) return status_;
      if (t->state != SdoTransferState::succeeded) {
        const std::uint32_t code = t->abort_code;
        if (t->state == SdoTransferState::timed_out && t->attempts <= max_retries_ &&
            client.retry(node_, now_ns, out) == SdoStartStatus::started) {
          ++retries_;
          return SdoSequenceStatus::send;  // still waiting
        }
        if (t->state == SdoTransferState::timed_out) {
          attempts_ = t->attempts;
          out = client.abort_frame(node_);
          client.clear(node_);
          (void)fail(next_, code);
          return SdoSequenceStatus::send;  // the abort; status() is failed from now on
        }
        client.clear(node_);
        return fail(next_, code);
      }
      const SdoWrite& done = list_.writes[next_];
      if (done.access == SdoAccess::verify && (t->value & done.mask) != (done.value & done.mask)) {
        read_value_ = t->value;
        mismatch_ = true;
        client.clear(node_);
        return fail(next_, 0);
      }
      if (done.access == SdoAccess::verify) read_value_ = t->value;
      client.clear(node_);
      ++next_;
    }
    if (next_ >= list_.count) return status_ = SdoSequenceStatus::done;
    const SdoWrite& w = list_.writes[next_];
    const SdoStartStatus started =
        w.access == SdoAccess::verify
            ? client.start_upload(node_, w.address, now_ns, timeout_ns_, out)
            : client.start_download(node_, w.address, w.value, w.size, now_ns, timeout_ns_, out);
    if (started != SdoStartStatus::started) return fail(next_, sdo_abort::general_error);
    status_ = SdoSequenceStatus::waiting;
    return SdoSequenceStatus::send;
  }

  SdoSequenceStatus status() const { return status_; }
  std::size_t completed() const { return next_; }
  std::size_t failed_write() const { return failed_write_; }
  std::uint32_t abort_code() const { return abort_code_; }
  /// True after a timeout failure (every attempt unanswered): the last `out` of step() was an
  /// abort for the server. (Not for a server's own abort, whatever its code.)
  bool timed_out() const { return attempts_ > 0; }
  /// Requests sent again after a timeout, over the whole list.
  std::uint32_t retries() const { return retries_; }
  /// After a timeout failure: the requests sent for the failed write (1 + max_retries).
  std::uint8_t failed_attempts() const { return attempts_; }
  std::uint8_t max_retries() const { return max_retries_; }
  /// Times the list was begun again after a boot-up message of the node (on_boot_up).
  std::uint8_t reconfigurations() const { return reconfigurations_; }
  std::uint8_t max_reconfigurations() const { return max_reconfigurations_; }
  /// True after the failure on a boot-up beyond max_reconfigurations (not a timeout, not an abort).
  bool rebooted() const { return rebooted_; }
  /// True after a verified read gave a value other than expected (read_value() has it).
  bool mismatch() const { return mismatch_; }
  /// The value of the last verified read (the failed one after a mismatch).
  std::uint32_t read_value() const { return read_value_; }
  /// The list this sequence runs.
  const SdoWriteList<Capacity>& list() const { return list_; }

 private:
  SdoSequenceStatus fail(std::size_t which, std::uint32_t code) {
    failed_write_ = which;
    abort_code_ = code;
    return status_ = SdoSequenceStatus::failed;
  }
  std::uint8_t node_ = 0;
  SdoWriteList<Capacity> list_{};
  std::uint64_t timeout_ns_ = 0;
  std::uint8_t max_retries_ = sdo_max_retries;
  std::uint8_t max_reconfigurations_ = sdo_max_reconfigurations;
  std::uint8_t attempts_ = 0;
  std::uint8_t reconfigurations_ = 0;
  bool rebooted_ = false;
  bool mismatch_ = false;
  std::uint32_t read_value_ = 0;
  std::uint32_t retries_ = 0;
  std::size_t next_ = 0;
  std::size_t failed_write_ = 0;
  std::uint32_t abort_code_ = 0;
  SdoSequenceStatus status_ = SdoSequenceStatus::idle;
};

}  // namespace loom::canopen
