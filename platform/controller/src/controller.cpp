// PandaController: the composition of the drive group, the supervisor, the
// motion generator, the tour and the meter (see controller.hpp).
// Nothing here allocates, and nothing uses stdio (newlib's printf of a double
// allocates): point target names are written by write_point_name.
#include "loom/platform/controller/controller.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace loom::controller {

namespace {
constexpr Scalar ns_to_s(std::uint64_t ns) {
  return static_cast<Scalar>(ns) * Scalar(1e-9);
}
void copy_name(std::array<char, target_name_capacity>& out, const char* name) {
  std::size_t i = 0;
  for (; name[i] != '\0' && i + 1 < out.size(); ++i) out[i] = name[i];
  out[i] = '\0';
}

/// Characters into a fixed buffer, truncated (and always terminated) as snprintf truncates.
struct NameWriter {
  char* p;
  char* end;  // one past the last byte, which stays for the terminator
  void put(char c) {
    if (p + 1 < end) *p++ = c;
  }
  void put(const char* s) {
    while (*s != '\0') put(*s++);
  }
  void put_unsigned(std::uint64_t v, int min_digits) {
    char digits[20];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0 || n < min_digits);
    while (n > 0) put(digits[--n]);
  }
  /// x with three decimals, the digits printf's "%.3f" writes: the exact binary value rounded to
  /// nearest, ties to even, in integer arithmetic (x = m 2^e with a 53-bit m, so x 1000 = 1000 m 2^e
  /// is exact in 64 bits); "-" for any negative value (also -0.000), "nan", "-nan", "inf", "-inf".
  /// Beyond 2^64 (1.8e19 m) the integer digits are not written: "huge".
  void put_fixed3(double x) {
    if (std::signbit(x)) put('-');
    if (std::isnan(x)) return put("nan");
    x = std::fabs(x);
    if (std::isinf(x)) return put("inf");
    if (x >= 18446744073709551616.0) return put("huge");
    if (x >= 9007199254740992.0) {  // 2^53 and beyond: an integer, exact in 64 bits
      put_unsigned(static_cast<std::uint64_t>(x), 1);
      return put(".000");
    }
    int exponent = 0;
    const double fraction = std::frexp(x, &exponent);  // x = fraction 2^exponent, fraction in [0.5, 1)
    const auto m = static_cast<std::uint64_t>(std::ldexp(fraction, 53));
    const int shift = 53 - exponent;  // x = m 2^-shift, shift >= 1 here (x < 2^53)
    const std::uint64_t scaled = m * 1000u;  // < 2^63
    std::uint64_t n = 0;
    if (shift < 64) {
      n = scaled >> shift;
      const std::uint64_t rest = scaled & ((std::uint64_t{1} << shift) - 1);
      const std::uint64_t half = std::uint64_t{1} << (shift - 1);
      if (rest > half || (rest == half && (n & 1u) != 0)) ++n;
    }  // (shift >= 64: x 1000 < 2^63 2^-64 < 1/2, rounds to 0)
    put_unsigned(n / 1000, 1);
    put('.');
    put_unsigned(n % 1000, 3);
  }
};

/// "(x,y,z)" with three decimals each, as snprintf(out, size, "(%.3f,%.3f,%.3f)", x, y, z) writes it.
void write_point_name(std::array<char, target_name_capacity>& out, double x, double y, double z) {
  NameWriter w{out.data(), out.data() + out.size()};
  w.put('(');
  w.put_fixed3(x);
  w.put(',');
  w.put_fixed3(y);
  w.put(',');
  w.put_fixed3(z);
  w.put(')');
  *w.p = '\0';
}
}  // namespace

const char* to_string(Phase p) {
  switch (p) {
    case Phase::idle:
      return "idle";
    case Phase::booting:
      return "booting";
    case Phase::configuring:
      return "configuring";
    case Phase::enabling:
      return "enabling";
    case Phase::running:
      return "running";
    case Phase::stopping:
      return "stopping";
    case Phase::quick_stopping:
      return "quick stopping";
    case Phase::finished:
      return "finished";
  }
  return "unknown";
}

const char* to_string(Outcome o) {
  switch (o) {
    case Outcome::none:
      return "none";
    case Outcome::completed:
      return "completed";
    case Outcome::stopped_on_request:
      return "stopped on request";
    case Outcome::startup_failed:
      return "start-up failed";
    case Outcome::supervisor_fault:
      return "supervisor fault";
  }
  return "unknown";
}

