#include "virtual_master.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "loom/platform/can/virtual_bus.hpp"
#include "loom/platform/canopen/emcy.hpp"
#include "loom/platform/canopen/nmt.hpp"
#include "loom/platform/canopen/sdo.hpp"
#include "loom/platform/canopen/sync.hpp"
#include "loom/platform/cia402/cyclic.hpp"
#include "loom/platform/cia402/startup.hpp"
#include "loom/platform/cia402/statusword.hpp"
#include "loom/platform/mit/mit.hpp"

namespace loom::sim::program {

using namespace arm;
using namespace drives;
namespace {

using InProcessBus = can::VirtualBus<2, 64, 512>;

/// Whether encode_command built a frame to send (ok or clamped; not for a non-finite set-point or a
/// drive configuration without valid scaling).
bool sendable(cia402::ScaleStatus s) {
  return s == cia402::ScaleStatus::ok || s == cia402::ScaleStatus::clamped;
}

const char* emcy_name(std::uint16_t code) {
  switch (code) {
    case emcy_code::following_error:
      return "following error";
    case emcy_code::over_torque:
      return "over-torque";
    case emcy_code::sync_lost:
      return "SYNC lost";
    case emcy_code::rpdo_timeout:
      return "RPDO timeout";
    case emcy_code::injected:
      return "injected fault";
    case emcy_code::pdo_length_short:
      return "RPDO shorter than its mapping";
    case emcy_code::pdo_length_exceeded:
      return "RPDO longer than its mapping";
    case emcy_code::sync_length:
      return "SYNC length does not match 0x1019";
    case 0:
      return "error reset";
    default:
      return "other";
  }
}

const char* short_name(cia402::DriveState s) {
  using cia402::DriveState;
  switch (s) {
    case DriveState::operation_enabled:
      return "enabled";
    case DriveState::quick_stop_active:
      return "quick-stop";
    case DriveState::fault:
    case DriveState::fault_reaction_active:
      return "fault";
    case DriveState::switched_on:
      return "switched-on";
    case DriveState::ready_to_switch_on:
      return "ready";
    default:
      return "disabled";
  }
}

// Writes every frame sent through it to a candump -L style log, stamped with simulated time.
class TracingBus final : public can::Bus {
 public:
  TracingBus(can::Bus& inner, const char* name, std::FILE* out, const std::unique_ptr<SimulatedArm>& arm)
      : inner_(inner), name_(name), out_(out), arm_(arm) {}
  can::SendResult send(const can::Frame& f) override {
    if (out_) {
      const std::uint64_t now_ns = arm_ ? arm_->time_ns() : 0;
      std::fprintf(out_, "(%llu.%06llu) %s %0*X#", static_cast<unsigned long long>(now_ns / 1'000'000'000ull),
                   static_cast<unsigned long long>((now_ns / 1000ull) % 1'000'000ull), name_,
                   f.extended ? 8 : 3, f.id);
      if (f.fd) std::fprintf(out_, "#%X", (f.brs ? 1 : 0) | (f.esi ? 2 : 0));
      for (int i = 0; i < f.len; ++i) std::fprintf(out_, "%02X", f.data[i]);
      std::fprintf(out_, "\n");
    }
    return inner_.send(f);
  }
  std::size_t receive(std::span<can::Frame> out) override { return inner_.receive(out); }
  can::BusState state() const override { return inner_.state(); }
  can::BusCounters counters() const override { return inner_.counters(); }
  bool fd_enabled() const override { return inner_.fd_enabled(); }

 private:
  can::Bus& inner_;
  const char* name_;
  std::FILE* out_;
  const std::unique_ptr<SimulatedArm>& arm_;
};

struct Feedback {
  Scalar q = 0, qd = 0, tau = 0;
  std::uint16_t statusword = 0;  ///< CiA 402
  bool seen = false;
};

class Runner {
 public:
  Runner(const SimulatedArmConfig& config, const VirtualRunOptions& options)
      : config_(config), options_(options), model_(dynamics::make_model(config.model)) {
    if (options.trace_path == "-")
      trace_ = stdout;
    else if (!options.trace_path.empty())
      trace_ = std::fopen(options.trace_path.c_str(), "w");
    can::VirtualBusConfig bc;
    bc.timed = false;  // ideal bus: the point is the protocol, not the wire timing
    bc.fd = true;
    std::vector<can::Bus*> arm_side;
    for (std::size_t b = 0; b < config.buses.bus_count; ++b) {
      buses_.push_back(std::make_unique<InProcessBus>(bc));
      master_.push_back(
          std::make_unique<TracingBus>(buses_[b]->node(0), config.buses.buses[b].name, trace_, arm_));
      arm_side_.push_back(
          std::make_unique<TracingBus>(buses_[b]->node(1), config.buses.buses[b].name, trace_, arm_));
      arm_side.push_back(arm_side_.back().get());
    }
    arm_ = std::make_unique<SimulatedArm>(config, arm_side);
  }
  ~Runner() {
    if (trace_ && trace_ != stdout) std::fclose(trace_);
  }
  bool trace_ok() const { return options_.trace_path.empty() || trace_; }
  SimulatedArm& arm() { return *arm_; }
  bool mit(int j) const { return config_.buses.joints[j].protocol == busplan::Protocol::mit; }
  can::Bus& master(int j) { return *master_[config_.buses.joints[j].bus]; }
  const cia402::DriveConfig& drive(int j) const { return config_.buses.joints[j].drive; }
  const mit::ModelRanges& ranges(int j) const { return mit::ranges(config_.buses.joints[j].mit_model); }
  /// CiA 402 frames (NMT, SYNC) only go to buses with CiA 402 drives: an MIT bus carries none.
  bool has_cia402(std::size_t bus) const {
    for (int j = 0; j < 7; ++j)
      if (config_.buses.joints[j].bus == bus && !mit(j)) return true;
    return false;
  }
  void sync_cia402_buses() {
    for (std::size_t b = 0; b < master_.size(); ++b)
      if (has_cia402(b)) master_[b]->send(canopen::encode_sync());
  }

