#pragma once
// The Panda cubby controller: brings seven CiA 402 drives up over the bus plan
// (NMT, SDO start-up writes, CiA 402 enable), then runs the cubby fabric as a
// trajectory generator (robots/panda motion_generator.hpp) through a sequence of
// targets, every command checked by the supervisor, and stops the drives safely
// at the end, on request or on a fault.
//
// It composes reusable parts, each usable alone in another firmware:
//   can::BusSet               the buses, their traffic counters, the receive drain
//   cia402::DriveGroup        bring-up, cyclic exchange, duplicate filtering
//   mit::ActuatorGroup        the same for MIT-mode actuators (the joints the plan gives them)
//   supervisor::Supervisor    the safety checks and the safe stop
//   panda::CubbyMotionGenerator  the fabric as trajectory generator
//   TargetSequencer           the tour of targets (target_sequencer.hpp)
//   supervisor::TrajectoryMeter  limit ratios of what was transmitted
//
// It owns nothing OS-specific: buses come in as can::Bus*, time as now_ns, so
// the same object runs on SocketCAN at 1 kHz (loom-panda) and in lockstep on
// the in-process virtual bus (lockstep.hpp, tests, loom-paper). Non-blocking
// and allocation-free from construction on; fixed capacities everywhere.
//
// Per period either cycle(now_ns), or the phases one by one in the
// executive's order (platform/exec): receive, transmit, sync, estimate,
// supervise_pre, compute, supervise_post. The period reads what arrived during
// the sleep (the answers to the previous SYNC), then sends its output -- the
// set-points the previous period computed (RPDOs, MIT commands) and the SYNC
// that latches them (CiA 402 CSP) -- before any computation, so the SYNC leaves
// at the same point of every period whatever the compute time; then the
// feedback is decoded and the next set-points computed, to go out at the next
// period's start. A set-point so reaches the drives one period after the
// feedback it was computed from was read. The bring-up's NMT and SDO frames,
// which no SYNC latches, go out as compute makes them.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "loom/platform/can/bus.hpp"
#include "loom/platform/can/bus_set.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sdo_sequence.hpp"
#include "loom/platform/cia402/drive_group.hpp"
#include "loom/platform/cia402/drive_state_machine.hpp"
#include "loom/platform/cia402/startup.hpp"
#include "loom/platform/controller/panda_bus_plan.hpp"
#include "loom/platform/controller/target_sequencer.hpp"
#include "loom/platform/mit/actuator_group.hpp"
#include "loom/platform/supervisor/supervisor.hpp"
#include "loom/platform/supervisor/trajectory_meter.hpp"
#include "loom/robots/panda/gravity.hpp"
#include "loom/robots/panda/motion_generator.hpp"