const char* to_string(StartupError e) {
  switch (e) {
    case StartupError::none:
      return "none";
    case StartupError::no_boot_up:
      return "no boot-up message after every NMT reset retry";
    case StartupError::sdo_write_failed:
      return "SDO start-up write aborted by the drive";
    case StartupError::sdo_write_unanswered:
      return "SDO start-up write unanswered after every retry";
    case StartupError::rebooted_while_configuring:
      return "drive rebooted during its SDO configuration after every re-configuration";
    case StartupError::enable_failed:
      return "CiA 402 enable failed";
    case StartupError::supervisor_refused:
      return "supervisor refused to enable";
    case StartupError::invalid_execution_speed:
      static_assert(max_execution_speed_m_s == 2.5, "the text below names the limit");
      return "execution speed outside (0, 2.5] m/s";
    case StartupError::wrong_device_type:
      return "device type 0x1000 is not the expected one";
    case StartupError::wrong_identity:
      return "identity 0x1018 is not the expected one";
    case StartupError::identity_unreadable:
      return "device type 0x1000 / identity 0x1018 not readable";
    case StartupError::invalid_configuration:
      return "start-up configuration does not fit";
    case StartupError::actuator_no_reply:
      return "MIT actuator did not answer enter motor mode after every retry";
  }
  return "unknown";
}

bool make_cubby_target(const panda::CubbyScene& scene, const char* name, Target& out) {
  const int i = scene.find(name);
  if (i < 0) return false;
  out.goal = panda::CubbyGoal{scene.cubbies[static_cast<std::size_t>(i)].target, i};
  copy_name(out.name, name);
  return true;
}

const char* to_string(TargetRefusal r) {
  switch (r) {
    case TargetRefusal::none:
      return "none";
    case TargetRefusal::not_finite:
      return "not a finite point";
    case TargetRefusal::unknown_cubby:
      return "no such cubby";
    case TargetRefusal::beyond_reach:
      return "beyond the arm's reach";
  }
  return "unknown";
}

Scalar distance_from_shoulder_m(const Vec<3>& robot_frame_point) {
  return (robot_frame_point - Vec<3>(Scalar(0), Scalar(0), Scalar(panda::PandaModel::shoulder_height_m)))
      .norm();
}

TargetRefusal refusal_of(const panda::CubbyScene& scene, const panda::CubbyGoal& goal,
                         Scalar reach_tolerance_m) {
  if (!all_finite(goal.target)) return TargetRefusal::not_finite;
  if (goal.cubby < -1 || goal.cubby >= static_cast<int>(scene.cubbies.size()))
    return TargetRefusal::unknown_cubby;
  const Scalar beyond = distance_from_shoulder_m(goal.target) - Scalar(panda::PandaModel::tcp_reach_bound_m);
  if (!(beyond <= reach_tolerance_m)) return TargetRefusal::beyond_reach;
  return TargetRefusal::none;
}

Target make_point_target(const panda::CubbyScene& scene, const Vec<3>& x) {
  Target t;  // free space: no cubby heuristics (layer 2) for a bare point
  t.goal = panda::CubbyGoal{panda::to_robot_frame(scene, x), -1};
  write_point_name(t.name, static_cast<double>(x(0)), static_cast<double>(x(1)), static_cast<double>(x(2)));
  return t;
}

std::uint8_t sync_counter_overflow_of(const BusConfig& config) {
  // The drives' set-point counter (all drives the same, checked in the constructor), else the
  // plan's SYNC counter, which the Panda plan always runs at CiA 301's maximum.
  if (config.joint_count > 0 && cia402::mirrors_sync_counter(config.joints[0].drive))
    return config.joints[0].drive.sync_counter_overflow;
  return config.sync_counter ? panda_sync_counter_overflow : std::uint8_t{0};
}