  /// Deliver what the master sent, let the arm handle it and advance one cycle, deliver the answers.
  void cycle(const std::function<void(SimulatedArm&)>& after_cycle) {
    for (auto& b : buses_) b->run_until_idle();
    arm_->step_cycle();
    now_ = arm_->time_ns();
    for (auto& b : buses_) b->run_until_idle();
    receive();
    if (after_cycle) after_cycle(*arm_);
    report_watchdogs();
  }

  void receive() {
    std::array<can::Frame, 64> frames;
    for (std::size_t b = 0; b < buses_.size(); ++b)
      for (std::size_t n; (n = buses_[b]->node(0).receive(frames)) > 0;)
        for (std::size_t k = 0; k < n; ++k) handle(frames[k]);
  }

  void handle(const can::Frame& f) {
    canopen::EmcyMessage m;
    if (canopen::decode_emcy(f, m) == canopen::FrameStatus::ok) {
      ++emcys_;
      std::printf("EMCY     t = %.4f s  node %u  code 0x%04X (%s)\n", Scalar(now_) * 1e-9, m.node,
                  m.error_code, emcy_name(m.error_code));
      return;
    }
    for (int j = 0; j < 7; ++j) {
      if (mit(j)) {
        mit::Reply r;
        const busplan::JointBusConfig& jc = config_.buses.joints[j];
        if (mit::decode_reply(f, jc.mit_reply_can_id, jc.mit_motor_id, ranges(j), r) ==
            mit::FrameStatus::ok) {
          feedback_[j] = {r.position_rad, r.velocity_rad_s, r.torque_Nm, 0, true};
          return;
        }
        continue;
      }
      cia402::JointFeedback fb;
      fb.statusword = feedback_[j].statusword;
      if (cia402::decode_feedback(drive(j), f, now_, fb) == canopen::FrameStatus::ok) {
        if (fb.has_status_position) {
          feedback_[j].statusword = fb.statusword;
          feedback_[j].q = fb.position_rad;
          feedback_[j].seen = true;
        }
        if (fb.has_velocity_torque) {
          feedback_[j].qd = fb.velocity_rad_s;
          feedback_[j].tau = fb.torque_Nm;
        }
        return;
      }
      canopen::SdoResponse r;
      if (canopen::decode_sdo_response(f, drive(j).node_id, r) == canopen::FrameStatus::ok) {
        sdo_ok_[j] = r.kind == canopen::SdoResponseKind::download_ack;
        if (r.kind == canopen::SdoResponseKind::abort)
          std::fprintf(stderr, "loom-sim: node %u aborted SDO 0x%04X:%u with 0x%08X\n", drive(j).node_id,
                       r.address.index, r.address.sub, r.value);
        return;
      }
    }
  }

