#pragma once
// A group of MIT-mode actuators (mit.hpp: Ben Katz's motor controller firmware,
// CubeMars AK series) as one master sees them -- the counterpart of
// cia402::DriveGroup, with the same shape so that a controller drives both:
//
//   bring-up  "enter motor mode" to each actuator, sent again after reply_timeout_ns
//             to one whose reply has not come, up to max_retries times. The
//             firmware answers every frame addressed to it at once, with its
//             state (position, velocity, torque), so the reply proves it is there
//             and in motor mode, and gives the position to hold.
//   cyclic    one command per actuator per period from its first reply on:
//             (p_des, v_des, kp, kd, tau_ff) -> the actuator's impedance law
//             tau = kp (p_des - q) + kd (v_des - qd) + tau_ff; its reply is the
//             feedback of the next period. Entering motor mode zeroes the
//             commands (the joint is limp), so the first command follows the
//             reply at once.
//   receive   a reply on the actuator's reply ID whose byte 0 is its motor ID; a
//             frame equal to one already taken from the same actuator in this
//             period is a duplicate (one command, one reply per period), and a
//             different one that answers none of the recent frames sent to it a
//             conflict (another node on its identifier): neither is used, and the
//             conflict is reported to the supervisor. So is a second reply in one
//             period whose position lies farther from the first than the joint
//             moves at its velocity limit over the answer window: no late reply
//             lies there (a lost reply leaves a frame unanswered for that long).
//   stop      request_stop(): from then on each actuator holds the last position
//             sent, at zero velocity, with its stiffness and feed-forward. The
//             protocol has no quick stop and no brake: when the master stops
//             sending, the firmware's command watchdog (25 ms) leaves the joint
//             without torque -- an arm on such actuators needs brakes.
// The protocol carries no fault: a joint that drops out of motor mode answers with
// zero torque and stops following; the supervisor's tracking-error and stale-
// feedback checks see it.
//
// Per period, in the order of cia402::DriveGroup: begin_period, on_frame (via
// can::BusSet::receive), estimate, report_to, step_bring_up, transmit.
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
#include "loom/platform/mit/mit.hpp"
#include "loom/platform/supervisor/supervisor.hpp"

namespace loom::mit {

/// One actuator of a group.
struct ActuatorMember {
  std::uint8_t motor_id = 1;       ///< CAN ID of its commands (1..127 here)
  std::uint32_t reply_can_id = 0;  ///< CAN ID its replies come on (the master's, CAN_MASTER: 0 by default)
  Model model = Model::ak80_9;     ///< value ranges of the wire format
  std::uint8_t bus = 0;            ///< index into the group's BusSet
  int joint = 0;                   ///< the robot joint it moves
  Scalar kp_Nm_per_rad = 0;        ///< stiffness of the impedance law (within the model's kp range)
  Scalar kd_Nms_per_rad = 0;       ///< damping (within the model's kd range)
  /// The joint's velocity limit (rad/s; 0: not given), which bounds how far a late reply's
  /// position can lie from the actuator's current one (see ActuatorGroup::on_frame).
  Scalar max_speed_rad_s = 0;
};

struct ActuatorGroupOptions {
  /// An actuator answers every frame at once (the firmware's CAN receive interrupt); a reply to
  /// "enter motor mode" not here within this time is taken as lost ...
  std::uint64_t reply_timeout_ns = 20'000'000;
  /// ... and the frame sent again, up to this many times, before the bring-up fails.
  std::uint8_t max_retries = 5;
  /// Enabled once each actuator answered this many commands in a row (a missed reply starts
  /// the count again): the exchange is steady before a supervisor is asked to judge it, also
  /// while a freshly started process still runs its first periods late.
  std::uint16_t settle_replies = 10;
  /// The control period (ns; 0: not given): one command per actuator per period, so the frames
  /// a late reply may answer were sent within the last reply_answer_window periods.
  std::uint64_t period_ns = 0;
};

enum class ActuatorPhase : std::uint8_t {
  idle,        ///< not started
  entering,    ///< "enter motor mode" sent, replies outstanding
  in_service,  ///< every actuator in motor mode (hand_over())
  stopped,     ///< holding the last position (request_stop), or the start-up abandoned
};
constexpr const char* to_string(ActuatorPhase p) {
  switch (p) {
    case ActuatorPhase::idle:
      return "idle";
    case ActuatorPhase::entering:
      return "entering motor mode";
    case ActuatorPhase::in_service:
      return "in service";
    case ActuatorPhase::stopped:
      return "stopped";
  }
  return "unknown";
}

enum class [[nodiscard]] ActuatorError : std::uint8_t {
  none,
  no_reply,  ///< no reply to "enter motor mode" after 1 + max_retries frames (attempts)
};

struct ActuatorFailure {
  ActuatorError error = ActuatorError::none;
  int member = -1;  ///< 0-based, in the order of add()
  int joint = -1;
  std::uint8_t motor_id = 0;
  std::uint8_t bus = 0;
  std::uint8_t attempts = 0;  ///< frames sent
};

enum class [[nodiscard]] EnableStatus : std::uint8_t {
  idle,         ///< not started (or stopped)
  in_progress,  ///< replies outstanding
  enabled,      ///< every actuator answered: in motor mode
  failed,       ///< see failure()
};

template <std::size_t Capacity, std::size_t MaxBuses>
class ActuatorGroup {
 public:
  using Buses = can::BusSet<MaxBuses>;
  /// The frames sent to an actuator a reply may answer: the latest and the 15 before it (as
  /// cia402::DriveGroup::feedback_answer_window). The firmware answers each frame once, so each
  /// reply taken answers one of these not answered yet (the newest first); a reply may come late
  /// (the frame or the reply delayed on the bus), up to 15 frames. A well-formed reply with none
  /// left is a conflict: the actuator cannot have sent it. Sized by the bit mask that tracks the
  /// frames (Member::unanswered).
  static constexpr std::size_t reply_answer_window = 16;