supervisor::JointLimits<joint_count> panda_joint_limits() {
  using M = panda::PandaModel;
  supervisor::JointLimits<joint_count> l;
  for (int j = 0; j < joint_count; ++j) {
    l.position_min[j] = Scalar(M::q_min_rad[j]);
    l.position_max[j] = Scalar(M::q_max_rad[j]);
    l.velocity_max[j] = Scalar(M::qd_max_rad_s[j]);
    l.acceleration_max[j] = Scalar(M::qdd_max_rad_s2[j]);
    l.jerk_max[j] = Scalar(M::qddd_max_rad_s3[j]);
    l.torque_max[j] = Scalar(M::tau_max_Nm[j]);
  }
  return l;
}

PandaController::PandaController(std::span<can::Bus* const> buses, const panda::CubbyFabricModel& model,
                                 const ControllerOptions& options, const BusConfig& config)
    : config_(config),
      options_(options),
      model_(&model),
      supervisor_(panda_joint_limits(),
                  [&] {
                    supervisor::SupervisorConfig s = options.supervisor;
                    s.period_ns = options.period_ns;
                    // The stale-feedback limit is three periods (see SupervisorConfig), whatever the period.
                    if (s.max_feedback_age_ns < 3 * options.period_ns)
                      s.max_feedback_age_ns = 3 * options.period_ns;
                    // Likewise the heartbeat limit: 100 periods (100 ms at 1 kHz). A lockstep
                    // simulator's drives beat every 20 SYNCs, whatever the period.
                    if (s.heartbeat_timeout_ns != 0 && s.heartbeat_timeout_ns < 100 * options.period_ns)
                      s.heartbeat_timeout_ns = 100 * options.period_ns;
                    return s;
                  }()),
      generator_(model, options.motion_limit_fraction),
      meter_(panda_joint_limits(), ns_to_s(options.period_ns)),
      tour_(report_, TourOptions{options.reached_distance_m, options.reached_speed_m_s, options.dwell_ns,
                                 options.target_time_limit_ns}) {
  bus_count_ = config_.bus_count;
  buses_valid_ = buses_.assign(buses) && buses.size() == bus_count_ &&
                 config_.joint_count == static_cast<std::size_t>(joint_count);
  cia402::DriveGroupOptions group;
  group.boot_timeout_ns = options_.boot_timeout_ns;
  group.nmt_max_retries = options_.nmt_max_retries;
  group.sdo_timeout_ns = options_.sdo_timeout_ns;
  group.sdo_max_retries = options_.sdo_max_retries;
  group.sdo_max_reconfigurations = options_.sdo_max_reconfigurations;
  group.sync_counter_overflow = sync_counter_overflow_of(config_);
  drives_.attach(buses_, group);
  mit::ActuatorGroupOptions actuator_options;
  actuator_options.reply_timeout_ns = options_.mit_reply_timeout_ns;
  actuator_options.max_retries = options_.mit_max_retries;
  actuator_options.period_ns = options_.period_ns;
  actuators_.attach(buses_, actuator_options);
  // Each joint to the group of its protocol.
  for (int j = 0; j < joint_count && buses_valid_; ++j) {
    const auto jj = static_cast<std::size_t>(j);
    const busplan::JointBusConfig& jc = config_.joints[jj];
    if (jc.bus >= bus_count_) {
      buses_valid_ = false;
    } else if (jc.protocol == busplan::Protocol::mit) {
      mit::ActuatorMember m;
      m.motor_id = jc.mit_motor_id;
      m.reply_can_id = jc.mit_reply_can_id;
      m.model = jc.mit_model;
      m.bus = jc.bus;
      m.joint = j;
      m.kp_Nm_per_rad = options_.mit_kp_Nm_per_rad[jj];
      m.kd_Nms_per_rad = options_.mit_kd_Nms_per_rad[jj];
      m.max_speed_rad_s = Scalar(panda::PandaModel::qd_max_rad_s[jj]);  // bounds a late reply's position
      buses_valid_ = actuators_.add(m);
    } else {
      cia402::GroupMember m;
      m.drive = jc.drive;
      m.drive.cycle_us = static_cast<std::uint32_t>(options_.period_ns / 1000);
      m.bus = jc.bus;
      m.joint = j;
      m.max_speed_rad_s = Scalar(panda::PandaModel::qd_max_rad_s[jj]);  // bounds a late answer's position
      buses_valid_ = drives_.add(m);
    }
  }
  report_.bus_count = bus_count_;
}

bool PandaController::set_targets(std::span<const Target> targets) {
  if (phase_ != Phase::idle) return false;
  return tour_.set_targets(targets);
}

