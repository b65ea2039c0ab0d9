#pragma once
// A group of CiA 402 drives on a set of CAN buses, as one master sees them:
// the bring-up (NMT reset communication with retries, per drive the identity
// checks and start-up writes of cia402::make_startup_sequence -- 0x1000 and 0x1018
// read and compared first, then its configuration -- with retries and
// re-configuration after a reboot, NMT start, the CiA 402 enable; after a failed
// start-up every drive is sent to NMT pre-operational), and the cyclic exchange (feedback TPDOs
// decoded, statuswords into each drive's state machine, RPDOs with the
// controlword and the CSP target -- and, where the drive's set-points carry it,
// the counter of the SYNC that applies them --, SYNC), with duplicate filtering.
//
// A firmware composes it with a supervisor and a trajectory source (the Panda
// controller in platform/controller does). It owns no bus: it sends and receives
// through a can::BusSet the owner shares with other groups, and it is told the
// time. Per period, in this order:
//   begin_period()                      a fresh receive window
//   on_frame(bus, frame, now)           for every frame read (BusSet::receive)
//   estimate(now, q, qd, count_missing) positions/velocities, statuswords
//   report_to(supervisor inputs)        drive state, stamps, EMCY per joint
//   step_bring_up(now)                  while the drives come up (compute); send_queued() to
//                                       send its NMT/SDO frames at once
//   transmit(now, targets, sent)        queued NMT/SDO frames, then one RPDO per drive
//   sync()                              SYNC on every bus of the group
// (The Panda controller sends the set-points and SYNC right after begin_period/on_frame, before
// estimate: the order is a ring, each SYNC's answers read in the next window.)
// Members are numbered in the order they were added; each names the robot joint
// it moves, and the arrays the group reads and writes are indexed by that joint.
//
// Freestanding: fixed capacity, no heap, no exceptions, no OS.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "loom/core/demand.hpp"
#include "loom/core/scalar.hpp"
#include "loom/platform/can/bus_set.hpp"
#include "loom/platform/canopen/cob_id.hpp"
#include "loom/platform/canopen/emcy.hpp"
#include "loom/platform/canopen/identity.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sdo_sequence.hpp"
#include "loom/platform/canopen/sync.hpp"
#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/cia402/drive_state_machine.hpp"
#include "loom/platform/cia402/startup.hpp"
#include "loom/platform/supervisor/supervisor.hpp"