  ActuatorGroup() = default;
  ActuatorGroup(const ActuatorGroup&) = delete;
  ActuatorGroup& operator=(const ActuatorGroup&) = delete;

  /// Share `buses` (it must outlive the group) and set the options; before start().
  void attach(Buses& buses, const ActuatorGroupOptions& options = {}) {
    buses_ = &buses;
    options_ = options;
  }

  /// Add an actuator (after attach(): the reply bound below uses its period); false if the
  /// group is full or started, the motor ID is not 1..127 or already in the group on that bus,
  /// the bus is not one of the attached set, or the velocity limit is negative or not finite.
  [[nodiscard]] bool add(const ActuatorMember& m) {
    if (count_ == Capacity || phase_ != ActuatorPhase::idle || buses_ == nullptr) return false;
    if (m.motor_id < 1 || m.motor_id > 127 || m.bus >= buses_->count() || m.bus >= MaxBuses) return false;
    if (!(m.max_speed_rad_s >= 0) || !std::isfinite(m.max_speed_rad_s)) return false;
    for (std::size_t i = 0; i < count_; ++i)
      if (members_[i].cfg.bus == m.bus && members_[i].cfg.motor_id == m.motor_id) return false;
    members_[count_] = Member{};
    members_[count_].cfg = m;
    // A late reply answers a frame sent at most reply_answer_window - 1 periods before the
    // latest: the joint moved at most this far between the two samples (one period of margin).
    members_[count_].max_reply_spread_rad =
        m.max_speed_rad_s > 0 && options_.period_ns > 0
            ? m.max_speed_rad_s * Scalar(reply_answer_window) * Scalar(options_.period_ns) * Scalar(1e-9)
            : Scalar(0);
    ++count_;
    return true;
  }

  std::size_t size() const { return count_; }
  ActuatorPhase phase() const { return phase_; }

  // ---------------------------------------------------------------- bring-up

  /// Begin the bring-up: "enter motor mode" goes out with the next step_bring_up().
  void start() { phase_ = count_ > 0 ? ActuatorPhase::entering : ActuatorPhase::in_service; }