namespace loom::controller {

inline constexpr int joint_count = panda::dof;
inline constexpr std::size_t max_buses = controller::panda_max_buses;
inline constexpr std::size_t max_targets = 64;
inline constexpr std::size_t target_name_capacity = 40;
inline constexpr std::size_t event_capacity = 64;
/// The highest end-effector execution speed (CubbyFabricParams::desired_speed_m_s)
/// the controller runs: the paper's fastest is 2.0 m/s (Table config_path_diff),
/// and the motion generator's time scaling is tested to 2.5 m/s without contact
/// (tests/platform/controller/sim_speeds_test.cpp). Beyond it the fabric's
/// paths are played slower than asked anyway (at 5 m/s the fault campaign's tour
/// missed its target in 8 s); start() refuses such a model with
/// StartupError::invalid_execution_speed before anything is sent.
inline constexpr double max_execution_speed_m_s = 2.5;

using BusConfig = controller::PandaBusConfig;

/// One goal of the tour: a point for the end effector and its cubby (-1: free space).
struct Target {
  panda::CubbyGoal goal{};
  std::array<char, target_name_capacity> name{};  ///< "front-mid-left" or "x,y,z"
};

/// A cubby target by name (its CubbyScene target point); false if there is no such cubby.
bool make_cubby_target(const panda::CubbyScene& scene, const char* name, Target& out);
/// A free-space target at `x` (world frame, m: turned into the robot's frame with the scene's
/// base pose), named by its world coordinates.
Target make_point_target(const panda::CubbyScene& scene, const Vec<3>& x);

struct ControllerOptions {
  std::uint64_t period_ns = 1'000'000;  ///< control period (1 kHz)
  /// MIT-mode joints (the bus plan's Protocol::mit): the impedance law's stiffness and damping per
  /// joint, within the AK series' ranges (kp 0..500 Nm/rad, kd 0..5 Nm s/rad; platform/mit), stiff
  /// on the arm and softer on the wrist; the feed-forward is the arm's gravity torque at the target
  /// (robots/panda gravity.hpp).
  std::array<Scalar, joint_count> mit_kp_Nm_per_rad{400, 400, 400, 400, 60, 60, 30};
  std::array<Scalar, joint_count> mit_kd_Nms_per_rad{5, 5, 5, 5, 1, 1, Scalar(0.5)};
  /// An MIT actuator's reply to "enter motor mode" not here within this time is taken as lost
  /// (the firmware answers at once) and the frame sent again, up to mit_max_retries times.
  std::uint64_t mit_reply_timeout_ns = 20'000'000;
  std::uint8_t mit_max_retries = 5;
  /// A target is reached when the end effector is this close (paper: success within 1 cm) ...
  Scalar reached_distance_m = Scalar(0.01);
  /// ... and moves slower than this.
  Scalar reached_speed_m_s = Scalar(0.02);
  /// Time to stay at a reached target before the next goal is set.
  std::uint64_t dwell_ns = 200'000'000;
  /// A target not reached within this time is given up (counted as missed) and the tour goes on.
  std::uint64_t target_time_limit_ns = 20'000'000'000ull;
  /// Fraction of the Panda's velocity/acceleration/jerk limits the motion generator uses;
  /// the supervisor enforces the full limits, so this is the margin between them.
  Scalar motion_limit_fraction = Scalar(panda::default_motion_limit_fraction);
  /// Each drive must send its boot-up message within this time after the NMT reset communication
  /// (the reasoning behind 300 ms is at canopen::boot_up_timeout_ns) ...
  std::uint64_t boot_timeout_ns = canopen::boot_up_timeout_ns;
  /// ... else the reset is sent to it again, addressed to it, up to this many times
  /// (canopen::nmt_reset_max_retries: 5), before the start-up fails with StartupError::no_boot_up.
  std::uint8_t nmt_max_retries = canopen::nmt_reset_max_retries;
  /// Each attempt of an SDO start-up write must be confirmed within this time (the reasoning
  /// behind 100 ms is at canopen::sdo_write_timeout_ns) ...
  std::uint64_t sdo_timeout_ns = canopen::sdo_write_timeout_ns;
  /// ... else it is sent again, up to this many times (canopen::sdo_max_retries: 5), before the
  /// start-up fails with StartupError::sdo_write_unanswered.
  std::uint8_t sdo_max_retries = canopen::sdo_max_retries;
  /// A drive that sends a boot-up message while it is being configured, or enabled before the
  /// supervisor is asked, lost its configuration: its start-up writes are begun again from the first
  /// (then, if it had been started, its own NMT start and enable), up to this many times
  /// per drive (canopen::sdo_max_reconfigurations: 3, the reasoning is there), before the start-up
  /// fails with StartupError::rebooted_while_configuring.
  std::uint8_t sdo_max_reconfigurations = canopen::sdo_max_reconfigurations;
  /// Stop the drives once the last target is done (false: hold at the last target until a stop request).
  bool stop_after_last_target = true;
  supervisor::SupervisorConfig supervisor{};
  ControllerOptions() {
    supervisor.enable_timeout_ns = 2'000'000'000;  // the drives are enabled before the supervisor is asked
    // Frozen or jumping position values: 0.05 rad beyond the feedback's age at
    // full speed, over 20x the largest gap between a command and the measured
    // position on the fault campaign's reference run against the simulated arm
    // (loom-faults --case bus-clean --json: tracking_gap_rad).
    supervisor.max_tracking_error_rad = Scalar(0.05);
  }
};

/// Where the controller is.
enum class Phase : std::uint8_t {
  idle,            ///< constructed, not started
  booting,         ///< NMT reset communication sent (again on a timeout), waiting for each boot-up
  configuring,     ///< SDO start-up writes (PDO mappings, mode, interpolation period, heartbeat)
  enabling,        ///< NMT start sent, CiA 402 state machines enabling the drives
  running,         ///< the fabric drives the arm through the targets
  stopping,        ///< the supervisor's safe stop (deceleration within the limits)
  quick_stopping,  ///< the drives' CiA 402 quick stop
  finished,        ///< done: see the report
};
const char* to_string(Phase p);

enum class [[nodiscard]] Outcome : std::uint8_t {
  none,                ///< still running
  completed,           ///< every target attempted, drives stopped
  stopped_on_request,  ///< request_stop() (SIGINT/SIGTERM in loom-panda)
  startup_failed,      ///< a drive did not come up: see ControllerReport::startup
  supervisor_fault,    ///< the supervisor stopped the arm: see supervisor_reason
};
const char* to_string(Outcome o);

enum class StartupError : std::uint8_t {
  none,
  /// no boot-up message from the drive after any of its 1 + nmt_max_retries NMT resets (the drive or
  /// the bus is gone: one lost reset or boot-up is retried)
  no_boot_up,
  sdo_write_failed,  ///< a start-up write was aborted by the drive (its abort code in the failure)
  /// a start-up write got no answer to any of its 1 + sdo_max_retries requests (the drive or the bus
  /// is gone: one lost frame is retried)
  sdo_write_unanswered,
  /// the drive sent a boot-up message during its SDO configuration or its enable 1 +
  /// sdo_max_reconfigurations times (it keeps rebooting: a reset loop, its power)
  rebooted_while_configuring,
  enable_failed,       ///< the CiA 402 state machine failed (no TPDO, fault, timeout)
  supervisor_refused,  ///< the supervisor refused to enable (its reason is in the report)
  /// the model's execution speed is not in (0, max_execution_speed_m_s] (or not a number): nothing
  /// is sent
  invalid_execution_speed,
  /// the device type 0x1000 read is not the expected one (DriveConfig::identity): `value`, `read_value`
  wrong_device_type,
  /// an identity field 0x1018:01..04 read is not the expected one: `object`, `value`, `read_value`
  wrong_identity,
  /// the drive aborted the read of 0x1000 or 0x1018 (a device without them is no CiA 301 device)
  identity_unreadable,
  /// the drive's identity checks and start-up writes do not fit cia402::startup_write_capacity
  invalid_configuration,
  /// an MIT-mode actuator did not answer "enter motor mode" after 1 + mit_max_retries frames
  /// (`attempts`): it is not on the bus, or not powered
  actuator_no_reply,
};
const char* to_string(StartupError e);

struct StartupFailure {
  StartupError error = StartupError::none;
  int joint = -1;  ///< 0-based
  std::uint8_t node = 0;
  std::uint8_t bus = 0;
  canopen::ObjectAddress object{};  ///< sdo_write_failed / _unanswered, wrong_*: the object written or read
  /// sdo_write_failed / _unanswered of a PDO mapping entry (0x1600:01 = 0x60400010): the object it
  /// maps (0x6040:00), what a user looks for
  bool maps_object = false;
  canopen::ObjectAddress mapped_object{};
  std::uint32_t value = 0;       ///< the value written; wrong_*: the value expected
  std::uint32_t read_value = 0;  ///< wrong_*: the value read
  std::uint32_t abort_code = 0;  ///< sdo_write_failed: the drive's abort code; _unanswered: 0x05040000
  /// sdo_write_unanswered: requests sent for that write; no_boot_up: resets sent;
  /// rebooted_while_configuring: boot-up messages during the configuration (1 + sdo_max_reconfigurations)
  std::uint8_t attempts = 0;
  cia402::DriveMachineStatus drive_status = cia402::DriveMachineStatus::idle;  ///< enable_failed
  supervisor::Reason supervisor_reason = supervisor::Reason::none;             ///< supervisor_refused
};

/// Why a target was given up at once, before any motion toward it (its outcome is then
/// `missed`, time 0): a goal no motion can reach is not driven at for its time limit.
enum class TargetRefusal : std::uint8_t {
  none,
  not_finite,     ///< a coordinate is NaN or infinite
  unknown_cubby,  ///< the goal names a cubby the scene does not have
  /// farther from the shoulder than PandaModel::tcp_reach_bound_m + reached_distance_m
  beyond_reach,
};
const char* to_string(TargetRefusal r);

/// Distance of a robot-frame point from the Panda's shoulder (PandaModel::shoulder_height_m on the
/// base's z axis), the point tcp_reach_bound_m is measured from.
Scalar distance_from_shoulder_m(const Vec<3>& robot_frame_point);

/// Why `goal` cannot be reached by any motion (TargetRefusal::none if it may be): the checks
/// PandaController applies when a target becomes the goal. `reach_tolerance_m` is how close
/// counts as reached (ControllerOptions::reached_distance_m).
TargetRefusal refusal_of(const panda::CubbyScene& scene, const panda::CubbyGoal& goal,
                         Scalar reach_tolerance_m);

/// One target's result (outcome, time, clearance, final error, path length, refusal).
using TargetResult = TargetRecord<Target, TargetRefusal>;
/// The tour's results (counts, per-target results, minimum clearance over the motion).
using TourReport = TourRecord<Target, TargetRefusal, max_targets>;

/// Per bus: the controller's traffic (can::BusTraffic: frames sent, refused, received, unexpected;
/// running cycles with a joint's feedback missing; duplicates dropped -- equal (COB-ID, FD flag,
/// length, payload) to a frame already taken from the same node in the same receive phase, see
/// cia402::DriveGroup::on_frame; conflicts -- feedback frames a drive cannot have sent, another
/// node on its identifier, the supervisor's feedback_conflict) and the bus's own counters and state.
struct BusReport : can::BusTraffic {
  can::BusCounters counters{};  ///< the bus's own counters (dropped = lost on receive)
  can::BusState state = can::BusState::error_active;
};

/// The tour's results (TourReport: target_count, targets_reached, targets_missed, targets_refused,
/// targets, min_clearance_m over the whole motion) and the rest of the run.
/// An EMCY received before the drives ran (its phase: the drive group's booting, configuring, enabling).
using StartupEmcy = cia402::StartupEmcy;
inline constexpr std::size_t startup_emcy_capacity = cia402::startup_emcy_capacity;

struct ControllerReport : TourReport {
  Outcome outcome = Outcome::none;
  Phase phase = Phase::idle;
  StartupFailure startup{};  ///< the first failure (also startup_failures[0])
  /// Every drive whose start-up failed (each drive's SDO configuration runs to its end or failure
  /// before the start-up fails, so that all are named), in the order they failed.
  std::array<StartupFailure, joint_count> startup_failures{};
  std::size_t startup_failure_count = 0;
  /// After a failed start-up NMT enter pre-operational went to every drive (after the next cycle's
  /// quick-stop RPDOs and SYNC when they had been started): none is left operational.
  bool nodes_sent_to_pre_operational = false;
  /// EMCYs received during the start-up (before running), the first startup_emcy_capacity.
  std::array<StartupEmcy, startup_emcy_capacity> startup_emcys{};
  std::size_t startup_emcy_count = 0;  ///< all of them (may exceed the capacity)
  std::uint64_t cycles = 0;
  std::uint64_t motion_cycles = 0;    ///< cycles in which the fabric was stepped
  std::uint64_t fabric_errors = 0;    ///< steps whose fabric status was not usable (generator braked)
  std::uint64_t limited_cycles = 0;   ///< steps the generator limited (jerk/acc/vel/position)
  std::uint64_t encode_errors = 0;    ///< targets that could not be scaled into counts
  std::uint64_t deadline_misses = 0;  ///< passed in by the caller (the executive's late cycles)
  std::uint64_t events_dropped = 0;   ///< progress events lost because nobody polled
  /// NMT resets sent again to a drive whose boot-up message did not come within boot_timeout_ns
  /// (the reset or the boot-up lost).
  std::uint32_t nmt_retries = 0;
  /// SDO start-up requests sent again after their timeout (a frame lost on the way there or back).
  std::uint32_t sdo_retries = 0;
  /// Late SDO answers to a request already retried, rejected (not taken for the answer to another
  /// write; also counted in the bus's `unexpected`).
  std::uint32_t sdo_stale_responses = 0;
  /// Drives configured again from their first start-up write after a boot-up message during their
  /// SDO configuration or their enable (the drive rebooted and lost what was written), over every
  /// drive.
  std::uint32_t sdo_reconfigurations = 0;
  /// Largest |commanded| / limit over the transmitted trajectory (supervisor::TrajectoryMeter:
  /// backward differences at the period, from the measured position at rest).
  Scalar max_velocity_ratio = 0, max_acceleration_ratio = 0, max_jerk_ratio = 0;
  int max_jerk_joint = -1;  ///< where the largest jerk ratio occurred
  std::uint64_t max_jerk_ns = 0;
  Phase max_jerk_phase = Phase::idle;
  supervisor::State supervisor_state = supervisor::State::init;
  supervisor::Reason supervisor_reason = supervisor::Reason::none;  ///< first fault, if any
  int supervisor_joint = -1;
  std::uint16_t supervisor_emcy_code = 0;  ///< the EMCY error code, when the first fault is an EMCY
  std::size_t bus_count = 0;
  std::array<BusReport, max_buses> buses{};
  std::array<cia402::DriveState, joint_count> drive_states{};
  bool drives_quick_stopped = false;  ///< every drive reports quick stop active
  bool drives_enabled = false;        ///< some drive reached operation enabled (false: none ever did)
  std::uint64_t start_ns = 0, running_ns = 0, end_ns = 0;
};

enum class EventKind : std::uint8_t {
  phase_changed,   ///< `phase` is the phase entered
  target_started,  ///< `target` became the goal (a refused one gives target_missed only)
  target_reached,  ///< within reached_distance_m and slow: time_s, clearance, error
  target_missed,   ///< not reached within the time limit, or refused at once (TargetResult::refusal)
  stop_requested,
  supervisor_stop,  ///< the supervisor began a safe stop on its own (reason)
  startup_failed,
  startup_emcy,  ///< an EMCY before running: `joint`, `emcy_code`
  finished,
};

struct ControllerEvent {
  EventKind kind = EventKind::phase_changed;
  std::uint64_t time_ns = 0;
  Phase phase = Phase::idle;
  int target = -1;
  Scalar time_s = 0, clearance_m = 0, error_m = 0;
  supervisor::Reason reason = supervisor::Reason::none;
  int joint = -1;               ///< startup_emcy
  std::uint16_t emcy_code = 0;  ///< startup_emcy
};

/// A fixed ring of progress events, polled by the caller outside the cycle;
/// when full the oldest is dropped (and counted).
class EventQueue {
 public:
  void push(const ControllerEvent& e) {
    if (count_ == event_capacity) {
      head_ = (head_ + 1) % event_capacity;
      --count_;
      ++dropped_;
    }
    events_[(head_ + count_) % event_capacity] = e;
    ++count_;
  }
  bool pop(ControllerEvent& e) {
    if (count_ == 0) return false;
    e = events_[head_];
    head_ = (head_ + 1) % event_capacity;
    --count_;
    return true;
  }
  std::uint64_t dropped() const { return dropped_; }