namespace loom::cia402 {

/// One drive of a group.
struct GroupMember {
  DriveConfig drive{};   ///< node ID, mode, scaling, PDO layout, interpolation period, heartbeat
  std::uint8_t bus = 0;  ///< index into the group's BusSet
  int joint = 0;         ///< the robot joint it moves: index into the arrays the group reads and writes
  /// The joint's velocity limit (rad/s; 0: not given), which bounds how far a late answer's
  /// position can lie from the drive's current one (see DriveGroup::on_frame).
  Scalar max_speed_rad_s = 0;
};

struct DriveGroupOptions {
  /// Each drive must send its boot-up message within this time after the NMT reset communication
  /// (canopen::boot_up_timeout_ns: 300 ms, the reasoning is there) ...
  std::uint64_t boot_timeout_ns = canopen::boot_up_timeout_ns;
  /// ... else the reset is sent to it again, addressed, up to this many times.
  std::uint8_t nmt_max_retries = canopen::nmt_reset_max_retries;
  /// Each attempt of an SDO start-up write must be confirmed within this time ...
  std::uint64_t sdo_timeout_ns = canopen::sdo_write_timeout_ns;
  /// ... else it is sent again, up to this many times.
  std::uint8_t sdo_max_retries = canopen::sdo_max_retries;
  /// A drive that reboots while it is configured, or enabled before hand_over(), has its
  /// start-up writes begun again from the first, up to this many times.
  std::uint8_t sdo_max_reconfigurations = canopen::sdo_max_reconfigurations;
  /// SYNC counter overflow value (CiA 301 0x1019): 0 = SYNC without counter, 2..240 = counter.
  std::uint8_t sync_counter_overflow = 0;
};

/// Where the group's bring-up is.
enum class GroupPhase : std::uint8_t {
  idle,         ///< not started
  booting,      ///< NMT reset communication sent (again on a timeout), waiting for each boot-up
  configuring,  ///< SDO start-up writes
  enabling,     ///< NMT start sent, state machines enabling the drives
  in_service,   ///< handed over (hand_over()): a reboot is now the supervisor's fault, not re-configured
  stopped,      ///< quick stop or disable requested, or the start-up abandoned: no more bring-up
};

constexpr const char* to_string(GroupPhase p) {
  switch (p) {
    case GroupPhase::idle:
      return "idle";
    case GroupPhase::booting:
      return "booting";
    case GroupPhase::configuring:
      return "configuring";
    case GroupPhase::enabling:
      return "enabling";
    case GroupPhase::in_service:
      return "in service";
    case GroupPhase::stopped:
      return "stopped";
  }
  return "unknown";
}

enum class [[nodiscard]] BringUpError : std::uint8_t {
  none,
  no_boot_up,                  ///< no boot-up after every NMT reset (attempts: resets sent)
  sdo_write_failed,            ///< a start-up write aborted by the drive (object, abort code)
  sdo_write_unanswered,        ///< a start-up write unanswered after every retry (attempts)
  rebooted_while_configuring,  ///< rebooted during its configuration 1 + sdo_max_reconfigurations times
  enable_failed,               ///< the CiA 402 state machine failed (drive_status)
  wrong_device_type,           ///< 0x1000 read is not DriveConfig::identity's (value expected, read_value)
  wrong_identity,              ///< a 0x1018 field read is not the expected one (object, value, read_value)
  identity_unreadable,         ///< the drive aborted the read of 0x1000 / 0x1018 (object, abort code)
  invalid_configuration,       ///< its identity checks and writes do not fit startup_write_capacity
};

struct BringUpFailure {
  BringUpError error = BringUpError::none;
  int member = -1;  ///< 0-based, in the order of add()
  int joint = -1;   ///< the member's robot joint
  std::uint8_t node = 0;
  std::uint8_t bus = 0;
  canopen::ObjectAddress object{};  ///< sdo_write_*, wrong_*, identity_unreadable: the object written or read
  /// A refused PDO mapping entry (0x1600:01 = 0x60400010): the object it maps (0x6040:00).
  bool maps_object = false;
  canopen::ObjectAddress mapped_object{};
  std::uint32_t value = 0;       ///< the value written; wrong_*: the value expected
  std::uint32_t read_value = 0;  ///< wrong_*: the value read
  std::uint32_t abort_code = 0;  ///< sdo_write_failed: the drive's; sdo_write_unanswered: 0x05040000
  std::uint8_t attempts = 0;        ///< see BringUpError
  DriveMachineStatus drive_status = DriveMachineStatus::idle;  ///< enable_failed
};

/// An EMCY received during the bring-up (booting, configuring, enabling).
struct StartupEmcy {
  int member = -1;
  int joint = -1;
  std::uint8_t node = 0;
  std::uint16_t error_code = 0;
  std::uint8_t error_register = 0;
  GroupPhase phase = GroupPhase::idle;
  std::uint64_t time_ns = 0;
};
inline constexpr std::size_t startup_emcy_capacity = 16;

enum class [[nodiscard]] BringUpStatus : std::uint8_t {
  idle,         ///< not started (or stopped before the drives were enabled)
  in_progress,  ///< booting, configuring or enabling
  enabled,      ///< every drive in operation enabled (and none being configured again)
  failed,       ///< see failure()
};

template <std::size_t Capacity, std::size_t MaxBuses>
class DriveGroup {
 public:
  using Buses = can::BusSet<MaxBuses>;
  using StartupSequence = canopen::SdoSequence<startup_write_capacity>;
  /// NMT/SDO frames per bus per period. At most 2 per drive and 2 more: an SDO request (or its
  /// retry or abort) and an addressed NMT start of a re-configured drive each, or an addressed
  /// reset each, plus the broadcast reset or start. A frame beyond it is counted as a send failure.
  static constexpr std::size_t tx_queue_capacity = 2 * Capacity + 2;
  /// The SYNCs a TPDO may answer: the latest and the 15 before it. A drive sends each TPDO once
  /// per SYNC (transmission type 1), so each TPDO taken answers one of these SYNCs not answered
  /// yet (the newest first); an answer may come late -- the frame delayed on the bus, the SYNC
  /// delayed, or both: the fault campaign's 5-period delays add up to 10 -- up to 15 SYNCs. A
  /// well-formed TPDO with no such SYNC left is a conflict: the drive cannot have sent it. Sized
  /// by the bit mask that tracks the SYNCs (Member::unanswered).
  static constexpr std::size_t feedback_answer_window = 16;

  DriveGroup() { member_of_node_.fill(-1); }
  DriveGroup(const DriveGroup&) = delete;
  DriveGroup& operator=(const DriveGroup&) = delete;

  /// Share `buses` (it must outlive the group) and set the options; before start().
  void attach(Buses& buses, const DriveGroupOptions& options = {}) {
    buses_ = &buses;
    options_ = options;
    sync_producer_ = canopen::SyncProducer(options.sync_counter_overflow);
  }

  /// Add a drive; false if the group is full or started, the node ID is not 1..127 or
  /// already in the group, the bus is not one of the attached set, or its set-points carry a
  /// SYNC counter (DriveConfig::sync_counter_overflow) other than the one the group's SYNC runs.
  [[nodiscard]] bool add(const GroupMember& m) {
    if (count_ == Capacity || phase_ != GroupPhase::idle || buses_ == nullptr) return false;
    if (!canopen::is_valid_node_id(m.drive.node_id) || member_of_node_[m.drive.node_id] >= 0) return false;
    if (m.bus >= buses_->count() || m.bus >= MaxBuses) return false;
    // Set-points that carry the SYNC counter need the group's SYNC to run that counter (0x1019).
    if (mirrors_sync_counter(m.drive) && m.drive.sync_counter_overflow != sync_producer_.overflow()) return false;
    Member& x = members_[count_];
    x = Member{};
    x.cfg = m.drive;
    x.bus = m.bus;
    x.joint = m.joint;
    x.machine = DriveStateMachine(m.drive.timeouts);
    // A late answer is at most feedback_answer_window - 1 SYNCs older than the current one: the
    // joint moved at most this far between them.
    x.max_answer_spread_rad = m.max_speed_rad_s > 0 ? m.max_speed_rad_s * Scalar(feedback_answer_window) *
                                                          Scalar(m.drive.cycle_us) * Scalar(1e-6)
                                                    : Scalar(0);
    member_of_node_[m.drive.node_id] = static_cast<std::int8_t>(count_);
    uses_bus_[m.bus] = true;
    // (Both have room: capacity Capacity, and the node is not known yet.)
    (void)sdo_.add_node(m.drive.node_id);
    (void)emcy_.add_node(m.drive.node_id);
    ++count_;
    return true;
  }