StartupError PandaController::start(std::uint64_t now_ns) {
  now_ns_ = now_ns;
  report_.start_ns = now_ns;
  if (!buses_valid_) {
    // A configuration this controller cannot drive: nothing is sent.
    StartupFailure f;
    f.error = StartupError::enable_failed;
    f.drive_status = cia402::DriveMachineStatus::unknown_state;
    fail_startup(f);
    final_frames_sent_ = true;  // (none to send)
    return f.error;
  }
  const double speed = static_cast<double>(model_->params.desired_speed_m_s);
  if (!(speed > 0.0 && speed <= max_execution_speed_m_s)) {  // also false for NaN
    StartupFailure f;
    f.error = StartupError::invalid_execution_speed;
    fail_startup(f);
    final_frames_sent_ = true;  // (none to send)
    return f.error;
  }
  // The NMT reset communication goes out with the first cycle's compute (Phase::booting), "enter
  // motor mode" to MIT actuators with the second cycle's transmit.
  drives_.start();
  actuators_.start();
  set_phase(Phase::booting);
  return StartupError::none;
}

void PandaController::set_phase(Phase p) {
  if (p == phase_) return;
  phase_ = p;
  phase_start_ns_ = now_ns_;
  report_.phase = p;
  emit(EventKind::phase_changed);
}

void PandaController::emit(EventKind kind, int target) {
  ControllerEvent e;
  e.kind = kind;
  e.time_ns = now_ns_;
  e.phase = phase_;
  e.target = target;
  if (target >= 0) {
    const TargetResult& r = report_.targets[static_cast<std::size_t>(target)];
    e.time_s = r.time_s;
    e.clearance_m = r.min_clearance_m;
    e.error_m = r.final_error_m;
  }
  e.reason = report_.supervisor_reason;
  events_.push(e);
  report_.events_dropped = events_.dropped();
}

// ------------------------------------------------------------------ receive

void PandaController::receive(std::uint64_t now_ns) {
  now_ns_ = now_ns;
  ++report_.cycles;
  drives_.begin_period();
  actuators_.begin_period();
  if (phase_ == Phase::idle || !buses_valid_) return;
  // Each frame to the drive group, then (if not its) to the actuator group.
  buses_.receive([this](std::size_t bus, const can::Frame& f) {
    const can::FrameUse use = drives_.on_frame(bus, f, now_ns_);
    return use != can::FrameUse::not_ours ? use : actuators_.on_frame(bus, f, now_ns_);
  });
  if (drives_.startup_emcy_count() != report_.startup_emcy_count) note_startup_emcys();
}

// ----------------------------------------------------------------- estimate

void PandaController::estimate() {
  drives_.estimate(now_ns_, std::span<Scalar>(q_.data(), joint_count), std::span<Scalar>(qd_.data(), joint_count),
                   phase_ == Phase::running);
  actuators_.estimate(std::span<Scalar>(q_.data(), joint_count), std::span<Scalar>(qd_.data(), joint_count),
                      phase_ == Phase::running);
  for (std::size_t i = 0; i < drives_.size() && !report_.drives_enabled; ++i)
    report_.drives_enabled = drives_.machine(i).drive_state() == cia402::DriveState::operation_enabled;
  for (std::size_t i = 0; i < actuators_.size() && !report_.drives_enabled; ++i)
    report_.drives_enabled = actuators_.in_motor_mode(i);
}

// --------------------------------------------------------------- supervise

void PandaController::supervise_pre() {
  if (phase_ == Phase::idle) return;
  inputs_.now_ns = now_ns_;
  inputs_.bus_off = buses_.any_bus_off();
  for (int j = 0; j < joint_count; ++j) {
    inputs_.position[j] = q_(j);
    inputs_.velocity[j] = qd_(j);
  }
  drives_.report_to(inputs_);
  actuators_.report_to(inputs_);
  supervisor_.check_feedback(inputs_);
  note_supervisor_stop();
}