  void report_watchdogs() {
    for (int j = 0; j < 7; ++j) {
      if (!mit(j)) continue;
      const VirtualMitActuator& a = arm_->mit_actuator(j);
      if (a.watchdog_trips() != trips_[j]) {
        trips_[j] = a.watchdog_trips();
        std::printf("WATCHDOG t = %.4f s  joint %d (motor %u): no command for %.0f ms -> %s\n",
                    Scalar(a.watchdog_fired_ns()) * 1e-9, j + 1, a.motor_id(),
                    Scalar(a.config().command_timeout_ns) * 1e-6,
                    a.config().timeout_kd_Nms_per_rad > 0 ? "damping" : "zero torque");
      }
    }
  }

  /// CiA 402 start-up: the cia402 SDO writes to every drive (in parallel, one per cycle), NMT start.
  bool configure_cia402(const std::function<void(SimulatedArm&)>& after_cycle) {
    std::array<cia402::StartupWrites, 7> writes;
    std::size_t most = 0;
    for (int j = 0; j < 7; ++j)
      if (!mit(j)) {
        writes[j] = cia402::make_startup_writes(drive(j));
        most = std::max(most, writes[j].count);
      }
    for (std::size_t k = 0; k < most; ++k) {
      for (int j = 0; j < 7; ++j) {
        sdo_ok_[j] = true;
        if (mit(j) || k >= writes[j].count) continue;
        sdo_ok_[j] = false;
        const canopen::SdoWrite& w = writes[j].writes[k];
        master(j).send(canopen::encode_sdo_download_request(drive(j).node_id, w.address, w.value, w.size));
      }
      cycle(after_cycle);
      for (int j = 0; j < 7; ++j)
        if (!sdo_ok_[j]) {
          std::fprintf(stderr, "loom-sim: drive %d did not confirm start-up write %zu\n", j + 1, k + 1);
          return false;
        }
    }
    for (std::size_t b = 0; b < master_.size(); ++b)
      if (has_cia402(b)) master_[b]->send(canopen::encode_nmt(canopen::NmtCommand::start_remote_node, 0));
    cycle(after_cycle);
    return true;
  }

  /// One cycle of commands: CiA 402 RPDO1 (+ SYNC per bus), MIT command frames.
  void send_commands(std::uint16_t controlword, const dynamics::JointVector& q_ref,
                     const dynamics::JointVector& qd_ref) {
    // Gravity at the measured posture: feed-forward for CST and MIT (the master knows the model).
    dynamics::JointVector q_meas;
    for (int j = 0; j < 7; ++j) q_meas[j] = feedback_[j].q;
    rnea(model_, data_, q_meas, dynamics::JointVector::Zero(), dynamics::JointVector::Zero());
    for (int j = 0; j < 7; ++j) {
      can::Frame f;
      bool built = true;  // false: a non-finite value or a bad scaling, no frame to send
      if (mit(j)) {
        // Impedance gains within the MIT ranges (KD <= 5): stiff on the arm, softer on the wrist.
        const Scalar kp = j < 4 ? 400 : j < 6 ? 60 : 30;
        const Scalar kd = j < 4 ? 5 : j < 6 ? 1 : Scalar(0.5);
        built = mit::encode_command(config_.buses.joints[j].mit_motor_id, ranges(j),
                                    {q_ref[j], qd_ref[j], kp, kd, data_.tau[j]}, f) != mit::EncodeStatus::non_finite;
      } else {
        Scalar setpoint = q_ref[j];
        if (drive(j).mode == cia402::OperationMode::cyclic_synchronous_torque) {
          // CST: the master closes the loop, PD on the diagonal inertia (5 Hz, critically damped) + gravity.
          const Scalar w = 2 * Scalar(3.141592653589793) * 5, m = mass_diag_[j];
          setpoint = data_.tau[j] + m * w * w * (q_ref[j] - feedback_[j].q) +
                     2 * m * w * (qd_ref[j] - feedback_[j].qd);
        }
        built = sendable(cia402::encode_command(drive(j), controlword, setpoint, f));
      }
      if (built) master(j).send(f);
    }
    sync_cia402_buses();
  }