  std::size_t size() const { return count_; }
  GroupPhase phase() const { return phase_; }
  bool uses_bus(std::size_t b) const { return b < MaxBuses && uses_bus_[b]; }
  /// NMT start sent: the drives take RPDOs, and transmit() sends one to each from now on.
  bool started() const { return nmt_started_; }

  // ---------------------------------------------------------------- bring-up

  /// Begin the bring-up: the NMT reset communication goes out with the next step_bring_up().
  /// CiA 301: reset communication makes a node re-initialise its communication objects and
  /// announce itself with a boot-up message, so the start-up writes begin from a known state
  /// whatever ran before. The first reset is one frame to all nodes per bus, then, to a drive
  /// whose boot-up does not come, addressed resets (canopen::BootUpSequence).
  void start() {
    boot_ = canopen::BootUpSequence<Capacity>(canopen::NmtCommand::reset_communication, options_.boot_timeout_ns,
                                              options_.nmt_max_retries);
    for (std::size_t i = 0; i < count_; ++i) (void)boot_.add_node(members_[i].cfg.node_id);
    phase_ = count_ > 0 ? GroupPhase::booting : GroupPhase::in_service;
  }

  /// Advance the bring-up (call in compute, while it is not done): the frames it needs are
  /// queued for transmit(). booting -> configuring happens within one call (the first writes go
  /// out in the same period); configuring -> enabling when every write is confirmed.
  BringUpStatus step_bring_up(std::uint64_t now_ns) {
    switch (phase_) {
      case GroupPhase::idle:
        return BringUpStatus::idle;
      case GroupPhase::stopped:
        return failure_.error != BringUpError::none ? BringUpStatus::failed : BringUpStatus::idle;
      case GroupPhase::booting: {
        const canopen::BootUpStatus s = boot_.step(now_ns, [this](std::uint8_t node, const can::Frame& f) {
          if (node == canopen::nmt_all_nodes)
            queue_all(f);
          else
            queue(members_[static_cast<std::size_t>(member_of_node_[node])].bus, f);
        });
        if (s == canopen::BootUpStatus::failed) {
          BringUpFailure f;
          f.error = BringUpError::no_boot_up;
          f.node = boot_.failed_node();
          f.member = member_of_node_[f.node];
          f.attempts = boot_.failed_attempts();
          return fail(f);
        }
        if (s != canopen::BootUpStatus::done) return BringUpStatus::in_progress;
        for (std::size_t i = 0; i < count_; ++i) {
          Member& m = members_[i];
          const StartupWrites sequence = make_startup_sequence(m.cfg);  // 0x1000 / 0x1018 first
          if (sequence.overflowed) {
            BringUpFailure f;
            f.error = BringUpError::invalid_configuration;
            f.member = static_cast<int>(i);
            return fail(f);
          }
          m.startup = StartupSequence(m.cfg.node_id, sequence, options_.sdo_timeout_ns, options_.sdo_max_retries,
                                      options_.sdo_max_reconfigurations);
        }
        phase_ = GroupPhase::configuring;
      }
        [[fallthrough]];
      case GroupPhase::configuring: {
        // A drive that fails waits for the others to finish or fail, so that failures() names
        // every drive that does not come up, not only the first.
        bool all_done = true, any_running = false;
        for (std::size_t i = 0; i < count_; ++i) {
          (void)step_startup_writes(i, now_ns);
          const canopen::SdoSequenceStatus st = members_[i].startup.status();
          all_done = all_done && st == canopen::SdoSequenceStatus::done;
          any_running = any_running || (st != canopen::SdoSequenceStatus::done && st != canopen::SdoSequenceStatus::failed);
        }
        if (failure_count_ > 0) return any_running ? BringUpStatus::in_progress : fail(failures_[0]);
        if (all_done) {
          queue_all(canopen::encode_nmt(canopen::NmtCommand::start_remote_node, canopen::nmt_all_nodes));
          nmt_started_ = true;
          // TPDOs come from now on: the SYNCs before (pre-operational, unanswered) are not answered.
          for (std::size_t i = 0; i < count_; ++i) members_[i].unanswered = {};
          for (std::size_t i = 0; i < count_; ++i) (void)members_[i].machine.request_enable(now_ns);
          phase_ = GroupPhase::enabling;
        }
        return BringUpStatus::in_progress;
      }
      case GroupPhase::enabling:
      case GroupPhase::in_service: {
        bool all_reached = true;
        for (std::size_t i = 0; i < count_; ++i) {
          Member& m = members_[i];
          if (m.reconfiguring) {
            // Rebooted after the NMT start (see on_frame): its writes again, then its own NMT
            // start and enable; the others hold meanwhile, and the group is not enabled before it is back.
            if (!step_startup_writes(i, now_ns)) return fail(failures_[0]);
            all_reached = false;
            if (m.startup.status() != canopen::SdoSequenceStatus::done) continue;
            queue(m.bus, canopen::encode_nmt(canopen::NmtCommand::start_remote_node, m.cfg.node_id));
            (void)m.machine.request_enable(now_ns);
            m.reconfiguring = false;
            continue;
          }
          if (is_failure(m.machine.status())) {
            BringUpFailure f;
            f.error = BringUpError::enable_failed;
            f.member = static_cast<int>(i);
            f.drive_status = m.machine.status();
            return fail(f);
          }
          all_reached = all_reached && m.machine.status() == DriveMachineStatus::reached;
        }
        return all_reached ? BringUpStatus::enabled : BringUpStatus::in_progress;
      }
    }
    return BringUpStatus::in_progress;
  }