 private:
  std::array<ControllerEvent, event_capacity> events_{};
  std::size_t head_ = 0, count_ = 0;
  std::uint64_t dropped_ = 0;
};

/// The Panda's limits (robots/panda model.hpp, Franka docs) for the supervisor.
supervisor::JointLimits<joint_count> panda_joint_limits();

/// The SYNC counter overflow (0x1019) the controller's SYNC runs with: the drives' set-point
/// counter where their RPDO1 carries it (cia402::DriveConfig::sync_counter_overflow), else 240
/// with the plan's sync_counter, else 0 (SYNC without counter).
std::uint8_t sync_counter_overflow_of(const BusConfig& config);

class PandaController {
 public:
  using Cia402Group = cia402::DriveGroup<static_cast<std::size_t>(joint_count), max_buses>;
  using MitGroup = mit::ActuatorGroup<static_cast<std::size_t>(joint_count), max_buses>;

  /// `buses[i]` carries the bus called config.buses[i]; the buses and `model`
  /// must outlive the controller.
  PandaController(std::span<can::Bus* const> buses, const panda::CubbyFabricModel& model,
                  const ControllerOptions& options = {},
                  const BusConfig& config = controller::panda_default_config());
  PandaController(const PandaController&) = delete;
  PandaController& operator=(const PandaController&) = delete;