  /// Advance the bring-up (call in compute): the frames it needs are queued for transmit().
  /// Enabled once every actuator answered "enter motor mode" and then settle_replies commands in
  /// a row (it holds under the master's command, and its position has been measured).
  EnableStatus step_bring_up(std::uint64_t now_ns) {
    switch (phase_) {
      case ActuatorPhase::idle:
        return EnableStatus::idle;
      case ActuatorPhase::stopped:
        return failure_.error != ActuatorError::none ? EnableStatus::failed : EnableStatus::idle;
      case ActuatorPhase::in_service:
        return EnableStatus::enabled;
      case ActuatorPhase::entering:
        break;
    }
    bool all = true;
    for (std::size_t i = 0; i < count_; ++i) {
      Member& m = members_[i];
      if (m.in_motor_mode) {
        all = all && m.answered_command;
        if (!m.answered_command && !m.replied && m.commands > 0) m.replies_in_a_row = 0;  // the count starts again
        continue;
      }
      all = false;
      const bool due = m.enter_attempts == 0 || (now_ns > m.enter_sent_ns && now_ns - m.enter_sent_ns > options_.reply_timeout_ns);
      if (!due) continue;
      if (m.enter_attempts > options_.max_retries) {
        failure_ = ActuatorFailure{ActuatorError::no_reply, static_cast<int>(i), m.cfg.joint, m.cfg.motor_id, m.cfg.bus,
                                   m.enter_attempts};
        phase_ = ActuatorPhase::stopped;
        return EnableStatus::failed;
      }
      if (m.enter_attempts > 0) ++retries_;
      ++m.enter_attempts;
      m.enter_sent_ns = now_ns;
      m.enter_due = true;
    }
    return all ? EnableStatus::enabled : EnableStatus::in_progress;
  }

  /// The owner took the actuators into service (its supervisor was asked).
  void hand_over() {
    if (phase_ == ActuatorPhase::entering) phase_ = ActuatorPhase::in_service;
  }
  /// Hold: every actuator in motor mode is commanded to the last position sent to it, at zero
  /// velocity, from now on (the group's stop; it has no other).
  void request_stop() {
    for (std::size_t i = 0; i < count_; ++i) {
      members_[i].holding = members_[i].commanded;
      members_[i].enter_due = false;
    }
    phase_ = ActuatorPhase::stopped;
  }
  /// The owner gives the start-up up: the actuators already in motor mode hold where they are.
  void abandon_start() { request_stop(); }
  /// The stop took effect (holding needs no acknowledgement).
  bool settled() const { return true; }
  const ActuatorFailure& failure() const { return failure_; }
  /// "Enter motor mode" frames sent again after the reply timeout.
  std::uint32_t retries() const { return retries_; }

  // ------------------------------------------------------------------- cycle

  /// A fresh receive window.
  void begin_period() {
    for (std::size_t i = 0; i < count_; ++i) {
      members_[i].replied = false;
      members_[i].seen_valid = false;
      members_[i].conflict = false;
      members_[i].before = members_[i].sample;
    }
  }

  /// One received frame: a reply of one of the group's actuators on its bus is taken (a
  /// repeat of the one taken in this period is a duplicate, a malformed one rejected, one that
  /// answers no frame sent a conflict: see reply_answer_window); anything else is not ours.
  /// A second, different reply in one period farther from the first than the joint moves at
  /// ActuatorMember::max_speed_rad_s over reply_answer_window periods is a conflict too: a lost
  /// reply leaves a frame unanswered for up to reply_answer_window frames, and another node's
  /// reply beside the actuator's own would otherwise pass as its late reply. Once a period has
  /// a conflict, no further reply of the actuator in it is used.
  can::FrameUse on_frame(std::size_t bus, const can::Frame& f, std::uint64_t now_ns) {
    if (f.extended || f.rtr || f.fd || f.len < reply_min_length) return can::FrameUse::not_ours;
    for (std::size_t i = 0; i < count_; ++i) {
      Member& m = members_[i];
      if (m.cfg.bus != bus || f.id != m.cfg.reply_can_id || f.data[0] != m.cfg.motor_id) continue;
      if (m.seen_valid && m.seen_len == f.len && std::memcmp(m.seen.data(), f.data.data(), f.len) == 0)
        return can::FrameUse::duplicate;
      Reply r;
      if (decode_reply(f, m.cfg.reply_can_id, m.cfg.motor_id, ranges(m.cfg.model), r) != FrameStatus::ok)
        return can::FrameUse::rejected;
      // The firmware answers each frame it is sent once: a reply that answers none of the
      // recent frames (reply_answer_window) is another node's. A second reply in this period is
      // a late one of the same joint only within max_reply_spread_rad of the one taken (checked
      // once the window holds frames of consecutive periods alone, see steady_frames). Which of
      // the two is the actuator's cannot be told: neither is used (the period's reply is as if
      // none had come), and the conflict is reported.
      const bool out_of_reach =
          m.replied && m.max_reply_spread_rad > 0 && m.steady_frames >= reply_answer_window &&
          !(std::fabs(r.position_rad - m.sample.position_rad) <= m.max_reply_spread_rad);
      if (m.conflict || m.unanswered == 0 || out_of_reach) {
        m.conflict = true;
        m.sample = m.before;
        m.replied = false;
        return can::FrameUse::conflict;
      }
      // It answers the newest frame not answered yet (a lost reply's frame leaves the window).
      m.unanswered = static_cast<std::uint16_t>(m.unanswered & (m.unanswered - 1u));
      m.sample = Sample{r.position_rad, r.velocity_rad_s, r.torque_Nm, now_ns, true};
      m.replied = true;
      if (phase_ == ActuatorPhase::entering && m.enter_attempts > 0) {
        if (m.in_motor_mode && m.commands > 0 && ++m.replies_in_a_row >= options_.settle_replies)
          m.answered_command = true;
        m.in_motor_mode = true;
      }
      m.seen_valid = true;
      m.seen_len = f.len;
      std::memcpy(m.seen.data(), f.data.data(), f.len);
      return can::FrameUse::taken;
    }
    return can::FrameUse::not_ours;
  }

