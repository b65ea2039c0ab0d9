#include "loom/sim/arm/simulated_arm.hpp"

#include <cmath>

namespace loom::sim::arm {

using drives::VirtualDriveConfig;
using drives::VirtualMitConfig;
using scene::ContactMonitor;
using scene::Scene;

// Decorator dropping a seeded fraction of the frames the drives send (fault injection).
class SimulatedArm::LossyBus final : public can::Bus {
 public:
  LossyBus(can::Bus& inner, SimulatedArm& arm) : inner_(inner), arm_(arm) {}
  can::SendResult send(const can::Frame& f) override {
    if (arm_.lose_frame()) return can::SendResult::sent;  // "sent", then lost on the wire
    return inner_.send(f);
  }
  std::size_t receive(std::span<can::Frame> out) override { return inner_.receive(out); }
  can::BusState state() const override { return inner_.state(); }
  can::BusCounters counters() const override { return inner_.counters(); }
  bool fd_enabled() const override { return inner_.fd_enabled(); }

 private:
  can::Bus& inner_;
  SimulatedArm& arm_;
};

SimulatedArm::SimulatedArm(const SimulatedArmConfig& config, std::span<can::Bus* const> buses)
    : config_(config), model_(dynamics::make_model(config.model)) {
  for (std::size_t i = 0; i < buses.size() && i < buses_.size(); ++i) buses_[i] = buses[i];
  state_.q = config.q0;
  state_.qd = config.qd0;
  rng_ = config.loss_seed ? config.loss_seed : 1;
  crba(model_, data_, state_.q);
  // The drives' limits are the Panda's joint limits (robots/panda PandaModel: dq_max, tau_max).
  const Scalar w = 2 * Scalar(3.141592653589793) * config.position_loop_hz;
  for (int j = 0; j < panda::dof; ++j) {
    VirtualDriveConfig dc;
    dc.drive = config.buses.joints[j].drive;
    dc.torque_limit_Nm = Scalar(loom::panda::PandaModel::tau_max_Nm[j]);
    dc.velocity_limit_rad_s = Scalar(loom::panda::PandaModel::qd_max_rad_s[j]);
    const Scalar m = data_.mass(j, j);
    // PID with a triple pole at -w on the joint's own inertia M_ii(q0).
    dc.kp_Nm_per_rad = 3 * m * w * w;
    dc.kd_Nms_per_rad = 3 * m * w;
    dc.ki_Nm_per_rad_s = m * w * w * w;
    drives_[j].configure(dc);
    const busplan::JointBusConfig& jc = config.buses.joints[j];
    VirtualMitConfig mc;
    mc.motor_id = jc.mit_motor_id;
    mc.reply_can_id = jc.mit_reply_can_id;
    mc.model = jc.mit_model;
    mit_[j].configure(mc);
  }
}

SimulatedArm::~SimulatedArm() {
  if (log_) std::fclose(log_);
}

bool SimulatedArm::open_log(const char* path) {
  if (log_) std::fclose(log_);
  log_ = std::fopen(path, "w");
  if (!log_) return false;
  std::fprintf(log_, "t_s");
  for (const char* p : {"q", "qd", "tau"})
    for (int j = 1; j <= 7; ++j) std::fprintf(log_, ",%s%d", p, j);
  std::fprintf(log_, "\n");
  return true;
}

void SimulatedArm::set_scene(const Scene& scene) {
  contacts_ = std::make_unique<ContactMonitor>(scene);
}

bool SimulatedArm::lose_frame() {
  if (config_.lost_frame_ppm == 0 || time_ns_ < config_.lost_frame_from_ns) return false;
  rng_ ^= rng_ << 13;  // xorshift64: deterministic for a seed
  rng_ ^= rng_ >> 7;
  rng_ ^= rng_ << 17;
  return rng_ % 1'000'000 < config_.lost_frame_ppm;
}

can::Bus& SimulatedArm::bus_of(int joint) const {
  return *buses_[config_.buses.joints[joint].bus];
}

void SimulatedArm::power_on() {
  for (int j = 0; j < panda::dof; ++j) {
    if (is_mit(j)) {
      mit_[j].power_on(time_ns_, state_.q[j]);
      continue;
    }
    LossyBus out(bus_of(j), *this);
    drives_[j].power_on(time_ns_, out, state_.q[j]);
  }
}

void SimulatedArm::receive_all(bool& synced_all) {
  std::array<can::Frame, 64> frames;
  for (std::size_t b = 0; b < config_.buses.bus_count; ++b) {
    if (!buses_[b]) continue;
    for (;;) {
      const std::size_t n = buses_[b]->receive(frames);
      for (std::size_t k = 0; k < n; ++k) {
        if (frames[k].id == 0x080 && !frames[k].extended) synced_[b] = true;
        for (int j = 0; j < panda::dof; ++j) {
          if (config_.buses.joints[j].bus != b) continue;
          LossyBus out(*buses_[b], *this);
          if (is_mit(j)) {
            if (mit_[j].on_frame(frames[k], time_ns_, out, state_.q[j], state_.qd[j])) addressed_[j] = true;
          } else {
            drives_[j].on_frame(frames[k], time_ns_, out, state_.q[j], state_.qd[j]);
          }
        }
      }
      if (n < frames.size()) break;
    }
  }
  // A bus of MIT actuators only is also ready once each of them got its frame.
  for (std::size_t b = 0; b < config_.buses.bus_count; ++b) {
    bool any = false, all_mit_addressed = true;
    for (int j = 0; j < panda::dof; ++j) {
      if (config_.buses.joints[j].bus != b) continue;
      any = true;
      if (!is_mit(j) || !addressed_[j]) all_mit_addressed = false;
    }
    if (any && all_mit_addressed) synced_[b] = true;
  }
  synced_all = true;
  for (std::size_t b = 0; b < config_.buses.bus_count; ++b)
    if (buses_[b] && !synced_[b]) synced_all = false;
}

void SimulatedArm::integrate_cycle_with_drives() {
  const Scalar h = Scalar(config_.buses.cycle_ns) * Scalar(1e-9) / Scalar(config_.substeps);
  const std::uint64_t h_ns = config_.buses.cycle_ns / static_cast<std::uint64_t>(config_.substeps);
  for (int s = 0; s < config_.substeps; ++s) {
    const std::uint64_t t = time_ns_ + static_cast<std::uint64_t>(s) * h_ns;
    for (int j = 0; j < panda::dof; ++j)
      tau_[j] = is_mit(j) ? mit_[j].torque(state_.q[j], state_.qd[j], t)
                          : drives_[j].torque(state_.q[j], state_.qd[j], t);
    integrate_step(model_, data_, state_, tau_, h, config_.method);
  }
  time_ns_ += config_.buses.cycle_ns;
  ++cycles_;
  for (int j = 0; j < panda::dof; ++j) {
    if (is_mit(j)) {
      mit_[j].update(time_ns_, state_.q[j]);
      continue;
    }
    LossyBus out(bus_of(j), *this);
    drives_[j].update(time_ns_, out, state_.q[j]);
  }
  if (contacts_) contacts_->check(model_, state_.q, time_ns_);
  if (log_) {
    std::fprintf(log_, "%.6f", Scalar(time_ns_) * 1e-9);
    for (const dynamics::JointVector* v : {&state_.q, &state_.qd, &tau_})
      for (int j = 0; j < 7; ++j) std::fprintf(log_, ",%.9g", (*v)[j]);
    std::fprintf(log_, "\n");
  }
}

bool SimulatedArm::step_cycle() {
  bool synced_all = false;
  receive_all(synced_all);
  if (config_.timing == TimingMode::lockstep && !synced_all) return false;
  synced_.fill(false);
  addressed_.fill(false);
  integrate_cycle_with_drives();
  return true;
}

}  // namespace loom::sim::arm