  /// Set the tour (before start()); false if there are more than max_targets or
  /// the bus list does not match the configuration.
  [[nodiscard]] bool set_targets(std::span<const Target> targets);
  /// Begin the bring-up at now_ns (NMT reset communication goes out with the first cycle).
  /// Returns StartupError::none when the bring-up began. A refusal sends nothing and finishes the
  /// controller at once (Outcome::startup_failed, the same failure in report().startup):
  /// enable_failed with drive_status unknown_state when the buses do not match the configuration,
  /// invalid_execution_speed when the model's speed is not in (0, max_execution_speed_m_s].
  [[nodiscard]] StartupError start(std::uint64_t now_ns);

  /// One whole period, at its start `now_ns`.
  void cycle(std::uint64_t now_ns) {
    receive(now_ns);
    transmit();
    sync();
    estimate();
    supervise_pre();
    compute();
    supervise_post();
  }
  // The phases (for the executive, which times each one), in this order.
  /// The frames that arrived, at `now_ns` (the period's start, or when they are read).
  void receive(std::uint64_t now_ns);
  /// The previous period's set-points (RPDOs, MIT commands).
  void transmit();
  /// SYNC, which latches them (then, after a given-up start-up, NMT pre-operational).
  void sync();
  void estimate();
  void supervise_pre();
  /// The bring-up (its NMT/SDO frames sent at once), the motion generator, the tour.
  void compute();
  /// The supervisor's check of the command; its set-points go out with the next transmit().
  void supervise_post();