  /// This period's replies into `q`, `qd` at each actuator's joint (a joint without a reply
  /// keeps its value); with count_missing a missing reply is counted on its bus.
  void estimate(std::span<Scalar> q, std::span<Scalar> qd, bool count_missing) {
    for (std::size_t i = 0; i < count_; ++i) {
      const Member& m = members_[i];
      const auto j = static_cast<std::size_t>(m.cfg.joint);
      if (m.replied) {
        q[j] = m.sample.position_rad;
        qd[j] = m.sample.velocity_rad_s;
      } else if (count_missing) {
        ++buses_->traffic(m.cfg.bus).feedback_missing;
      }
    }
  }

  /// What the supervisor checks of each actuator: its torque, the time of its latest reply
  /// (also its heartbeat: the protocol has none, a reply is the sign of life), enabled = in
  /// motor mode. No fault or EMCY exists in the protocol.
  template <int N>
  void report_to(supervisor::SupervisorInputs<N>& in) const {
    for (std::size_t i = 0; i < count_; ++i) {
      const Member& m = members_[i];
      const auto j = static_cast<std::size_t>(m.cfg.joint);
      in.torque[j] = m.sample.torque_Nm;
      in.feedback_stamp_ns[j] = m.sample.has_reply ? m.sample.reply_ns : 0;
      in.heartbeat_stamp_ns[j] = m.sample.has_reply ? m.sample.reply_ns : 0;
      in.drive_enabled[j] = m.answered_command && m.sample.has_reply;
      in.drive_fault[j] = false;
      in.emergency[j] = false;
      in.feedback_conflict[j] = m.conflict;
    }
  }

  /// The queued "enter motor mode" frames, then one command per actuator in motor mode:
  /// position `target[joint]` (rad), velocity `velocity[joint]` (rad/s), its gains and the
  /// feed-forward `torque_ff[joint]` (Nm) -- or, after request_stop(), its hold. `sent[joint]`
  /// receives the position that went out. A command with a NaN/Inf value is not sent (the
  /// actuator keeps its last one until its watchdog); one beyond the model's ranges goes out
  /// clamped. Returns the number of either.
  std::uint32_t transmit(std::span<const Scalar> target, std::span<const Scalar> velocity,
                         std::span<const Scalar> torque_ff, std::span<Scalar> sent) {
    std::uint32_t errors = 0;
    for (std::size_t i = 0; i < count_; ++i) {
      Member& m = members_[i];
      if (m.enter_due) {
        buses_->send(m.cfg.bus, encode_special(m.cfg.motor_id, SpecialCommand::enter_motor_mode));
        m.enter_due = false;
        m.unanswered = static_cast<std::uint16_t>((m.unanswered << 1) | 1u);
        note_frame_sent(m, true);
        continue;
      }
      if (!m.in_motor_mode) {
        note_frame_sent(m, false);
        continue;
      }
      const auto j = static_cast<std::size_t>(m.cfg.joint);
      Command c;
      c.position_rad = phase_ == ActuatorPhase::stopped ? m.holding : target[j];
      c.velocity_rad_s = phase_ == ActuatorPhase::stopped ? Scalar(0) : velocity[j];
      c.kp = m.cfg.kp_Nm_per_rad;
      c.kd = m.cfg.kd_Nms_per_rad;
      c.torque_Nm = torque_ff[j];
      can::Frame f;
      const EncodeStatus s = encode_command(m.cfg.motor_id, ranges(m.cfg.model), c, f);
      if (s != EncodeStatus::ok) ++errors;
      if (s == EncodeStatus::non_finite) {
        note_frame_sent(m, false);
        continue;
      }
      m.commanded = c.position_rad;
      ++m.commands;
      sent[j] = c.position_rad;
      buses_->send(m.cfg.bus, f);
      m.unanswered = static_cast<std::uint16_t>((m.unanswered << 1) | 1u);
      note_frame_sent(m, true);
    }
    return errors;
  }