void PandaController::note_supervisor_stop() {
  const supervisor::State s = supervisor_.state();
  if (s != last_supervisor_state_) {
    const supervisor::Verdict first = supervisor_.first_fault();
    if (!first.ok() && report_.supervisor_reason == supervisor::Reason::none) {
      report_.supervisor_reason = first.reason;
      report_.supervisor_joint = first.joint;
      if (first.reason == supervisor::Reason::emergency_message && first.joint >= 0 && first.joint < joint_count) {
        const int m = drives_.member_of_joint(first.joint);
        if (const canopen::EmcyRecord* e = m >= 0 ? drives_.emcy(static_cast<std::size_t>(m)) : nullptr)
          report_.supervisor_emcy_code = e->latest.error_code;
      }
      if (report_.outcome == Outcome::none) report_.outcome = Outcome::supervisor_fault;
      emit(EventKind::supervisor_stop);
    }
    last_supervisor_state_ = s;
  }
  report_.supervisor_state = s;
}

// ------------------------------------------------------------------ compute

void PandaController::fail_startup(const StartupFailure& failure) {
  report_.startup = failure;
  if (report_.startup_failure_count == 0) report_.startup_failures[report_.startup_failure_count++] = failure;
  report_.outcome = Outcome::startup_failed;
  emit(EventKind::startup_failed, -1);
  // Before NMT start nothing can be enabled: keep it so (disable voltage). During enabling some
  // drives may already hold the arm: quick stop them, never drop their power stage while they
  // carry the arm (cia402::DriveGroup::abandon_start).
  drives_.abandon_start(now_ns_);
  actuators_.abandon_start();  // (those in motor mode hold where they are)
  supervisor_.request_stop();
  report_.end_ns = now_ns_;
  set_phase(Phase::finished);
  emit(EventKind::finished);
}

namespace {
StartupFailure startup_failure_of(const cia402::BringUpFailure& g) {
  StartupFailure f;
  switch (g.error) {
    case cia402::BringUpError::no_boot_up:
      f.error = StartupError::no_boot_up;
      break;
    case cia402::BringUpError::sdo_write_failed:
      f.error = StartupError::sdo_write_failed;
      break;
    case cia402::BringUpError::sdo_write_unanswered:
      f.error = StartupError::sdo_write_unanswered;
      break;
    case cia402::BringUpError::rebooted_while_configuring:
      f.error = StartupError::rebooted_while_configuring;
      break;
    case cia402::BringUpError::wrong_device_type:
      f.error = StartupError::wrong_device_type;
      break;
    case cia402::BringUpError::wrong_identity:
      f.error = StartupError::wrong_identity;
      break;
    case cia402::BringUpError::identity_unreadable:
      f.error = StartupError::identity_unreadable;
      break;
    case cia402::BringUpError::invalid_configuration:
      f.error = StartupError::invalid_configuration;
      break;
    case cia402::BringUpError::enable_failed:
    case cia402::BringUpError::none:
      f.error = StartupError::enable_failed;
      break;
  }
  f.joint = g.joint;
  f.node = g.node;
  f.bus = g.bus;
  f.object = g.object;
  f.maps_object = g.maps_object;
  f.mapped_object = g.mapped_object;
  f.value = g.value;
  f.read_value = g.read_value;
  f.abort_code = g.abort_code;
  f.attempts = g.attempts;
  f.drive_status = g.drive_status;
  return f;
}
}  // namespace

void PandaController::fail_bring_up(const cia402::BringUpFailure& g) {
  // Every drive that failed, the first one as `startup`.
  report_.startup_failure_count = 0;
  for (const cia402::BringUpFailure& x : drives_.failures())
    if (report_.startup_failure_count < report_.startup_failures.size())
      report_.startup_failures[report_.startup_failure_count++] = startup_failure_of(x);
  fail_startup(startup_failure_of(g));
}

void PandaController::note_startup_emcys() {
  // EMCYs of the bring-up, into the report and announced (nothing else would show them).
  const std::span<const cia402::StartupEmcy> seen = drives_.startup_emcys();
  for (std::size_t i = report_.startup_emcy_count; i < drives_.startup_emcy_count(); ++i) {
    ControllerEvent ev;
    ev.kind = EventKind::startup_emcy;
    ev.time_ns = now_ns_;
    ev.phase = phase_;
    if (i < seen.size()) {
      const cia402::StartupEmcy& e = seen[i];
      report_.startup_emcys[i] = e;
      ev.joint = e.joint;
      ev.emcy_code = e.error_code;
    }
    events_.push(ev);
  }
  report_.startup_emcy_count = drives_.startup_emcy_count();
  report_.events_dropped = events_.dropped();
}