  VirtualRunResult run(const std::function<bool(SimulatedArm&)>& setup,
                       const std::function<void(SimulatedArm&)>& after_cycle) {
    VirtualRunResult result;
    arm_->power_on();
    if (setup && !setup(*arm_)) {
      result.exit_code = 1;
      return result;
    }
    crba(model_, data_, arm_->state().q);
    for (int j = 0; j < 7; ++j) mass_diag_[j] = data_.mass(j, j);
    if (!configure_cia402(after_cycle)) {
      result.exit_code = 1;
      return result;
    }
    // First feedback: CiA 402 TPDOs at a SYNC with controlword 0, MIT replies to "enter motor mode".
    const dynamics::JointVector here = arm_->state().q;
    for (int j = 0; j < 7; ++j)
      if (mit(j))
        master(j).send(
            mit::encode_special(config_.buses.joints[j].mit_motor_id, mit::SpecialCommand::enter_motor_mode));
    for (int j = 0; j < 7; ++j)
      if (!mit(j)) {
        can::Frame f;
        if (sendable(cia402::encode_command(drive(j), 0x00, here[j], f))) master(j).send(f);
      }
    sync_cia402_buses();
    cycle(after_cycle);
    dynamics::JointVector start;
    for (int j = 0; j < 7; ++j) {
      if (!feedback_[j].seen) {
        std::fprintf(stderr, "loom-sim: no feedback from joint %d\n", j + 1);
        result.exit_code = 1;
        return result;
      }
      start[j] = feedback_[j].q;
    }
    // CiA 402 enable: shutdown, switch on, enable operation, holding the measured posture.
    for (int cw : {0x06, 0x07, 0x0F}) {
      send_commands(static_cast<std::uint16_t>(cw), start, dynamics::JointVector::Zero());
      cycle(after_cycle);
    }
    for (int j = 0; j < 7; ++j)
      if (!mit(j) && cia402::decode_state(feedback_[j].statusword) != cia402::DriveState::operation_enabled) {
        std::fprintf(stderr, "loom-sim: drive %d not enabled (statusword 0x%04X)\n", j + 1,
                     feedback_[j].statusword);
        result.exit_code = 1;
        return result;
      }
    const dynamics::JointVector target = options_.has_target ? options_.target : start;
    const std::uint64_t t_start = now_;
    const auto t_end = static_cast<std::uint64_t>(options_.duration_s * 1e9);
    const auto silent_at =
        options_.silent_at_s < 0 ? ~0ull : static_cast<std::uint64_t>(options_.silent_at_s * 1e9);
    const auto print_every = static_cast<std::uint64_t>(options_.print_every_s * 1e9);
    std::uint64_t next_print = now_;
    std::printf("loom-sim: master ready at t = %.3f s: %s [%.3f %.3f %.3f %.3f %.3f %.3f %.3f]",
                Scalar(now_) * 1e-9, options_.has_target ? "moving to" : "holding", target[0], target[1],
                target[2], target[3], target[4], target[5], target[6]);
    if (options_.has_target) std::printf(" in %.2f s", options_.move_time_s);
    if (options_.silent_at_s >= 0) std::printf(", silent from t = %.3f s", options_.silent_at_s);
    std::printf("\n");
    const auto wall_cycle = std::chrono::nanoseconds(config_.buses.cycle_ns);
    auto next_wall = std::chrono::steady_clock::now();
    bool announced_silence = false;
    while (now_ < t_end && (options_.stop_signal == nullptr || *options_.stop_signal == 0)) {
      const double s =
          std::clamp(Scalar(now_ - t_start) * 1e-9 / std::max(options_.move_time_s, 1e-9), 0.0, 1.0);
      const double blend = 3 * s * s - 2 * s * s * s,
                   rate = 6 * s * (1 - s) / std::max(options_.move_time_s, 1e-9);
      const dynamics::JointVector q_ref = start + blend * (target - start);
      const dynamics::JointVector qd_ref = rate * (target - start);
      if (now_ < silent_at) {
        send_commands(0x0F, q_ref, qd_ref);
      } else if (!announced_silence) {
        announced_silence = true;
        std::printf("SILENT   t = %.4f s  the master stops sending\n", Scalar(now_) * 1e-9);
      }
      if (options_.realtime) {
        next_wall += wall_cycle;
        std::this_thread::sleep_until(next_wall);
      }
      cycle(after_cycle);
      if (now_ < silent_at)
        result.max_tracking_error_rad =
            std::max(result.max_tracking_error_rad, double((arm_->state().q - q_ref).cwiseAbs().maxCoeff()));
      if (print_every > 0 && now_ >= next_print) {
        next_print += print_every;
        print_progress();
      }
    }
    result.final_error_rad = (arm_->state().q - target).cwiseAbs().maxCoeff();
    std::uint32_t trips = 0;
    for (int j = 0; j < 7; ++j)
      if (mit(j)) trips += arm_->mit_actuator(j).watchdog_trips();
    const bool reached = result.final_error_rad < options_.tolerance_rad;
    std::printf(
        "loom-sim: done at t = %.3f s: final |q - target|max = %.3g rad (true state, %s %.3g), max tracking "
        "error "
        "%.3g rad, %llu EMCY, %u watchdog trips\n",
        Scalar(now_) * 1e-9, result.final_error_rad,
        reached ? "reached, <" : "NOT reached, >=", options_.tolerance_rad, result.max_tracking_error_rad,
        static_cast<unsigned long long>(emcys_), trips);
    const bool interrupted = options_.stop_signal != nullptr && *options_.stop_signal != 0;
    if (interrupted)
      std::printf("loom-sim: %s received, stopped before --duration ended (the target is not judged)\n",
                  *options_.stop_signal == SIGINT ? "SIGINT" : "SIGTERM");
    if (!reached && options_.silent_at_s < 0 && !interrupted) result.exit_code = 4;
    return result;
  }

