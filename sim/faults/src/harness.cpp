#include "loom/sim/faults/harness.hpp"

#include <cmath>
#include <cstring>
#include <string>

namespace loom::sim::faults {

HarnessConfig default_harness_config(const panda::CubbyFabricModel& model) {
  HarnessConfig c;
  c.controller.target_time_limit_ns = 8'000'000'000ull;
  c.controller.dwell_ns = 100'000'000;
  c.buses = controller::panda_default_config();
  c.arm.buses = c.buses;
  // The arm's time advances every cycle whether or not a SYNC arrived (the
  // harness calls it once per controller cycle, so with every SYNC delivered
  // this is the lockstep exchange): a lost SYNC must not freeze the physics,
  // and the drives' SYNC watchdogs must see the silence.
  c.arm.timing = sim::arm::TimingMode::free_running;
  for (int j = 0; j < panda::dof; ++j) c.arm.q0(j) = model.default_configurations[2](j);  // hand in front
  return c;
}

namespace {
HarnessObserver* installed_observer = nullptr;
}

HarnessObserver* observe_harnesses(HarnessObserver* observer) {
  HarnessObserver* before = installed_observer;
  installed_observer = observer;
  return before;
}

FaultHarness::FaultHarness(const panda::CubbyFabricModel& model, const HarnessConfig& config,
                           std::span<const controller::Target> targets)
    : model_(&model),
      config_(config),
      scene_(scene_from_cubbies(model.scene)),
      checker_(controller::panda_joint_limits(), Scalar(config.controller.period_ns) * Scalar(1e-9)),
      observer_(installed_observer) {
  target_count_ = targets.size() < targets_.size() ? targets.size() : targets_.size();
  for (std::size_t i = 0; i < target_count_; ++i) targets_[i] = targets[i];
  bus_count_ =
      config_.buses.bus_count < controller::max_buses ? config_.buses.bus_count : controller::max_buses;
  for (std::size_t b = 0; b < bus_count_; ++b) {
    can::VirtualBusConfig c = config_.virtual_bus;
    c.rates.nominal_bps = config_.buses.buses[b].bitrate;
    c.rates.data_bps =
        config_.buses.buses[b].fd ? config_.buses.buses[b].data_bitrate : config_.buses.buses[b].bitrate;
    c.fd = config_.buses.buses[b].fd || config_.fd_capable_buses;
    buses_[b] = std::make_unique<FaultBus>(c);
    controller_ports_[b] = &buses_[b]->node(controller_node);
    drive_ports_[b] = &buses_[b]->node(drive_node);
  }
  config_.arm.buses = config_.buses;
  arm_ = std::make_unique<sim::arm::SimulatedArm>(config_.arm,
                                             std::span<can::Bus* const>(drive_ports_.data(), bus_count_));
  arm_->set_scene(scene_);
  controller_.emplace(std::span<can::Bus* const>(controller_ports_.data(), bus_count_), *model_,
                      config_.controller, config_.buses);
  // Cannot fail: a new controller is idle, and target_count_ is at most max_targets.
  (void)controller_->set_targets(std::span<const controller::Target>(targets_.data(), target_count_));
  if (observer_ != nullptr) observer_->on_created(*this);
}

controller::StartupError FaultHarness::start() {
  arm_->power_on();
  const std::uint64_t half = config_.controller.period_ns / 2;
  for (std::size_t b = 0; b < bus_count_; ++b) buses_[b]->advance_to(half);
  now_ns_ = half;
  starts_ = 1;
  return controller_->start(now_ns_);
}

void FaultHarness::restart_controller() {
  controller_.reset();
  // A new process opens new sockets: what the old one left unread is gone.
  std::array<can::Frame, 64> drain{};
  for (std::size_t b = 0; b < bus_count_; ++b)
    while (buses_[b]->node(controller_node).receive(drain) > 0) {
    }
  controller_.emplace(std::span<can::Bus* const>(controller_ports_.data(), bus_count_), *model_,
                      config_.controller, config_.buses);
  // Cannot fail: a new controller is idle, and target_count_ is at most max_targets.
  (void)controller_->set_targets(std::span<const controller::Target>(targets_.data(), target_count_));
  // A refused start finishes the controller, and its report (which the checks read) says why.
  (void)controller_->start(now_ns_);
  checker_.restart_stretch();
  ++starts_;
}

void FaultHarness::step() {
  if (hook_ != nullptr) hook_(*this, HookPoint::cycle_start, cycles_, hook_user_);
  if (controller_) controller_->cycle(now_ns_);
  const std::uint64_t end = now_ns_ + config_.controller.period_ns;
  for (std::size_t b = 0; b < bus_count_; ++b) buses_[b]->run_until_idle(end);
  if (!paused_) arm_->step_cycle();
  if (hook_ != nullptr) hook_(*this, HookPoint::after_drives, cycles_, hook_user_);
  for (std::size_t b = 0; b < bus_count_; ++b) buses_[b]->advance_to(end);
  now_ns_ = end;
  ++cycles_;
  check_invariants();
  if (observer_ != nullptr) observer_->on_step(*this);
}

std::uint64_t FaultHarness::run(std::uint64_t max_cycles) {
  std::uint64_t n = 0;
  while (n < max_cycles && controller_ && !controller_->finished()) {
    step();
    ++n;
  }
  return n;
}

bool FaultHarness::run_until_running(std::uint64_t max_cycles) {
  for (std::uint64_t n = 0; n < max_cycles; ++n) {
    if (!controller_ || controller_->finished()) return false;
    if (controller_->phase() == controller::Phase::running) return true;
    step();
  }
  return controller_ && controller_->phase() == controller::Phase::running;
}

can::FaultCounters FaultHarness::injected() const {
  can::FaultCounters sum;
  for (std::size_t b = 0; b < bus_count_; ++b) {
    const can::FaultCounters c = buses_[b]->fault_counters();
    sum.dropped += c.dropped;
    sum.delayed += c.delayed;
    sum.duplicated += c.duplicated;
    sum.corrupted += c.corrupted;
    sum.error_frames += c.error_frames;
    sum.bus_offs += c.bus_offs;
  }
  return sum;
}

void FaultHarness::set_bus_faults(const can::FaultConfig& faults) {
  for (std::size_t b = 0; b < bus_count_; ++b) {
    can::FaultConfig f = faults;
    f.seed = faults.seed + b;
    buses_[b]->set_faults(f);
  }
}

void FaultHarness::check_invariants() {
  // The true arm.
  const auto& st = arm_->state();
  InvariantChecker::Joints q{}, qd{};
  for (int j = 0; j < controller::joint_count; ++j) {
    q[j] = st.q(j);
    qd[j] = st.qd(j);
  }
  checker_.observe_arm(q, qd);
  if (const sim::scene::ContactMonitor* m = arm_->contacts()) checker_.observe_contacts(m->events().size(), m->max_depth());
  // What the controller transmitted, judged as the supervisor judges it.
  bool judged = false;
  InvariantChecker::Joints sent{}, measured{};
  if (controller_) {
    const controller::PandaController& c = *controller_;
    for (auto r = static_cast<unsigned>(supervisor::first_fault_reason);
         r <= static_cast<unsigned>(supervisor::last_fault_reason); ++r)
      if (c.supervisor().latched().has(static_cast<supervisor::Reason>(r)))
        latched_ever_.add(static_cast<supervisor::Reason>(r));
    // What went out at this cycle's start, judged when the controller's own meter judges it
    // (computed the cycle before, while the supervisor commanded motion or its stop).
    judged = c.sent_position_judged();
    for (int j = 0; j < controller::joint_count; ++j) {
      sent[j] = c.sent_position()[j];
      measured[j] = c.measured_position()(j);
    }
    if (judged) {
      const auto mix = [this](std::uint64_t v) {
        for (int k = 0; k < 8; ++k) {
          command_hash_ ^= (v >> (8 * k)) & 0xFF;
          command_hash_ *= 1099511628211ull;  // FNV-1a 64-bit prime
        }
      };
      mix(cycles_);
      for (int j = 0; j < controller::joint_count; ++j) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &sent[j], sizeof(Scalar) < sizeof(bits) ? sizeof(Scalar) : sizeof(bits));
        mix(bits);
      }
    }
  }
  // The set-points that went out this cycle were computed from the position measured the cycle before.
  checker_.observe_command(judged, sent, measured, measured_before_, now_ns_);
  measured_before_ = measured;
  checker_.end_cycle();
}

}  // namespace loom::sim::faults