  /// Stop at the next cycle: safe stop then quick stop if moving, quick stop
  /// (or disable) during bring-up. Not async-signal-safe: call it from the loop.
  void request_stop() { stop_requested_ = true; }
  /// The executive's late-cycle count so far (for the report).
  void set_deadline_misses(std::uint64_t late_cycles) { report_.deadline_misses = late_cycles; }
  /// Too many late cycles in a row: the supervisor's safe stop.
  void on_timing_fault() { supervisor_.report_deadline_misses(); }

  /// Finished, and the last period's frames (the final set-points and their SYNC) went out.
  bool finished() const { return phase_ == Phase::finished && final_frames_sent_; }
  Phase phase() const { return phase_; }
  bool poll_event(ControllerEvent& e) { return events_.pop(e); }
  /// The report, with the buses' counters read now.
  const ControllerReport& report();
  const ControllerReport& last_report() const { return report_; }

  const Vec<joint_count>& measured_position() const { return q_; }
  const Vec<joint_count>& measured_velocity() const { return qd_; }
  const panda::CubbyMotionGenerator& generator() const { return generator_; }
  const supervisor::Supervisor<joint_count>& supervisor() const { return supervisor_; }
  /// The CiA 402 state machine of a joint's drive.
  const cia402::DriveStateMachine& drive(int joint) const {
    return drives_.machine(static_cast<std::size_t>(drives_.member_of_joint(joint)));
  }
  /// The joint's SDO start-up writes (progress: completed(), reconfigurations()).
  const canopen::SdoSequence<cia402::startup_write_capacity>& startup_writes(int joint) const {
    return drives_.startup_writes(static_cast<std::size_t>(drives_.member_of_joint(joint)));
  }
  /// SYNCs sent so far (sync() sends at most one per call, on every CiA 402 bus).
  std::uint64_t syncs_sent() const { return drives_.syncs_sent(); }
  /// The CiA 402 drive group (bring-up progress, per-drive state, EMCY records).
  const Cia402Group& drive_group() const { return drives_; }
  /// The MIT-mode actuator group (empty unless the bus plan gives joints Protocol::mit).
  const MitGroup& actuator_group() const { return actuators_; }
  const BusConfig& bus_config() const { return config_; }
  int current_target() const { return tour_.current(); }
  /// The position targets sent this cycle (rad).
  const std::array<Scalar, joint_count>& sent_position() const { return sent_position_; }
  /// Whether this cycle's sent_position() is judged against the limits (the supervisor commanded
  /// motion or its stop when it was computed; the trajectory meter samples it): false in the
  /// drives' quick stop, the bring-up and before.
  bool sent_position_judged() const { return sent_judged_; }
  /// The limit ratios of what was transmitted: last() is this cycle's (zero while not judged).
  const supervisor::TrajectoryMeter<joint_count>& trajectory_meter() const { return meter_; }