void PandaController::begin_quick_stop() {
  drives_.request_quick_stop(now_ns_);
  actuators_.request_stop();  // MIT has no quick stop: hold the last position
  set_phase(Phase::quick_stopping);
}

/// The tour's view of the controller (TargetSequencer's client).
struct PandaController::TourClient {
  PandaController& c;
  TargetRefusal refusal_of(const Target& t) const {
    return controller::refusal_of(c.model_->scene, t.goal, c.options_.reached_distance_m);
  }
  void start_goal(const Target& t) { c.generator_.set_goal(t.goal); }
  void on_tour_event(TourEvent e, int index) {
    switch (e) {
      case TourEvent::target_started:
        c.emit(EventKind::target_started, index);
        break;
      case TourEvent::target_reached:
        c.emit(EventKind::target_reached, index);
        break;
      case TourEvent::target_missed:
        c.emit(EventKind::target_missed, index);
        break;
      case TourEvent::tour_done:
        c.end_tour();
        break;
    }
  }
};

void PandaController::end_tour() {
  if (options_.stop_after_last_target) {
    if (report_.outcome == Outcome::none) report_.outcome = Outcome::completed;
    supervisor_.request_stop();
    set_phase(Phase::stopping);
  }
}

void PandaController::compute() {
  advance();
  // The bring-up's NMT and SDO frames go out as they are made: no SYNC latches them, and an SDO
  // exchange so takes one period, not two. (transmit() would send them at the next period's start.)
  if (buses_valid_) drives_.send_queued();
}