  /// The owner took the enabled drives into service (its supervisor was asked): from now on a
  /// boot-up message is no longer answered by a re-configuration (the drive lost its state
  /// under the owner's command; the supervisor sees it).
  void hand_over() {
    if (phase_ == GroupPhase::enabling) phase_ = GroupPhase::in_service;
  }

  /// Every drive to quick stop active (CiA 402; a drive that is not enabled takes it as
  /// switch-on disabled). Ends the bring-up.
  void request_quick_stop(std::uint64_t now_ns) {
    for (std::size_t i = 0; i < count_; ++i) (void)members_[i].machine.request_quick_stop(now_ns);
    phase_ = GroupPhase::stopped;
  }
  /// Every drive to switch-on disabled (nothing enabled yet: keep it so). Ends the bring-up.
  void request_disable(std::uint64_t now_ns) {
    for (std::size_t i = 0; i < count_; ++i) (void)members_[i].machine.request_disable(now_ns);
    phase_ = GroupPhase::stopped;
  }
  /// The owner gives the start-up up: every state machine cleared, then, once NMT start was
  /// sent (some drives may already hold the arm), a quick stop -- never the power stage dropped
  /// under a carried load -- and before it a disable (nothing can be enabled yet).
  /// Once the bring-up began, every drive is then also sent NMT enter pre-operational, after the
  /// next sync() (so that drives already started take their quick stop first): none is left
  /// operational (sent_to_pre_operational()).
  void abandon_start(std::uint64_t now_ns) {
    pre_operational_pending_ = phase_ != GroupPhase::idle;
    for (std::size_t i = 0; i < count_; ++i) {
      Member& m = members_[i];
      m.machine.clear();
      if (nmt_started_)
        (void)m.machine.request_quick_stop(now_ns);
      else
        (void)m.machine.request_disable(now_ns);
    }
    phase_ = GroupPhase::stopped;
  }
  /// Every drive reached what was last requested of it (quick stop active, disabled) or failed.
  bool settled() const {
    for (std::size_t i = 0; i < count_; ++i) {
      const DriveMachineStatus s = members_[i].machine.status();
      if (!(s == DriveMachineStatus::reached || is_failure(s))) return false;
    }
    return true;
  }
  /// The bring-up's failure (error none if there was none): the first of failures().
  const BringUpFailure& failure() const { return failure_; }
  /// Every drive whose bring-up failed, in the order they failed.
  std::span<const BringUpFailure> failures() const { return {failures_.data(), failure_count_}; }
  /// NMT enter pre-operational went to every drive after the start-up was abandoned.
  bool sent_to_pre_operational() const { return sent_pre_operational_; }
  /// EMCYs received during the bring-up: the first startup_emcy_capacity, and how many in all.
  std::span<const StartupEmcy> startup_emcys() const {
    return {startup_emcys_.data(), startup_emcy_count_ < startup_emcy_capacity ? startup_emcy_count_ : startup_emcy_capacity};
  }
  std::size_t startup_emcy_count() const { return startup_emcy_count_; }

  // ------------------------------------------------------------------- cycle

  /// A fresh receive window: this period's feedback flags and the frames seen are cleared.
  void begin_period() {
    for (std::size_t i = 0; i < count_; ++i) {
      members_[i].feedback.new_cycle();
      members_[i].feedback_before = members_[i].feedback;
      members_[i].conflict = false;
      // The TPDOs taken last, kept to tell a late repeat of one (see on_frame).
      for (std::size_t k = 0; k < 2; ++k)
        if (members_[i].seen[seen_tpdo1 + k].valid) members_[i].earlier_tpdo[k] = members_[i].seen[seen_tpdo1 + k];
      for (SeenFrame& s : members_[i].seen) s.valid = false;
    }
  }