  // -------------------------------------------------------------- inspection

  /// A member index i must be below size() (LOOM_DEMAND: a larger one is a bug of the caller).
  ActuatorMember member(std::size_t i) const {
    LOOM_DEMAND(i < count_);
    return members_[i].cfg;
  }
  bool in_motor_mode(std::size_t i) const {
    LOOM_DEMAND(i < count_);
    return members_[i].in_motor_mode;
  }
  /// The member moving robot joint `joint`, -1 if none.
  int member_of_joint(int joint) const {
    for (std::size_t i = 0; i < count_; ++i)
      if (members_[i].cfg.joint == joint) return static_cast<int>(i);
    return -1;
  }

 private:
  /// What a reply said, and when.
  struct Sample {
    Scalar position_rad = 0, velocity_rad_s = 0, torque_Nm = 0;
    std::uint64_t reply_ns = 0;
    bool has_reply = false;  ///< some reply was ever taken
  };
  struct Member {
    ActuatorMember cfg{};
    std::uint8_t enter_attempts = 0;
    std::uint64_t enter_sent_ns = 0;
    bool enter_due = false;      ///< an "enter motor mode" to send in this period's transmit
    bool in_motor_mode = false;  ///< answered "enter motor mode"
    bool answered_command = false;  ///< answered settle_replies commands in a row: holding under command
    std::uint16_t replies_in_a_row = 0;
    std::uint32_t commands = 0;
    bool replied = false;        ///< a reply in this period
    Sample sample{};             ///< the latest reply taken
    Sample before{};             ///< as the period began (restored on a conflict)
    Scalar commanded = 0;  ///< the last position sent
    Scalar holding = 0;    ///< the position held after request_stop()
    bool seen_valid = false;
    std::uint8_t seen_len = 0;
    std::array<std::uint8_t, can::classic_max_len> seen{};
    /// Bit k set = the frame sent k frames ago is not answered yet (bit 0 the latest;
    /// reply_answer_window bits).
    std::uint16_t unanswered = 0;
    static_assert(reply_answer_window == 16, "one bit of std::uint16_t per frame");
    bool conflict = false;  ///< a reply that answers no frame in this period
    /// How far a late reply's position may lie from the one taken beside it (0: unchecked).
    Scalar max_reply_spread_rad = 0;
    /// Periods in a row, up to reply_answer_window, each with a frame sent to the actuator: at
    /// reply_answer_window, every frame a reply may answer was sent within that many periods
    /// (the "enter motor mode" retries are reply_timeout_ns apart, a non-finite command sends
    /// nothing), so max_reply_spread_rad bounds a late reply.
    std::uint8_t steady_frames = 0;
    static_assert(reply_answer_window <= 255, "steady_frames counts up to the window");
  };

  /// transmit(): this period sent the actuator a frame (`sent`) or none.
  static void note_frame_sent(Member& m, bool sent) {
    m.steady_frames = !sent                                   ? std::uint8_t{0}
                      : m.steady_frames < reply_answer_window ? static_cast<std::uint8_t>(m.steady_frames + 1)
                                                              : m.steady_frames;
  }

  Buses* buses_ = nullptr;
  ActuatorGroupOptions options_{};
  std::array<Member, Capacity> members_{};
  std::size_t count_ = 0;
  ActuatorPhase phase_ = ActuatorPhase::idle;
  ActuatorFailure failure_{};
  std::uint32_t retries_ = 0;
};

}  // namespace loom::mit