void PandaController::advance() {
  if (phase_ == Phase::idle || phase_ == Phase::finished) return;

  if (stop_requested_ && !stop_handled_) {
    stop_handled_ = true;
    emit(EventKind::stop_requested);
    if (report_.outcome == Outcome::none) report_.outcome = Outcome::stopped_on_request;
    switch (phase_) {
      case Phase::booting:
      case Phase::configuring:
        // Nothing enabled yet: keep it so, and finish.
        drives_.request_disable(now_ns_);
        actuators_.request_stop();
        report_.end_ns = now_ns_;
        set_phase(Phase::finished);
        emit(EventKind::finished);
        return;
      case Phase::enabling:
        supervisor_.request_stop();
        begin_quick_stop();
        break;
      case Phase::running:
        supervisor_.request_stop();
        set_phase(Phase::stopping);
        break;
      default:
        break;
    }
  }

  if (phase_ == Phase::booting || phase_ == Phase::configuring || phase_ == Phase::enabling) {
    const cia402::BringUpStatus s = drives_.step_bring_up(now_ns_);
    if (s == cia402::BringUpStatus::failed) {
      fail_bring_up(drives_.failure());
      return;
    }
    const mit::EnableStatus ms = actuators_.step_bring_up(now_ns_);
    if (ms == mit::EnableStatus::failed) {
      const mit::ActuatorFailure& a = actuators_.failure();
      StartupFailure f;
      f.error = StartupError::actuator_no_reply;
      f.joint = a.joint;
      f.node = a.motor_id;
      f.bus = a.bus;
      f.attempts = a.attempts;
      fail_startup(f);
      return;
    }
    const bool all_enabled = s == cia402::BringUpStatus::enabled && ms == mit::EnableStatus::enabled;
    // The controller's phase follows the group's (booting -> configuring happens within one
    // period: the first start-up writes go out in the same cycle).
    if (phase_ == Phase::booting && drives_.phase() != cia402::GroupPhase::booting) set_phase(Phase::configuring);
    if (phase_ == Phase::configuring && drives_.phase() != cia402::GroupPhase::configuring)
      set_phase(Phase::enabling);
    else if (phase_ == Phase::enabling) {
      if (all_enabled && !supervisor_enable_requested_) {
        // The supervisor is asked only now: until every drive is enabled its checks (stale
        // feedback, drive fault during a start-up fault reset) would rightly fault the enabling.
        const supervisor::Verdict v = supervisor_.request_enable();
        if (!v.ok()) {
          StartupFailure f;
          f.error = StartupError::supervisor_refused;
          f.joint = v.joint;
          f.supervisor_reason = v.reason;
          fail_startup(f);
          return;
        }
        supervisor_enable_requested_ = true;
        drives_.hand_over();
        actuators_.hand_over();
      }
      if (supervisor_.state() == supervisor::State::running) {
        report_.running_ns = now_ns_;
        generator_.reset(q_);  // from the measured configuration, at rest
        std::array<Scalar, joint_count> q{};
        for (int j = 0; j < joint_count; ++j) q[j] = q_(j);
        meter_.rest_at(q);  // the limit ratios start there too
        set_phase(Phase::running);
        TourClient client{*this};
        tour_.begin(now_ns_, client);
      } else if (supervisor_enable_requested_ && supervisor_.state() != supervisor::State::enabling) {
        StartupFailure f;
        f.error = StartupError::supervisor_refused;
        f.supervisor_reason = supervisor_.first_fault().reason;
        f.joint = supervisor_.first_fault().joint;
        fail_startup(f);
        return;
      }
    }
  }

  if (phase_ == Phase::running) {
    if (supervisor_.state() != supervisor::State::running) {
      set_phase(Phase::stopping);  // the supervisor stopped on its own (fault): follow its stop
    } else {
      // The fabric and the motion generator integrate in steps of at most 1 ms (the
      // paper's Euler step), whatever the bus period: at a 10 ms period (user-mode Linux)
      // one Euler step of 10 ms overshoots the fabric's barriers and the governor's braking.
      constexpr std::uint64_t max_fabric_step_ns = 1'000'000;
      const std::uint64_t substeps = (options_.period_ns + max_fabric_step_ns - 1) / max_fabric_step_ns;
      const Scalar h = ns_to_s(options_.period_ns) / static_cast<Scalar>(substeps);
      bool usable = true, limited = false;
      for (std::uint64_t k = 0; k < substeps; ++k) {
        usable = is_usable(generator_.step(h)) && usable;
        limited = limited || generator_.limited() != panda::limited_none;
      }
      ++report_.motion_cycles;
      if (!usable) ++report_.fabric_errors;
      if (limited) ++report_.limited_cycles;
      const panda::CubbyFabricData& d = generator_.fabric();
      TourProgress p;
      p.position = d.end_effector.x;
      p.error_m = generator_.goal_error();
      p.speed_m_s = d.end_effector.xd.norm();
      p.clearance_m = d.min_clearance_m;
      TourClient client{*this};
      tour_.track(p, now_ns_, client);
    }
  }
  if (phase_ == Phase::stopping) {
    const supervisor::State s = supervisor_.state();
    if (s == supervisor::State::stopped || s == supervisor::State::fault || supervisor_.quick_stopped())
      begin_quick_stop();
  }
  if (phase_ == Phase::quick_stopping && drives_.settled() && actuators_.settled()) {
    report_.end_ns = now_ns_;
    set_phase(Phase::finished);
    emit(EventKind::finished);
  }
}

// ---------------------------------------------------- supervise (post) + tx

void PandaController::supervise_post() {
  if (phase_ == Phase::idle) return;
  supervisor::JointCommand<joint_count> cmd;
  const bool moving = phase_ == Phase::running && supervisor_.state() == supervisor::State::running;
  for (int j = 0; j < joint_count; ++j) {
    cmd.position[j] = moving ? generator_.position()(j) : q_(j);
    cmd.velocity[j] = moving ? generator_.velocity()(j) : Scalar(0);
  }
  output_ = supervisor_.check_command(cmd);
  note_supervisor_stop();
  prepare_setpoints();
}

void PandaController::prepare_setpoints() {
  const bool positioned = output_.mode == supervisor::DriveMode::hold ||
                          output_.mode == supervisor::DriveMode::follow ||
                          output_.mode == supervisor::DriveMode::decelerate;
  // A drive not (yet) under the supervisor's command holds where it is.
  for (int j = 0; j < joint_count; ++j) {
    target_position_[j] = positioned ? output_.position[j] : q_(j);
    target_velocity_[j] = positioned ? output_.velocity[j] : Scalar(0);
  }
  if (actuators_.size() > 0) {
    // MIT: the arm's gravity at the target as the impedance law's feed-forward.
    Vec<joint_count> q, tau = Vec<joint_count>::Zero();
    for (int j = 0; j < joint_count; ++j) q(j) = target_position_[j];
    if (panda::gravity_torque(panda::PandaModel{}, gravity_data_, q, tau) != Status::ok) tau.setZero();
    for (int j = 0; j < joint_count; ++j) torque_ff_[j] = tau(j);
  }
  // Limit ratios of what goes out, while the supervisor commands motion or its stop (in the
  // drives' quick stop the position target is ignored: not judged).
  const supervisor::State ss = supervisor_.state();
  setpoints_judged_ = (ss == supervisor::State::running || ss == supervisor::State::stopping) && positioned;
}

