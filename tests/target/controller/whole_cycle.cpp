// The whole-cycle run of whole_cycle.hpp.
#include "whole_cycle.hpp"

namespace loom::firmware {

namespace {
constexpr std::uint64_t fnv_prime = 1099511628211ull;
void mix(std::uint64_t& h, std::uint8_t byte) {
  h ^= byte;
  h *= fnv_prime;
}

panda::CubbyFabricModel make_model() {
  return panda::make_cubby_fabric_model({}, panda::CubbyFabricParams{});  // 0.6 m/s, the default
}

controller::ControllerOptions options() {
  controller::ControllerOptions o;
  o.dwell_ns = 100'000'000;
  o.target_time_limit_ns = 8'000'000'000ull;
  return o;
}

test::IdealDrivesConfig drive_config(const panda::CubbyFabricModel& m) {
  test::IdealDrivesConfig c;
  for (int j = 0; j < 7; ++j) c.q0[static_cast<std::size_t>(j)] = m.default_configurations[2](j);  // hand in front
  return c;
}
}  // namespace

const char* WholeCycleRun::phase_name(int phase) {
  static const char* const names[phase_count] = {"receive",       "transmit", "sync",          "estimate",
                                                 "supervise_pre", "compute",  "supervise_post"};
  return phase >= 0 && phase < phase_count ? names[phase] : "?";
}

const controller::BusConfig& WholeCycleRun::plan() {
  static const controller::BusConfig config = controller::panda_default_config();
  return config;
}

std::size_t WholeCycleRun::RecordingPort::receive(std::span<can::Frame> out) {
  const std::uint64_t t0 = clock_ != nullptr ? clock_() : 0;
  const std::size_t n = port_->receive(out);
  if (clock_ != nullptr) *ticks_ += clock_() - t0;
  return n;
}

can::SendResult WholeCycleRun::RecordingPort::send(const can::Frame& frame) {
  const std::uint64_t t0 = clock_ != nullptr ? clock_() : 0;
  if (record_ != nullptr) {
    ControllerCycleRecord& r = *record_;
    can::Frame f = frame;
    // RPDO1 of node n (0x200 + n; the plan's nodes are joints 1..7): controlword, then the
    // 32-bit CSP target at bytes 2..5, recorded as a number and left out of the hash.
    if (!f.extended && f.id > 0x200 && f.id <= 0x207 && f.len >= 6) {
      const std::size_t j = f.id - 0x201;
      r.target_counts[j] = static_cast<std::int32_t>(static_cast<std::uint32_t>(f.data[2]) |
                                                     static_cast<std::uint32_t>(f.data[3]) << 8 |
                                                     static_cast<std::uint32_t>(f.data[4]) << 16 |
                                                     static_cast<std::uint32_t>(f.data[5]) << 24);
      for (std::size_t k = 2; k < 6; ++k) f.data[k] = 0;
    }
    std::uint64_t& h = r.frames_hash;
    mix(h, bus_);
    for (int k = 0; k < 4; ++k) mix(h, static_cast<std::uint8_t>(f.id >> (8 * k)));
    mix(h, static_cast<std::uint8_t>((f.extended ? 1 : 0) | (f.rtr ? 2 : 0) | (f.fd ? 4 : 0) | (f.brs ? 8 : 0)));
    mix(h, f.len);
    for (std::size_t k = 0; k < f.len && k < f.data.size(); ++k) mix(h, f.data[k]);
    ++r.frames_sent;
  }
  const can::SendResult result = port_->send(frame);
  if (clock_ != nullptr) *ticks_ += clock_() - t0;
  return result;
}

WholeCycleRun::WholeCycleRun()
    : controller_ports_{&ports_[0], &ports_[1]},
      drive_ports_{&buses_[0].node(1), &buses_[1].node(1)},
      model_(make_model()),
      controller_(std::span<can::Bus* const>(controller_ports_.data(), 2), model_, options(), plan()),
      drives_(drive_config(model_), std::span<can::Bus* const>(drive_ports_.data(), 2)) {
  ports_[0].attach(&buses_[0].node(0), 0);
  ports_[1].attach(&buses_[1].node(0), 1);
  controller::Target t;
  (void)controller::make_cubby_target(model_.scene, "front-mid-left", t);
  (void)controller_.set_targets(std::span<const controller::Target>(&t, 1));
}

controller::StartupError WholeCycleRun::start() {
  drives_.power_on();
  const std::uint64_t half = options().period_ns / 2;
  for (Bus& b : buses_) b.advance_to(half);
  now_ns_ = half;
  return controller_.start(now_ns_);
}

void WholeCycleRun::step(ControllerCycleRecord& record, PhaseHook hook, void* user) {
  record = ControllerCycleRecord{};
  record.frames_hash = 1469598103934665603ull;  // FNV-1a offset basis
  for (RecordingPort& p : ports_) p.begin(&record);
  loom_firmware_controller_cycle(controller_, now_ns_, hook, user);
  for (RecordingPort& p : ports_) p.begin(nullptr);
  record.phase = static_cast<std::uint16_t>(controller_.phase());
  const std::uint64_t end = now_ns_ + options().period_ns;
  for (Bus& b : buses_) b.run_until_idle(end);
  drives_.step_cycle();
  for (Bus& b : buses_) b.advance_to(end);
  now_ns_ = end;
}

}  // namespace loom::firmware

extern "C" void loom_firmware_controller_cycle(loom::controller::PandaController& c, std::uint64_t now_ns,
                                               loom::firmware::WholeCycleRun::PhaseHook hook, void* user) {
  if (hook != nullptr) hook(user, 0);
  c.receive(now_ns);
  if (hook != nullptr) hook(user, 1);
  c.transmit();
  if (hook != nullptr) hook(user, 2);
  c.sync();
  if (hook != nullptr) hook(user, 3);
  c.estimate();
  if (hook != nullptr) hook(user, 4);
  c.supervise_pre();
  if (hook != nullptr) hook(user, 5);
  c.compute();
  if (hook != nullptr) hook(user, 6);
  c.supervise_post();
  if (hook != nullptr) hook(user, 7);
}
