// PandaController: bring-up, cubby tour and safe stop (see controller.hpp).
// Nothing here allocates; the only stdio use is snprintf into fixed names at
// set-up (make_point_target).
#include "loom/platform/controller/controller.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace loom::controller {

namespace {
constexpr Scalar ns_to_s(std::uint64_t ns) {
  return static_cast<Scalar>(ns) * Scalar(1e-9);
}
std::uint64_t age(std::uint64_t now, std::uint64_t then) {
  return now > then ? now - then : 0;
}

void copy_name(std::array<char, target_name_capacity>& out, const char* name) {
  std::size_t i = 0;
  for (; name[i] != '\0' && i + 1 < out.size(); ++i) out[i] = name[i];
  out[i] = '\0';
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
  std::snprintf(t.name.data(), t.name.size(), "(%.3f,%.3f,%.3f)", static_cast<double>(x(0)),
                static_cast<double>(x(1)), static_cast<double>(x(2)));
  return t;
}

std::uint8_t sync_counter_overflow_of(const BusConfig& config) {
  // The drives' set-point counter (all drives the same, checked in the constructor), else the
  // plan's SYNC counter, which the Panda plan always runs at CiA 301's maximum.
  if (config.joint_count > 0 && cia402::mirrors_sync_counter(config.joints[0].drive))
    return config.joints[0].drive.sync_counter_overflow;
  return config.sync_counter ? busplan::panda_sync_counter_overflow : std::uint8_t{0};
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
      sync_producer_(sync_counter_overflow_of(config)),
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
      generator_(model, options.motion_limit_fraction) {
  joint_of_node_.fill(-1);
  bus_count_ = config_.bus_count;
  buses_valid_ = buses.size() == bus_count_ && bus_count_ >= 1 && bus_count_ <= max_buses &&
                 config_.joint_count == static_cast<std::size_t>(joint_count);
  for (std::size_t b = 0; b < bus_count_ && b < buses.size() && b < max_buses; ++b) {
    buses_[b] = buses[b];
    buses_valid_ = buses_valid_ && buses[b] != nullptr;
  }
  for (int j = 0; j < joint_count; ++j) {
    Joint& jt = joints_[j];
    const busplan::JointBusConfig& jc = config_.joints[static_cast<std::size_t>(j)];
    jt.cfg = jc.drive;
    jt.cfg.cycle_us = static_cast<std::uint32_t>(options_.period_ns / 1000);
    jt.bus = jc.bus;
    buses_valid_ = buses_valid_ && jc.protocol == busplan::Protocol::cia402 && jc.bus < bus_count_ &&
                   jt.cfg.node_id >= 1 && jt.cfg.node_id <= 127;
    // Set-points that carry the SYNC counter need the same counter (0x1019) on every drive.
    buses_valid_ = buses_valid_ && jt.cfg.sync_counter_overflow == joints_[0].cfg.sync_counter_overflow;
    if (jt.cfg.node_id <= 127) joint_of_node_[jt.cfg.node_id] = static_cast<std::int8_t>(j);
    jt.machine = cia402::DriveStateMachine(jt.cfg.timeouts);
    sdo_.add_node(jt.cfg.node_id);
    emcy_.add_node(jt.cfg.node_id);
  }
  report_.bus_count = bus_count_;
}

bool PandaController::set_targets(std::span<const Target> targets) {
  if (targets.size() > max_targets || phase_ != Phase::idle) return false;
  target_count_ = targets.size();
  for (std::size_t i = 0; i < target_count_; ++i) {
    targets_[i] = targets[i];
    report_.targets[i] = TargetResult{};
    report_.targets[i].target = targets[i];
  }
  report_.target_count = target_count_;
  return true;
}

void PandaController::start(std::uint64_t now_ns) {
  now_ns_ = now_ns;
  report_.start_ns = now_ns;
  if (!buses_valid_) {
    // A configuration this controller cannot drive: nothing is sent.
    StartupFailure f;
    f.error = StartupError::enable_failed;
    f.drive_status = cia402::DriveMachineStatus::unknown_state;
    fail_startup(f);
    return;
  }
  const double speed = static_cast<double>(model_->params.desired_speed_m_s);
  if (!(speed > 0.0 && speed <= max_execution_speed_m_s)) {  // also false for NaN
    StartupFailure f;
    f.error = StartupError::invalid_execution_speed;
    fail_startup(f);
    return;
  }
  // CiA 301: reset communication makes a node re-initialise its communication
  // objects and announce itself with a boot-up message, so the start-up writes
  // begin from a known state whatever ran before. The reset goes out with the
  // first cycle (compute, Phase::booting) to all nodes, one frame per bus, and is
  // sent again, addressed, to a drive whose boot-up does not come
  // (canopen::BootUpSequence).
  boot_ = canopen::BootUpSequence<joint_count>(canopen::NmtCommand::reset_communication,
                                               options_.boot_timeout_ns, options_.nmt_max_retries);
  for (const Joint& jt : joints_) boot_.add_node(jt.cfg.node_id);
  set_phase(Phase::booting);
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

void PandaController::queue(std::size_t bus, const can::Frame& f) {
  TxQueue& q = tx_[bus];
  if (q.count == q.frames.size()) {
    ++report_.buses[bus].send_failures;  // more than a cycle's worth of set-up frames: refuse, count
    return;
  }
  q.frames[q.count++] = f;
}

void PandaController::queue_all(const can::Frame& f) {
  for (std::size_t b = 0; b < bus_count_; ++b) queue(b, f);
}

void PandaController::send(std::size_t bus, const can::Frame& frame) {
  can::Frame f = frame;
  // CANopen FD PDOs with the data phase at the data bit rate, as the bus plan
  // assumes (busplan FrameSpec::brs); the PDO codec leaves brs to the sender.
  if (f.fd) f.brs = true;
  if (buses_[bus]->send(f) == can::SendResult::sent)
    ++report_.buses[bus].sent;
  else
    ++report_.buses[bus].send_failures;
}

// ------------------------------------------------------------------ receive

void PandaController::receive(std::uint64_t now_ns) {
  now_ns_ = now_ns;
  ++report_.cycles;
  for (Joint& j : joints_) {
    j.feedback.new_cycle();
    for (SeenFrame& s : j.seen) s.valid = false;
  }
  if (phase_ == Phase::idle || !buses_valid_) return;
  for (std::size_t b = 0; b < bus_count_; ++b) {
    // Drain, in bounded batches: a babbling node cannot keep the cycle here.
    for (int batch = 0; batch < 16; ++batch) {
      const std::size_t n = buses_[b]->receive(rx_);
      report_.buses[b].received += n;
      for (std::size_t i = 0; i < n; ++i) dispatch(b, rx_[i]);
      if (n < rx_.size()) break;
    }
  }
}

void PandaController::dispatch(std::size_t bus, const can::Frame& f) {
  BusReport& br = report_.buses[bus];
  if (f.extended || f.rtr) {
    ++br.unexpected;
    return;
  }
  const canopen::CobIdParts parts = canopen::classify_cob_id(f.id);
  const int j = parts.node <= 127 ? joint_of_node_[parts.node] : -1;
  if (j < 0 || joints_[j].bus != bus) {
    ++br.unexpected;  // NMT/SYNC from another master, a node that is not ours, or ours on the wrong bus
    return;
  }
  Joint& jt = joints_[j];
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
  if (kind < 0) {
    ++br.unexpected;
    return;
  }
  // A repeat of a frame this node already sent in this period (see BusReport::duplicates):
  // counted and dropped, so that it cannot, for instance, answer an SDO request a second time.
  SeenFrame& seen = jt.seen[static_cast<std::size_t>(kind)];
  if (seen.valid && seen.fd == f.fd && seen.len == f.len &&
      std::memcmp(seen.data.data(), f.data.data(), f.len <= can::fd_max_len ? f.len : can::fd_max_len) == 0) {
    ++br.duplicates;
    return;
  }
  bool taken = false;
  switch (parts.function) {
    case canopen::CobFunction::tpdo1:
    case canopen::CobFunction::tpdo2:
      if (cia402::decode_feedback(jt.cfg, f, now_ns_, jt.feedback) == canopen::FrameStatus::ok) {
        jt.has_feedback = true;
        taken = true;
      }
      break;
    case canopen::CobFunction::heartbeat: {
      canopen::Heartbeat hb;
      if (canopen::decode_heartbeat(f, hb) == canopen::FrameStatus::ok) {
        jt.heartbeat_ns = now_ns_;
        jt.nmt = hb.state;
        if (phase_ == Phase::booting) {
          boot_.on_heartbeat(hb);
        } else if (hb.state == canopen::NmtState::boot_up &&
                   (phase_ == Phase::configuring ||
                    (phase_ == Phase::enabling && !supervisor_enable_requested_))) {
          // The drive went through Initialisation after its boot-up of the start-up: it rebooted
          // (or took a reset retry late) and its communication objects are back at their defaults,
          // whatever was written. Its configuration begins again from the first write, in or after
          // its list. While the drives enable (NMT start sent, the supervisor not yet asked) the
          // drive is pre-operational again and in switch on disabled: its state machine starts
          // afresh (no statusword from before the reboot counts), and compute() sends it its writes,
          // then its NMT start. (Once the supervisor is asked, its checks stop the start-up.)
          if (jt.startup.on_boot_up(sdo_) && phase_ == Phase::enabling) {  // (failed: compute() says so)
            jt.reconfiguring = true;
            jt.machine = cia402::DriveStateMachine(jt.cfg.timeouts);
            jt.has_feedback = false;
          }
        }
        taken = true;
      }
      break;
    }
    case canopen::CobFunction::emcy:
      taken = emcy_.on_frame(f, now_ns_) == canopen::FrameStatus::ok;
      break;
    case canopen::CobFunction::sdo_response:
      taken = sdo_.on_frame(f, now_ns_) == canopen::FrameStatus::ok;
      break;
    default:
      break;
  }
  if (!taken) {
    ++br.unexpected;  // malformed, or an answer nobody asked for: never remembered as "seen"
    return;
  }
  seen.valid = true;
  seen.fd = f.fd;
  seen.len = f.len <= can::fd_max_len ? f.len : can::fd_max_len;
  std::memcpy(seen.data.data(), f.data.data(), seen.len);
}

// ----------------------------------------------------------------- estimate

void PandaController::estimate() {
  for (int j = 0; j < joint_count; ++j) {
    Joint& jt = joints_[j];
    if (jt.feedback.has_status_position) {
      q_(j) = jt.feedback.position_rad;
      jt.machine.on_statusword(jt.feedback.statusword, now_ns_);
    }
    if (jt.feedback.has_velocity_torque) qd_(j) = jt.feedback.velocity_rad_s;
    if (phase_ == Phase::running && !jt.feedback.has_status_position)
      ++report_.buses[jt.bus].feedback_missing;
  }
}

// --------------------------------------------------------------- supervise

void PandaController::supervise_pre() {
  if (phase_ == Phase::idle) return;
  inputs_.now_ns = now_ns_;
  inputs_.bus_off = false;
  for (std::size_t b = 0; b < bus_count_; ++b)
    inputs_.bus_off = inputs_.bus_off || buses_[b]->state() == can::BusState::bus_off;
  for (int j = 0; j < joint_count; ++j) {
    const Joint& jt = joints_[j];
    inputs_.position[j] = q_(j);
    inputs_.velocity[j] = qd_(j);
    inputs_.torque[j] = jt.feedback.torque_Nm;
    inputs_.feedback_stamp_ns[j] = jt.has_feedback ? jt.feedback.received_ns : 0;
    inputs_.heartbeat_stamp_ns[j] = jt.heartbeat_ns;
    const cia402::DriveState s = jt.machine.drive_state();
    inputs_.drive_enabled[j] = jt.has_feedback && s == cia402::DriveState::operation_enabled;
    inputs_.drive_fault[j] =
        jt.has_feedback && (s == cia402::DriveState::fault || s == cia402::DriveState::fault_reaction_active);
    const canopen::EmcyRecord* e = emcy_.record(jt.cfg.node_id);
    inputs_.emergency[j] = e != nullptr && e->active;
  }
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
      if (first.reason == supervisor::Reason::emergency_message && first.joint >= 0 &&
          first.joint < joint_count)
        if (const canopen::EmcyRecord* e =
                emcy_.record(joints_[static_cast<std::size_t>(first.joint)].cfg.node_id))
          report_.supervisor_emcy_code = e->latest.error_code;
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
  report_.outcome = Outcome::startup_failed;
  emit(EventKind::startup_failed, -1);
  // Before NMT start nothing can be enabled: keep it so (disable voltage).
  // During enabling some drives may already hold the arm: quick stop them
  // (a drive that is not enabled takes the quick stop as switch-on disabled),
  // never drop their power stage while they carry the arm.
  for (Joint& jt : joints_) {
    jt.machine.clear();
    if (nmt_started_)
      jt.machine.request_quick_stop(now_ns_);
    else
      jt.machine.request_disable(now_ns_);
  }
  supervisor_.request_stop();
  report_.end_ns = now_ns_;
  set_phase(Phase::finished);
  emit(EventKind::finished);
}

void PandaController::begin_quick_stop() {
  for (Joint& jt : joints_) jt.machine.request_quick_stop(now_ns_);
  set_phase(Phase::quick_stopping);
}

void PandaController::begin_target(int index) {
  // A target no motion can reach is given up at once, the arm left where it is, and the next
  // one taken (a loop, not recursion: every target of the tour may be refused).
  for (; static_cast<std::size_t>(index) < target_count_; ++index) {
    target_index_ = index;
    target_start_ns_ = now_ns_;
    target_reached_ = false;
    TargetResult& r = report_.targets[static_cast<std::size_t>(index)];
    const panda::CubbyGoal& goal = targets_[static_cast<std::size_t>(index)].goal;
    r.refusal = refusal_of(model_->scene, goal, options_.reached_distance_m);
    if (r.refusal == TargetRefusal::none) {
      r.outcome = TargetOutcome::active;
      r.min_clearance_m = Scalar(1e9);
      generator_.set_goal(goal);
      emit(EventKind::target_started, index);
      return;
    }
    r.outcome = TargetOutcome::missed;
    r.final_error_m = std::numeric_limits<Scalar>::quiet_NaN();  // no distance to a refused goal
    ++report_.targets_missed;
    ++report_.targets_refused;
    emit(EventKind::target_missed, index);
  }
  end_tour();
}

void PandaController::end_tour() {
  target_index_ = -1;
  if (options_.stop_after_last_target) {
    if (report_.outcome == Outcome::none) report_.outcome = Outcome::completed;
    supervisor_.request_stop();
    set_phase(Phase::stopping);
  }
}

void PandaController::finish_target(TargetOutcome outcome) {
  TargetResult& r = report_.targets[static_cast<std::size_t>(target_index_)];
  r.outcome = outcome;
  if (outcome == TargetOutcome::missed) {
    r.time_s = ns_to_s(age(now_ns_, target_start_ns_));
    r.final_error_m = generator_.goal_error();
    ++report_.targets_missed;
    emit(EventKind::target_missed, target_index_);
  }
  begin_target(target_index_ + 1);
}

void PandaController::track_target() {
  const panda::CubbyFabricData& d = generator_.fabric();
  const Vec<3> x = d.end_effector.x;
  const Scalar clearance = d.min_clearance_m;
  if (report_.motion_cycles == 1 || clearance < report_.min_clearance_m) report_.min_clearance_m = clearance;
  if (target_index_ < 0) return;
  TargetResult& r = report_.targets[static_cast<std::size_t>(target_index_)];
  r.min_clearance_m = std::fmin(r.min_clearance_m, clearance);
  if (have_last_end_effector_) r.path_length_m += (x - last_end_effector_).norm();
  last_end_effector_ = x;
  have_last_end_effector_ = true;
  const Scalar error = generator_.goal_error();
  const Scalar speed = d.end_effector.xd.norm();
  if (!target_reached_) {
    if (error < options_.reached_distance_m && speed < options_.reached_speed_m_s) {
      target_reached_ = true;
      target_reached_ns_ = now_ns_;
      r.time_s = ns_to_s(age(now_ns_, target_start_ns_));
      r.final_error_m = error;
      r.outcome = TargetOutcome::reached;
      ++report_.targets_reached;
      emit(EventKind::target_reached, target_index_);
    } else if (age(now_ns_, target_start_ns_) > options_.target_time_limit_ns) {
      finish_target(TargetOutcome::missed);
    }
  } else if (age(now_ns_, target_reached_ns_) >= options_.dwell_ns) {
    finish_target(TargetOutcome::reached);
  }
}

bool PandaController::step_startup_writes(int j) {
  Joint& jt = joints_[j];
  can::Frame out;
  if (jt.startup.step(sdo_, now_ns_, out) == canopen::SdoSequenceStatus::send) queue(jt.bus, out);
  if (jt.startup.status() != canopen::SdoSequenceStatus::failed) return true;
  StartupFailure f;
  f.error = jt.startup.rebooted()    ? StartupError::rebooted_while_configuring
            : jt.startup.timed_out() ? StartupError::sdo_write_unanswered
                                     : StartupError::sdo_write_failed;
  f.attempts = jt.startup.rebooted() ? static_cast<std::uint8_t>(1 + jt.startup.reconfigurations())
                                     : jt.startup.failed_attempts();
  f.joint = j;
  f.node = jt.cfg.node_id;
  f.bus = jt.bus;
  const cia402::StartupWrites w = cia402::make_startup_writes(jt.cfg);
  if (jt.startup.failed_write() < w.count) f.object = w.writes[jt.startup.failed_write()].address;
  f.abort_code = jt.startup.abort_code();
  fail_startup(f);
  return false;
}

void PandaController::compute() {
  if (phase_ == Phase::idle || phase_ == Phase::finished) return;

  if (stop_requested_ && !stop_handled_) {
    stop_handled_ = true;
    emit(EventKind::stop_requested);
    if (report_.outcome == Outcome::none) report_.outcome = Outcome::stopped_on_request;
    switch (phase_) {
      case Phase::booting:
      case Phase::configuring:
        // Nothing enabled yet: keep it so, and finish.
        for (Joint& jt : joints_) jt.machine.request_disable(now_ns_);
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

  switch (phase_) {
    case Phase::booting: {
      const canopen::BootUpStatus s = boot_.step(now_ns_, [this](std::uint8_t node, const can::Frame& f) {
        if (node == canopen::nmt_all_nodes)
          queue_all(f);
        else
          queue(joints_[static_cast<std::size_t>(joint_of_node_[node])].bus, f);
      });
      if (s == canopen::BootUpStatus::failed) {
        StartupFailure f;
        f.error = StartupError::no_boot_up;
        f.node = boot_.failed_node();
        f.joint = joint_of_node_[f.node];
        f.bus = joints_[static_cast<std::size_t>(f.joint)].bus;
        f.attempts = boot_.failed_attempts();
        fail_startup(f);
        return;
      }
      if (s != canopen::BootUpStatus::done) break;
      for (Joint& jt : joints_)
        jt.startup = canopen::SdoSequence<cia402::startup_write_capacity>(
            jt.cfg.node_id, cia402::make_startup_writes(jt.cfg), options_.sdo_timeout_ns,
            options_.sdo_max_retries, options_.sdo_max_reconfigurations);
      set_phase(Phase::configuring);
      // The first start-up writes go out in this same cycle: no cycle is lost between the phases.
    }
      [[fallthrough]];
    case Phase::configuring: {
      bool all_done = true;
      for (int j = 0; j < joint_count; ++j) {
        Joint& jt = joints_[j];
        if (!step_startup_writes(j)) return;
        all_done = all_done && jt.startup.status() == canopen::SdoSequenceStatus::done;
      }
      if (all_done) {
        queue_all(canopen::encode_nmt(canopen::NmtCommand::start_remote_node, canopen::nmt_all_nodes));
        nmt_started_ = true;
        for (Joint& jt : joints_) jt.machine.request_enable(now_ns_);
        set_phase(Phase::enabling);
      }
      break;
    }
    case Phase::enabling: {
      bool all_reached = true;
      for (int j = 0; j < joint_count; ++j) {
        Joint& jt = joints_[j];
        if (jt.reconfiguring) {
          // Rebooted after the NMT start (see dispatch): its writes again, then its own NMT start
          // and enable; the others hold meanwhile and the supervisor is not asked before it is back.
          if (!step_startup_writes(j)) return;
          all_reached = false;
          if (jt.startup.status() != canopen::SdoSequenceStatus::done) continue;
          queue(jt.bus, canopen::encode_nmt(canopen::NmtCommand::start_remote_node, jt.cfg.node_id));
          jt.machine.request_enable(now_ns_);
          jt.reconfiguring = false;
          continue;
        }
        if (cia402::is_failure(jt.machine.status())) {
          StartupFailure f;
          f.error = StartupError::enable_failed;
          f.joint = j;
          f.node = jt.cfg.node_id;
          f.bus = jt.bus;
          f.drive_status = jt.machine.status();
          fail_startup(f);
          return;
        }
        all_reached = all_reached && jt.machine.status() == cia402::DriveMachineStatus::reached;
      }
      if (all_reached && !supervisor_enable_requested_) {
        // The supervisor is asked only now: until every drive is enabled its
        // checks (stale feedback, drive fault during a start-up fault reset)
        // would rightly fault the enabling.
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
      }
      if (supervisor_.state() == supervisor::State::running) {
        report_.running_ns = now_ns_;
        generator_.reset(q_);                                      // from the measured configuration, at rest
        for (int j = 0; j < joint_count; ++j) prev_q_[j] = q_(j);  // the limit ratios start there too
        prev_v_ = {};
        prev_a_ = {};
        set_phase(Phase::running);
        if (target_count_ > 0) begin_target(0);
      } else if (supervisor_enable_requested_ && supervisor_.state() != supervisor::State::enabling) {
        StartupFailure f;
        f.error = StartupError::supervisor_refused;
        f.supervisor_reason = supervisor_.first_fault().reason;
        f.joint = supervisor_.first_fault().joint;
        fail_startup(f);
        return;
      }
      break;
    }
    default:
      break;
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
      track_target();
    }
  }
  if (phase_ == Phase::stopping) {
    const supervisor::State s = supervisor_.state();
    if (s == supervisor::State::stopped || s == supervisor::State::fault || supervisor_.quick_stopped())
      begin_quick_stop();
  }
  if (phase_ == Phase::quick_stopping) {
    bool all = true;
    for (const Joint& jt : joints_) {
      const cia402::DriveMachineStatus st = jt.machine.status();
      all = all && (st == cia402::DriveMachineStatus::reached || cia402::is_failure(st));
    }
    if (all) {
      report_.end_ns = now_ns_;
      set_phase(Phase::finished);
      emit(EventKind::finished);
    }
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
}

void PandaController::transmit() {
  if (phase_ == Phase::idle || !buses_valid_) return;
  // Set-up frames first (NMT, SDO), in the order they were queued.
  for (std::size_t b = 0; b < bus_count_; ++b) {
    for (std::size_t i = 0; i < tx_[b].count; ++i) send(b, tx_[b].frames[i]);
    tx_[b].count = 0;
  }
  // RPDOs once the drives are (being) started; before that they would be ignored (pre-operational).
  const bool cyclic = phase_ == Phase::enabling || phase_ == Phase::running || phase_ == Phase::stopping ||
                      phase_ == Phase::quick_stopping || (phase_ == Phase::finished && nmt_started_);
  if (!cyclic) return;
  const bool positioned = output_.mode == supervisor::DriveMode::hold ||
                          output_.mode == supervisor::DriveMode::follow ||
                          output_.mode == supervisor::DriveMode::decelerate;
  for (int j = 0; j < joint_count; ++j) {
    Joint& jt = joints_[j];
    // A drive not (yet) under the supervisor's command holds where it is.
    const Scalar target = positioned ? output_.position[j] : q_(j);
    const std::uint16_t cw = jt.machine.controlword(now_ns_);
    // The counter of the SYNC that applies it (sent at the end of this cycle): 0 without a counter.
    const std::uint8_t for_sync = sync_producer_.upcoming();
    can::Frame f;
    if (cia402::encode_command(jt.cfg, cw, target, for_sync, f) != cia402::ScaleStatus::ok) {
      ++report_.encode_errors;
      if (cia402::encode_command(jt.cfg, cia402::controlword::quick_stop, sent_position_[j], for_sync, f) !=
          cia402::ScaleStatus::ok)
        continue;
    } else {
      sent_position_[j] = target;
    }
    send(jt.bus, f);
  }
  // Limit ratios of what went out, while the supervisor commands motion or
  // its stop, by backward differences from rest (as the supervisor judges them).
  // (In the drives' quick stop the position target is ignored: not judged.)
  const supervisor::State ss = supervisor_.state();
  if ((ss == supervisor::State::running || ss == supervisor::State::stopping) && positioned) {
    const supervisor::JointLimits<joint_count>& l = supervisor_.limits();
    const Scalar dt = ns_to_s(options_.period_ns);
    for (int j = 0; j < joint_count; ++j) {
      const Scalar v = (sent_position_[j] - prev_q_[j]) / dt;
      const Scalar a = (v - prev_v_[j]) / dt;
      const Scalar jerk = (a - prev_a_[j]) / dt;
      report_.max_velocity_ratio = std::fmax(report_.max_velocity_ratio, std::fabs(v) / l.velocity_max[j]);
      report_.max_acceleration_ratio =
          std::fmax(report_.max_acceleration_ratio, std::fabs(a) / l.acceleration_max[j]);
      if (std::fabs(jerk) / l.jerk_max[j] > report_.max_jerk_ratio) {
        report_.max_jerk_ratio = std::fabs(jerk) / l.jerk_max[j];
        report_.max_jerk_joint = j;
        report_.max_jerk_ns = now_ns_;
        report_.max_jerk_phase = phase_;
      }
      prev_q_[j] = sent_position_[j];
      prev_v_[j] = v;
      prev_a_[j] = a;
    }
  } else {
    // Running begins at the measured position, at rest (as the supervisor's differences do).
    for (int j = 0; j < joint_count; ++j) prev_q_[j] = q_(j);
    prev_v_ = {};
    prev_a_ = {};
  }
}

void PandaController::sync() {
  if (phase_ == Phase::idle || !buses_valid_) return;
  // SYNC last (CiA 301 synchronous PDOs): the drives apply this cycle's RPDOs
  // and sample the feedback the next cycle reads.
  const can::Frame s = sync_producer_.next();
  for (std::size_t b = 0; b < bus_count_; ++b) send(b, s);
}

const ControllerReport& PandaController::report() {
  for (std::size_t b = 0; b < bus_count_; ++b) {
    if (buses_[b] == nullptr) continue;
    report_.buses[b].counters = buses_[b]->counters();
    report_.buses[b].state = buses_[b]->state();
  }
  bool all_quick = true;
  for (int j = 0; j < joint_count; ++j) {
    const cia402::DriveState s = joints_[j].machine.drive_state();
    report_.drive_states[j] = s;
    // Quick stop active, or never enabled (a stop during bring-up leaves it so).
    all_quick = all_quick && (s == cia402::DriveState::quick_stop_active ||
                              (report_.running_ns == 0 && s != cia402::DriveState::operation_enabled));
  }
  report_.drives_quick_stopped = all_quick;
  report_.nmt_retries = boot_.retries();
  report_.sdo_retries = sdo_.retries();
  report_.sdo_stale_responses = sdo_.stale_responses();
  report_.sdo_reconfigurations = 0;
  for (const Joint& jt : joints_) report_.sdo_reconfigurations += jt.startup.reconfigurations();
  report_.supervisor_state = supervisor_.state();
  report_.phase = phase_;
  return report_;
}

}  // namespace loom::controller