void PandaController::transmit() {
  sent_judged_ = false;
  if (phase_ == Phase::idle || !buses_valid_) return;
  report_.encode_errors += drives_.transmit(now_ns_, target_position_, sent_position_);
  if (actuators_.size() > 0)
    report_.encode_errors += actuators_.transmit(target_position_, target_velocity_, torque_ff_, sent_position_);
  if (!drives_.started() && actuators_.size() == 0) return;
  measure_transmitted(setpoints_judged_);
  sent_judged_ = setpoints_judged_;
}

void PandaController::measure_transmitted(bool judged) {
  if (!judged) {
    // Running begins at the measured position, at rest (as the supervisor's differences do).
    std::array<Scalar, joint_count> q{};
    for (int j = 0; j < joint_count; ++j) q[j] = q_(j);
    meter_.rest_at(q);
    return;
  }
  const unsigned raised = meter_.sample(sent_position_, now_ns_);
  const supervisor::TrajectoryExtremes& x = meter_.extremes();
  report_.max_velocity_ratio = x.velocity_ratio;
  report_.max_acceleration_ratio = x.acceleration_ratio;
  report_.max_jerk_ratio = x.jerk_ratio;
  if ((raised & supervisor::record_jerk) != 0) {
    report_.max_jerk_joint = x.jerk_joint;
    report_.max_jerk_ns = x.jerk_ns;
    report_.max_jerk_phase = phase_;
  }
}

void PandaController::sync() {
  if (phase_ == Phase::idle || !buses_valid_) return;
  // SYNC right after the set-points (CiA 301 synchronous PDOs): the drives apply the RPDOs just
  // sent and sample the feedback that a following receive reads.
  drives_.sync();
  report_.nodes_sent_to_pre_operational = drives_.sent_to_pre_operational();
  if (phase_ == Phase::finished) final_frames_sent_ = true;
}

const ControllerReport& PandaController::report() {
  for (std::size_t b = 0; b < bus_count_ && b < max_buses; ++b) {
    if (b < buses_.count()) static_cast<can::BusTraffic&>(report_.buses[b]) = buses_.traffic(b);
    const can::Bus* bus = buses_.pointer(b);
    if (bus == nullptr) continue;
    report_.buses[b].counters = bus->counters();
    report_.buses[b].state = bus->state();
  }
  bool all_quick = true;
  for (int j = 0; j < joint_count; ++j) {
    const int m = drives_.member_of_joint(j);
    cia402::DriveState s = cia402::DriveState::not_ready_to_switch_on;
    if (m >= 0) {
      s = drives_.machine(static_cast<std::size_t>(m)).drive_state();
    } else if (const int a = actuators_.member_of_joint(j); a >= 0) {
      // An MIT actuator in the CiA 402 terms of the report: in motor mode = operation enabled,
      // holding after the stop = quick stop active (its only stop), else switch-on disabled.
      const bool motor_mode = actuators_.in_motor_mode(static_cast<std::size_t>(a));
      s = !motor_mode ? cia402::DriveState::switch_on_disabled
          : actuators_.phase() == mit::ActuatorPhase::stopped ? cia402::DriveState::quick_stop_active
                                                              : cia402::DriveState::operation_enabled;
    }
    report_.drive_states[j] = s;
    all_quick = all_quick && s == cia402::DriveState::quick_stop_active;
  }
  report_.drives_quick_stopped = all_quick;
  report_.nmt_retries = drives_.nmt_retries();
  report_.sdo_retries = drives_.sdo_retries();
  report_.sdo_stale_responses = drives_.sdo_stale_responses();
  report_.sdo_reconfigurations = drives_.sdo_reconfigurations();
  report_.supervisor_state = supervisor_.state();
  report_.phase = phase_;
  return report_;
}

}  // namespace loom::controller