  /// One received frame of bus `bus` at now_ns. TPDO feedback, heartbeats, EMCY and SDO
  /// responses of the group's drives on their own bus are taken; a frame equal (COB-ID, FD
  /// flag, length, payload) to one already taken from the same node in this window is a
  /// duplicate. Every frame a drive sends comes at most once per SYNC period (TPDOs on SYNC,
  /// heartbeats, EMCYs and SDO responses far rarer), so such a frame is a repeat on the bus (the
  /// double receive of ISO 11898-1 10.7, a gateway repeating) or, after a late cycle, an
  /// identical sample of the next period: no fresh data either way, and dropping it keeps it from,
  /// for instance, answering an SDO request a second time. A well-formed TPDO that differs but
  /// answers no SYNC (every one of the last feedback_answer_window SYNCs already answered) is a
  /// conflict: not taken, counted, and reported to the supervisor for this period (report_to:
  /// feedback_conflict). So is a second, different position TPDO in one window farther from the
  /// first than the joint moves at GroupMember::max_speed_rad_s over feedback_answer_window
  /// SYNCs: a lost answer leaves a SYNC unanswered for that long, and a frame of another node
  /// beside the drive's own would otherwise pass as its late answer. A TPDO the bus delivers
  /// twice a period or more apart is neither: with no SYNC left, a copy of the TPDO taken in an
  /// earlier period is a duplicate, and a TPDO within the joint's reach after such a copy in its
  /// period is taken (the copy had taken the SYNC it answers).
  can::FrameUse on_frame(std::size_t bus, const can::Frame& f, std::uint64_t now_ns) {
    if (f.extended || f.rtr) return can::FrameUse::not_ours;
    const canopen::CobIdParts parts = canopen::classify_cob_id(f.id);
    const int i = parts.node <= 127 ? member_of_node_[parts.node] : -1;
    // NMT/SYNC from another master, a node that is not ours, or ours on the wrong bus.
    if (i < 0 || members_[static_cast<std::size_t>(i)].bus != bus) return can::FrameUse::not_ours;
    Member& m = members_[static_cast<std::size_t>(i)];
    int kind = -1;
    switch (parts.function) {
      case canopen::CobFunction::tpdo1:
        kind = seen_tpdo1;
        break;
      case canopen::CobFunction::tpdo2:
        kind = seen_tpdo2;
        break;
      case canopen::CobFunction::heartbeat:
        kind = seen_heartbeat;
        break;
      case canopen::CobFunction::emcy:
        kind = seen_emcy;
        break;
      case canopen::CobFunction::sdo_response:
        kind = seen_sdo;
        break;
      default:
        break;
    }
    if (kind < 0) return can::FrameUse::rejected;  // our node, but nothing a drive sends to us
    SeenFrame& seen = m.seen[static_cast<std::size_t>(kind)];
    if (same_frame(seen, f)) return can::FrameUse::duplicate;
    bool taken = false;
    switch (parts.function) {
      case canopen::CobFunction::tpdo1:
      case canopen::CobFunction::tpdo2: {
        // A drive sends each TPDO once per SYNC (transmission type 1): a well-formed one that
        // answers none of the recent SYNCs is another node's (see feedback_answer_window); it
        // is not taken, and the period's conflict is reported to the supervisor.
        JointFeedback decoded = m.feedback;
        if (decode_feedback(m.cfg, f, now_ns, decoded) != canopen::FrameStatus::ok) break;
        std::uint16_t& unanswered = m.unanswered[parts.function == canopen::CobFunction::tpdo1 ? 0 : 1];
        // A second, different position TPDO in this window must be a late answer of the same
        // joint (a SYNC still unanswered, the slack a lost answer leaves for up to
        // feedback_answer_window SYNCs): its position within max_answer_spread_rad of the one
        // taken. Farther, one of the two is another node's, whichever came first.
        const bool beside_taken = seen.valid && m.feedback.has_status_position && decoded.has_status_position;
        const bool out_of_reach = beside_taken && m.max_answer_spread_rad > 0 &&
                                  !(std::fabs(decoded.position_rad - m.feedback.position_rad) <= m.max_answer_spread_rad);
        // A frame the bus delivers twice, a period or more apart (a gateway repeating it late, a
        // repeat and a delay on one frame), comes again after the SYNC it answered was answered
        // by its first copy. With no SYNC left, a copy of the TPDO taken in an earlier period is
        // that repeat (no fresh data: a duplicate); and a TPDO within the joint's reach of a copy
        // taken first in this period is the answer that copy's SYNC was waiting for.
        const SeenFrame& earlier = m.earlier_tpdo[parts.function == canopen::CobFunction::tpdo1 ? 0 : 1];
        if (unanswered == 0 && !out_of_reach && same_frame(earlier, f)) return can::FrameUse::duplicate;
        const bool after_repeat = beside_taken && m.max_answer_spread_rad > 0 && earlier.valid &&
                                  same_frame(earlier, seen);
        if ((unanswered == 0 && !after_repeat) || out_of_reach) {
          // Which of the two is the drive's cannot be told: neither is used (the period's
          // feedback is as if none had come).
          m.conflict = true;
          m.feedback = m.feedback_before;
          return can::FrameUse::conflict;
        }
        // It answers the newest SYNC not answered yet: a drive answering on time leaves no older
        // one open, so a SYNC whose answer was lost stops counting once it leaves the window.
        unanswered = static_cast<std::uint16_t>(unanswered & (unanswered - 1u));
        m.feedback = decoded;
        m.has_feedback = true;
        taken = true;
        break;
      }
      case canopen::CobFunction::heartbeat:
        taken = on_heartbeat(m, f, now_ns);
        break;
      case canopen::CobFunction::emcy:
        taken = emcy_.on_frame(f, now_ns) == canopen::FrameStatus::ok;
        if (taken && (phase_ == GroupPhase::booting || phase_ == GroupPhase::configuring ||
                      phase_ == GroupPhase::enabling)) {
          // Before the drives are in service nothing else would show it: kept for the report.
          const canopen::EmcyRecord* e = emcy_.record(m.cfg.node_id);
          if (startup_emcy_count_ < startup_emcy_capacity && e != nullptr)
            startup_emcys_[startup_emcy_count_] = StartupEmcy{i,      m.joint, m.cfg.node_id, e->latest.error_code,
                                                              e->latest.error_register, phase_, now_ns};
          ++startup_emcy_count_;
        }
        break;
      case canopen::CobFunction::sdo_response:
        taken = sdo_.on_frame(f, now_ns) == canopen::FrameStatus::ok;
        break;
      default:
        break;
    }
    // Malformed, or an answer nobody asked for: never remembered as seen.
    if (!taken) return can::FrameUse::rejected;
    seen.valid = true;
    seen.fd = f.fd;
    seen.len = f.len <= can::fd_max_len ? f.len : can::fd_max_len;
    std::memcpy(seen.data.data(), f.data.data(), seen.len);
    return can::FrameUse::taken;
  }