 private:
  using Buses = can::BusSet<max_buses>;
  using Sequencer = TargetSequencer<Target, TargetRefusal, max_targets>;
  struct TourClient;  // the sequencer's view of the controller
  friend struct TourClient;

  void set_phase(Phase p);
  void fail_startup(const StartupFailure& failure);
  void note_startup_emcys();
  /// The drive group's bring-up failure as the controller's start-up failure.
  void fail_bring_up(const cia402::BringUpFailure& failure);
  void begin_quick_stop();
  /// After the last target: the stop (stop_after_last_target) or idle motion.
  void end_tour();
  void emit(EventKind kind, int target = -1);
  void note_supervisor_stop();
  void measure_transmitted(bool judged);
  /// compute() but the sending of the set-up frames.
  void advance();
  /// The set-points of the supervisor's output (for the next transmit()).
  void prepare_setpoints();

  BusConfig config_;
  ControllerOptions options_;
  const panda::CubbyFabricModel* model_;
  Buses buses_{};
  std::size_t bus_count_ = 0;
  bool buses_valid_ = false;
  Cia402Group drives_{};
  MitGroup actuators_{};
  panda::PandaKinematicsData<Scalar> gravity_data_{};
  std::array<Scalar, joint_count> target_velocity_{}, torque_ff_{};
  supervisor::Supervisor<joint_count> supervisor_;
  supervisor::SupervisorInputs<joint_count> inputs_{};
  supervisor::DriveOutput<joint_count> output_{};
  panda::CubbyMotionGenerator generator_;
  supervisor::TrajectoryMeter<joint_count> meter_;
  ControllerReport report_{};
  Sequencer tour_;  // (after report_: it records into it)

  Phase phase_ = Phase::idle;
  std::uint64_t now_ns_ = 0, phase_start_ns_ = 0;
  bool stop_requested_ = false, stop_handled_ = false;
  bool final_frames_sent_ = false;  ///< finished, and a transmit/sync ran since (finished())
  bool setpoints_judged_ = false;   ///< the prepared set-points are judged (prepare_setpoints())
  bool setpoints_positioned_ = false;  ///< ... and carry positions (hold, follow, decelerate)
  bool sent_judged_ = false;        ///< sent_position_judged()
  bool supervisor_enable_requested_ = false;
  supervisor::State last_supervisor_state_ = supervisor::State::init;
  Vec<joint_count> q_ = Vec<joint_count>::Zero(), qd_ = Vec<joint_count>::Zero();
  std::array<Scalar, joint_count> target_position_{};
  std::array<Scalar, joint_count> sent_position_{};
  EventQueue events_{};
};

}  // namespace loom::controller