  void print_progress() {
    std::printf("t = %6.3f s  q = [", Scalar(now_) * 1e-9);
    for (int j = 0; j < 7; ++j) std::printf(j ? " %.4f" : "%.4f", feedback_[j].q);
    std::printf("] (decoded feedback)  J1..7:");
    for (int j = 0; j < 7; ++j) {
      if (mit(j)) {
        const VirtualMitActuator& a = arm_->mit_actuator(j);
        std::printf(" %s", !a.motor_mode() ? "menu" : a.timed_out(now_) ? "timeout" : "motor");
      } else {
        std::printf(" %s", short_name(cia402::decode_state(feedback_[j].statusword)));
      }
      std::printf(j < 6 ? "," : "\n");
    }
    std::fflush(stdout);
  }

 private:
  SimulatedArmConfig config_;
  VirtualRunOptions options_;
  std::FILE* trace_ = nullptr;
  std::uint64_t now_ = 0;
  std::vector<std::unique_ptr<InProcessBus>> buses_;
  std::vector<std::unique_ptr<TracingBus>> master_, arm_side_;
  std::unique_ptr<SimulatedArm> arm_;
  dynamics::Model model_;
  dynamics::Data data_;
  std::array<Scalar, 7> mass_diag_{};
  std::array<Feedback, 7> feedback_{};
  std::array<bool, 7> sdo_ok_{};
  std::array<std::uint32_t, 7> trips_{};
  std::uint64_t emcys_ = 0;
};

}  // namespace

VirtualRunResult run_virtual(const SimulatedArmConfig& arm_config, const VirtualRunOptions& options,
                             const std::function<bool(SimulatedArm&)>& setup,
                             const std::function<void(SimulatedArm&)>& after_cycle) {
  SimulatedArmConfig config = arm_config;
  config.timing = TimingMode::free_running;  // the loop below is the clock: silence lets time pass
  auto runner = std::make_unique<Runner>(config, options);
  if (!runner->trace_ok()) {
    std::fprintf(stderr, "loom-sim: cannot write %s\n", options.trace_path.c_str());
    return {1, 0, 0};
  }
  return runner->run(setup, after_cycle);
}

}  // namespace loom::sim::program