  /// This period's feedback into `q`, `qd` (rad, rad/s, indexed by joint; a joint without fresh
  /// feedback keeps its value) and the statuswords into the state machines. With count_missing,
  /// a drive whose status/position TPDO did not arrive is counted on its bus (feedback_missing).
  void estimate(std::uint64_t now_ns, std::span<Scalar> q, std::span<Scalar> qd, bool count_missing) {
    for (std::size_t i = 0; i < count_; ++i) {
      Member& m = members_[i];
      const auto j = static_cast<std::size_t>(m.joint);
      if (m.feedback.has_status_position) {
        q[j] = m.feedback.position_rad;
        m.machine.on_statusword(m.feedback.statusword, now_ns);
      }
      if (m.feedback.has_velocity_torque) qd[j] = m.feedback.velocity_rad_s;
      if (count_missing && !m.feedback.has_status_position) ++buses_->traffic(m.bus).feedback_missing;
    }
  }

  /// What the supervisor checks of each drive: measured torque, the stamps of the latest
  /// feedback and heartbeat, enabled / fault from the statusword, an active EMCY. (Positions
  /// and velocities come from estimate().)
  template <int N>
  void report_to(supervisor::SupervisorInputs<N>& in) const {
    for (std::size_t i = 0; i < count_; ++i) {
      const Member& m = members_[i];
      const auto j = static_cast<std::size_t>(m.joint);
      in.torque[j] = m.feedback.torque_Nm;
      in.feedback_stamp_ns[j] = m.has_feedback ? m.feedback.received_ns : 0;
      in.heartbeat_stamp_ns[j] = m.heartbeat_ns;
      const DriveState s = m.machine.drive_state();
      in.drive_enabled[j] = m.has_feedback && s == DriveState::operation_enabled;
      in.drive_fault[j] = m.has_feedback && (s == DriveState::fault || s == DriveState::fault_reaction_active);
      const canopen::EmcyRecord* e = emcy_.record(m.cfg.node_id);
      in.emergency[j] = e != nullptr && e->active;
      in.feedback_conflict[j] = m.conflict;
    }
  }

  /// Send the queued set-up frames (NMT, SDO) in their order, then, once NMT start was sent, one
  /// RPDO per drive: its state machine's controlword and the CSP target `target[joint]` (rad).
  /// `sent[joint]` receives the target that went out. A target that cannot be scaled into counts
  /// (NaN, beyond the 32-bit range) is not sent: the drive gets a quick stop at the last target
  /// sent instead. Returns the number of such targets.
  std::uint32_t transmit(std::uint64_t now_ns, std::span<const Scalar> target, std::span<Scalar> sent) {
    std::uint32_t encode_errors = 0;
    send_queued();
    // Before NMT start the drives are pre-operational: they would ignore RPDOs.
    if (!nmt_started_) return 0;
    // The counter of the SYNC that applies these set-points (the next sync()): 0 without a counter.
    const std::uint8_t for_sync = sync_producer_.upcoming();
    for (std::size_t i = 0; i < count_; ++i) {
      Member& m = members_[i];
      const auto j = static_cast<std::size_t>(m.joint);
      const std::uint16_t cw = m.machine.controlword(now_ns);
      can::Frame f;
      if (encode_command(m.cfg, cw, target[j], for_sync, f) != ScaleStatus::ok) {
        ++encode_errors;
        if (encode_command(m.cfg, controlword::quick_stop, sent[j], for_sync, f) != ScaleStatus::ok) continue;
      } else {
        sent[j] = target[j];
      }
      buses_->send(m.bus, f);
    }
    return encode_errors;
  }

  /// Send the queued set-up frames (NMT, SDO) now, in their order (an owner that wants them out as
  /// soon as step_bring_up() made them; transmit() sends what is left).
  void send_queued() {
    for (std::size_t b = 0; b < MaxBuses; ++b) {
      for (std::size_t k = 0; k < tx_[b].count; ++k) buses_->send(b, tx_[b].frames[k]);
      tx_[b].count = 0;
    }
  }

  /// SYNC on every bus of the group (CiA 301 synchronous PDOs: the drives apply the RPDOs that
  /// arrived before it and sample the feedback the next receive window reads).
  /// A SYNC with a counter goes out only once the drives are configured for it (from the NMT
  /// start on): a drive whose 0x1019 is still 0 (not started, booting, being configured) takes a
  /// 1-byte SYNC for one of the wrong length (CiA 301, EMCY 0x8240). A SYNC without counter always.
  void sync() {
    const bool counted = sync_producer_.overflow() != 0;
    const bool configured = phase_ != GroupPhase::idle && phase_ != GroupPhase::booting &&
                            phase_ != GroupPhase::configuring;
    if (!counted || configured) {
      const can::Frame s = sync_producer_.next();
      for (std::size_t b = 0; b < MaxBuses; ++b)
        if (uses_bus_[b]) buses_->send(b, s);
      ++syncs_sent_;
      // Each SYNC is one more for each TPDO of each drive to answer; the oldest leaves the window.
      for (std::size_t i = 0; i < count_; ++i)
        for (std::uint16_t& u : members_[i].unanswered) u = static_cast<std::uint16_t>((u << 1) | 1u);
    }
    if (pre_operational_pending_) {  // after abandon_start: see there
      pre_operational_pending_ = false;
      for (std::size_t i = 0; i < count_; ++i)
        buses_->send(members_[i].bus,
                     canopen::encode_nmt(canopen::NmtCommand::enter_pre_operational, members_[i].cfg.node_id));
      sent_pre_operational_ = true;
    }
  }

  // -------------------------------------------------------------- inspection
  // A member index i must be below size() (LOOM_DEMAND: a larger one is a bug of the caller).

  /// SYNCs sent (each once on every bus of the group).
  std::uint64_t syncs_sent() const { return syncs_sent_; }

  GroupMember member(std::size_t i) const {
    LOOM_DEMAND(i < count_);
    return GroupMember{members_[i].cfg, members_[i].bus, members_[i].joint};
  }
  const DriveStateMachine& machine(std::size_t i) const {
    LOOM_DEMAND(i < count_);
    return members_[i].machine;
  }
  /// The member's SDO start-up accesses, identity checks then writes (progress: completed(),
  /// reconfigurations(); list()).
  const StartupSequence& startup_writes(std::size_t i) const {
    LOOM_DEMAND(i < count_);
    return members_[i].startup;
  }
  /// The member moving robot joint `joint`, -1 if none.
  int member_of_joint(int joint) const {
    for (std::size_t i = 0; i < count_; ++i)
      if (members_[i].joint == joint) return static_cast<int>(i);
    return -1;
  }
  const canopen::EmcyRecord* emcy(std::size_t i) const {
    LOOM_DEMAND(i < count_);
    return emcy_.record(members_[i].cfg.node_id);
  }
  /// NMT resets sent again after the boot-up timeout.
  std::uint32_t nmt_retries() const { return boot_.retries(); }
  /// SDO start-up requests sent again after their timeout.
  std::uint32_t sdo_retries() const { return sdo_.retries(); }
  /// Late SDO answers to a request already retried, rejected.
  std::uint32_t sdo_stale_responses() const { return sdo_.stale_responses(); }
  /// Re-configurations after a reboot, over every drive.
  std::uint32_t sdo_reconfigurations() const {
    std::uint32_t n = 0;
    for (std::size_t i = 0; i < count_; ++i) n += members_[i].startup.reconfigurations();
    return n;
  }

 private:
  /// The kinds of frame a drive sends, each remembered once per receive window to recognise a repeat.
  enum SeenKind : std::uint8_t { seen_tpdo1, seen_tpdo2, seen_heartbeat, seen_emcy, seen_sdo, seen_kinds };
  struct SeenFrame {
    bool valid = false;
    bool fd = false;
    std::uint8_t len = 0;
    std::array<std::uint8_t, can::fd_max_len> data{};
  };
  /// `f` is the frame `s` remembers (FD flag, length, payload).
  static bool same_frame(const SeenFrame& s, const can::Frame& f) {
    return s.valid && s.fd == f.fd && s.len == f.len &&
           std::memcmp(s.data.data(), f.data.data(), f.len <= can::fd_max_len ? f.len : can::fd_max_len) == 0;
  }
  static bool same_frame(const SeenFrame& a, const SeenFrame& b) {
    return a.valid && b.valid && a.fd == b.fd && a.len == b.len && std::memcmp(a.data.data(), b.data.data(), a.len) == 0;
  }
  struct Member {
    DriveConfig cfg{};
    std::uint8_t bus = 0;
    int joint = 0;
    JointFeedback feedback{};
    bool has_feedback = false;
    std::uint64_t heartbeat_ns = 0;
    canopen::NmtState nmt = canopen::NmtState::boot_up;
    DriveStateMachine machine{};
    StartupSequence startup{};
    bool reconfiguring = false;  ///< rebooted after the NMT start: its writes again, then its NMT start
    /// Per TPDO (1, 2): bit k set = the SYNC sent k SYNCs ago is not answered yet (bit 0 the
    /// latest; feedback_answer_window bits).
    std::array<std::uint16_t, 2> unanswered{};
    static_assert(feedback_answer_window == 16, "one bit of std::uint16_t per SYNC");
    bool conflict = false;  ///< a TPDO that answers no SYNC in this period
    /// How far a late answer's position may lie from the one taken beside it (0: unchecked).
    Scalar max_answer_spread_rad = 0;
    JointFeedback feedback_before{};  ///< as the period began (restored on a conflict)
    bool failure_recorded = false;
    std::array<SeenFrame, seen_kinds> seen{};
    /// TPDO1 and TPDO2 as last taken in an earlier period (valid once one was).
    std::array<SeenFrame, 2> earlier_tpdo{};
  };
  struct TxQueue {
    std::array<can::Frame, tx_queue_capacity> frames{};
    std::size_t count = 0;
  };

  bool on_heartbeat(Member& m, const can::Frame& f, std::uint64_t now_ns) {
    canopen::Heartbeat hb;
    if (canopen::decode_heartbeat(f, hb) != canopen::FrameStatus::ok) return false;
    m.heartbeat_ns = now_ns;
    m.nmt = hb.state;
    if (phase_ == GroupPhase::booting) {
      (void)boot_.on_heartbeat(hb);
    } else if (hb.state == canopen::NmtState::boot_up &&
               (phase_ == GroupPhase::configuring || phase_ == GroupPhase::enabling)) {
      // The drive went through Initialisation after its boot-up of the start-up: it rebooted (or
      // took a reset retry late) and its communication objects are back at their defaults,
      // whatever was written. Its configuration begins again from the first write, in or after
      // its list. While the drives enable (NMT start sent, not yet handed over) the drive is
      // pre-operational again and in switch on disabled: its state machine starts afresh (no
      // statusword from before the reboot counts), and step_bring_up() sends it its writes, then
      // its NMT start. (Once handed over, the owner's supervisor stops on it.)
      if (m.startup.on_boot_up(sdo_) && phase_ == GroupPhase::enabling) {  // (failed: step_bring_up says so)
        m.reconfiguring = true;
        m.machine = DriveStateMachine(m.cfg.timeouts);
        m.has_feedback = false;
      }
    }
    return true;
  }

  /// One step of member i's start-up accesses (the request to send queued); false if they failed
  /// (the failure is then in failures()).
  bool step_startup_writes(std::size_t i, std::uint64_t now_ns) {
    Member& m = members_[i];
    can::Frame out;
    if (m.startup.status() != canopen::SdoSequenceStatus::failed &&
        m.startup.step(sdo_, now_ns, out) == canopen::SdoSequenceStatus::send)
      queue(m.bus, out);
    if (m.startup.status() != canopen::SdoSequenceStatus::failed) return true;
    if (m.failure_recorded) return false;
    m.failure_recorded = true;
    const auto& list = m.startup.list();
    const bool known = m.startup.failed_write() < list.count;
    const canopen::SdoWrite w = known ? list.writes[m.startup.failed_write()] : canopen::SdoWrite{};
    const bool read = known && w.access == canopen::SdoAccess::verify;
    BringUpFailure f;
    f.error = m.startup.rebooted()    ? BringUpError::rebooted_while_configuring
              : m.startup.timed_out() ? BringUpError::sdo_write_unanswered
              : m.startup.mismatch()  ? (w.address == canopen::identity_object::device_type ? BringUpError::wrong_device_type
                                                                                           : BringUpError::wrong_identity)
              : read                  ? BringUpError::identity_unreadable
                                      : BringUpError::sdo_write_failed;
    f.attempts = m.startup.rebooted() ? static_cast<std::uint8_t>(1 + m.startup.reconfigurations())
                                      : m.startup.failed_attempts();
    f.member = static_cast<int>(i);
    if (known) {
      f.object = w.address;
      f.value = w.value;
      f.maps_object = !read && canopen::mapped_object_of(w.address, w.value, f.mapped_object);
    }
    if (m.startup.mismatch()) f.read_value = m.startup.read_value();
    f.abort_code = m.startup.abort_code();
    record(f);
    return false;
  }

  /// Fill in the member's joint, node and bus, and keep the failure (failures()).
  void record(BringUpFailure& f) {
    if (f.member >= 0 && static_cast<std::size_t>(f.member) < count_) {
      const Member& m = members_[static_cast<std::size_t>(f.member)];
      f.joint = m.joint;
      f.node = m.cfg.node_id;
      f.bus = m.bus;
    }
    if (failure_count_ < Capacity) failures_[failure_count_++] = f;
  }

  /// The bring-up failed with `f` (recorded in failures() unless it is already there).
  BringUpStatus fail(BringUpFailure f) {
    if (failure_count_ == 0 || !(failures_[0].member == f.member && failures_[0].error == f.error)) record(f);
    failure_ = failures_[0];
    phase_ = GroupPhase::stopped;  // no more bring-up: the owner abandons the start (abandon_start)
    return BringUpStatus::failed;
  }

  void queue(std::size_t bus, const can::Frame& f) {
    TxQueue& q = tx_[bus];
    if (q.count == q.frames.size()) {
      buses_->count_send_failure(bus);  // more than a period's worth of set-up frames: refused, counted
      return;
    }
    q.frames[q.count++] = f;
  }
  void queue_all(const can::Frame& f) {
    for (std::size_t b = 0; b < MaxBuses; ++b)
      if (uses_bus_[b]) queue(b, f);
  }

  Buses* buses_ = nullptr;
  DriveGroupOptions options_{};
  std::array<Member, Capacity> members_{};
  std::size_t count_ = 0;
  std::array<std::int8_t, 128> member_of_node_{};  ///< -1: not ours
  std::array<bool, MaxBuses> uses_bus_{};
  std::array<TxQueue, MaxBuses> tx_{};
  canopen::BootUpSequence<Capacity> boot_{};
  canopen::SdoClient<Capacity> sdo_{};
  canopen::EmcyConsumer<Capacity> emcy_{};
  canopen::SyncProducer sync_producer_{};
  GroupPhase phase_ = GroupPhase::idle;
  bool nmt_started_ = false;
  BringUpFailure failure_{};
  std::array<BringUpFailure, Capacity> failures_{};
  std::size_t failure_count_ = 0;
  bool pre_operational_pending_ = false, sent_pre_operational_ = false;
  std::uint64_t syncs_sent_ = 0;
  std::array<StartupEmcy, startup_emcy_capacity> startup_emcys_{};
  std::size_t startup_emcy_count_ = 0;
};

}  // namespace loom::cia402
