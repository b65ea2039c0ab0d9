// loom-sim: the simulated Panda and its virtual CiA 402 drives (or MIT-mode
// actuators) on SocketCAN interfaces (`loom-sim vcan0 vcan1`), answering a real
// master exactly as the drives would -- or in-process on the virtual bus with a
// built-in scripted master (`loom-sim --virtual`). Host-only program: it allocates freely.
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "loom/platform/programs/command_line.hpp"
#include "loom/platform/socketcan/socketcan_bus.hpp"
#include "loom/sim/arm/simulated_arm.hpp"
#include "virtual_master.hpp"

namespace {

// SIGINT and SIGTERM end the run between two cycles: the CSV log is complete and closed, the
// final line printed, and the exit status says whether the arm touched the scene. (SIGTERM too:
// a background job of a non-interactive shell starts with SIGINT ignored.)
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int sig) {
  g_stop_signal = sig;
}
void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}
const char* signal_name(int sig) {
  return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal";
}

void print_help() {
  std::printf(
      "usage: loom-sim [options] IFACE [IFACE ...]     the arm on SocketCAN interfaces\n"
      "       loom-sim --virtual [options]             the arm and a built-in master in-process\n"
      "\n"
      "Simulates the Franka Panda (Gaz et al. 2019 inertials + hand, sim/dynamics) with one\n"
      "virtual actuator per joint: CiA 402 drives (node IDs 1..7; the object dictionary of\n"
      "sim/drives/loom_virtual_drive.eds: NMT, SDO, SYNC-driven PDOs, heartbeats, EMCYs; position\n"
      "in counts of 2^20 per revolution, velocity counts/s, torque 0.1 %% of 0x6076 in mNm) or\n"
      "MIT-mode actuators (motor IDs\n"
      "1..7, replies on ID 0, 25 ms command watchdog -> zero torque, as Ben Katz's firmware).\n"
      "With IFACEs the drives answer a real master (e.g. loom's controller) on those interfaces,\n"
      "in the bus plan's order (2 interfaces: joints 1-4 on the first, 5-7 on the second).\n"
      "\n"
      "With --virtual no kernel CAN stack is needed: the buses are in-process (platform/can\n"
      "VirtualBus, ideal timing) and a built-in master drives the actuators with the real\n"
      "protocol -- CiA 402: the cia402 start-up SDO writes, NMT start, enable (0x06, 0x07, 0x0F),\n"
      "then one RPDO per joint + SYNC per cycle (CSP: the target position; CST: PD + gravity);\n"
      "MIT: enter motor mode, then one command per joint per cycle (p, v, kp, kd, gravity as\n"
      "t_ff). It moves from the start posture to --target and prints what it decodes (feedback,\n"
      "EMCYs) and the watchdog events; --trace writes every frame. Simulated time advances one\n"
      "cycle per loop pass (as fast as the host allows; --timing realtime paces it), so a\n"
      "silent master (--silent-at) lets time pass and trips the watchdogs.\n"
      "\n"
      "options (both modes):\n"
      "  --actuators cia402|mit  CiA 402 drives (default) or MIT-mode actuators on every joint\n"
      "  --mit-models LIST     MIT models: one name for all joints or 7 comma-separated, from\n"
      "                        mini-cheetah, AK10-9, AK60-6, AK70-10, AK80-6, AK80-9, AK80-64 (default\n"
      "                        AK10-9 on joints 1-4, AK80-9 on 5-7: AK80-9's 18 Nm cannot hold joint 4\n"
      "                        against gravity at the ready pose, 21.9 Nm); a master must use the same\n"
      "                        models (their ranges scale the wire)\n"
      "  --q0 a,b,c,d,e,f,g    initial joint configuration, rad (default: ready pose\n"
      "                        0,-0.785,0,-2.356,0,1.571,0.785)\n"
      "  --fd                  CAN FD buses and FD PDOs (the default bus plan of loom-panda and\n"
      "                        loom-busplan); without it: classic CAN, which cannot carry 7 joints\n"
      "                        at 1 kHz on two buses (MIT actuators are always classic CAN)\n"
      "  --period-us US        control period of the master: simulated time per cycle (default 1000)\n"
      "  --friction on|off     Gaz et al. joint friction (default off)\n"
      "  --mode csp|cst        CiA 402: operation mode before the master writes 0x6060 (default csp;\n"
      "                        the built-in master configures this mode)\n"
      "  --timing lockstep|realtime\n"
      "                        SocketCAN: lockstep = simulated time advances one cycle per SYNC\n"
      "                        (default; MIT buses: once every actuator got its command, or on a\n"
      "                        SYNC); realtime = one cycle per wall-clock cycle, SYNC or not.\n"
      "                        --virtual: realtime paces the in-process loop with the wall clock\n"
      "  --integrator euler|rk4  substep integrator (default euler = semi-implicit Euler)\n"
      "  --substeps N          integrator steps per 1 ms cycle (default 10 = 10 kHz)\n"
      "  --fault JOINT@T       joint JOINT (1..7) faults at simulated time T s (CiA 402: EMCY\n"
      "                        0xFF00 and the fault state; MIT: the actuator leaves motor mode)\n"
      "  --freeze JOINT@T      the feedback of JOINT freezes at simulated time T s\n"
      "  --lose-frames PPM[@T] drop this many per million of the frames the drives send (from\n"
      "                        simulated time T s on; default from the start)\n"
      "  --scene FILE          boxes / cubbies (sim/scenes/cubbies.scene); contacts between the\n"
      "                        arm's capsules and the scene are printed as events (time, link, depth)\n"
      "  --log FILE.csv        CSV of the true state per cycle: t_s,q1..7,qd1..7,tau1..7\n"
      "  --duration S          stop after S simulated seconds (SocketCAN default: until SIGINT\n"
      "                        (Ctrl-C) or SIGTERM, which both end the run cleanly, log closed;\n"
      "                        --virtual default: --move-time + 1 s)\n"
      "  --help                this text\n"
      "\n"
      "options of --virtual:\n"
      "  --buses N             number of in-process buses, 1..4 (default 2), named can0..can3\n"
      "  --target a,b,c,d,e,f,g  joint target of the built-in master, rad (default: hold the start)\n"
      "  --move-time S         duration of the smooth (cubic) move to the target (default 2)\n"
      "  --silent-at S         from simulated time S on the master sends nothing: CiA 402 drives\n"
      "                        send EMCY 0x8700 (SYNC lost) and fault, holding; MIT actuators go\n"
      "                        torque-free 25 ms after their last command\n"
      "  --trace FILE          every frame on every bus, candump -L format with simulated time\n"
      "                        stamps: (s.us) can0 ID#DATA, FD frames ID##<flags>DATA ('-': stdout)\n"
      "  --print-every S       progress line (decoded feedback, drive states) every S simulated\n"
      "                        seconds (default 0.5; 0: none)\n"
      "  --tolerance RAD       final true |q - target| that counts as reached (default 0.01)\n"
      "\n"
      "Exit status: 0 when --duration ends without contact (--virtual: and, without --silent-at,\n"
      "with the target reached), 1 on bus / start-up failures, 2 on bad options, 3 if the arm\n"
      "touched the scene, 4 if --virtual did not reach its target.\n");
}

bool parse_seven(const char* s, loom::sim::dynamics::JointVector& out) {
  double q[7];
  if (std::sscanf(s, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &q[0], &q[1], &q[2], &q[3], &q[4], &q[5], &q[6]) != 7)
    return false;
  for (int j = 0; j < 7; ++j) out[j] = q[j];
  return true;
}

bool same_name(const std::string& a, const char* b) {
  const std::size_t n = std::strlen(b);
  if (a.size() != n) return false;
  for (std::size_t i = 0; i < n; ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

/// "AK80-9" or seven comma-separated model names.
bool parse_mit_models(const std::string& list, std::array<loom::mit::Model, 7>& out) {
  std::vector<std::string> names;
  std::size_t from = 0;
  for (;;) {
    const std::size_t comma = list.find(',', from);
    names.push_back(list.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  if (names.size() != 1 && names.size() != 7) return false;
  for (int j = 0; j < 7; ++j) {
    const std::string& name = names[names.size() == 1 ? 0 : j];
    bool found = false;
    for (std::size_t m = 0; m < loom::mit::model_table.size(); ++m)
      if (same_name(name, loom::mit::model_table[m].name)) {
        out[j] = static_cast<loom::mit::Model>(m);
        found = true;
      }
    if (!found) return false;
  }
  return true;
}

bool parse_joint_at(const char* s, int& joint, double& t) {
  return std::sscanf(s, "%d@%lf", &joint, &t) == 2 && joint >= 1 && joint <= 7 && t >= 0;
}

void print_contacts(const loom::sim::arm::SimulatedArm& arm, const loom::sim::scene::Scene& scene,
                    std::size_t& reported) {
  if (!arm.contacts()) return;
  for (; reported < arm.contacts()->events().size(); ++reported) {
    const loom::sim::scene::ContactEvent& e = arm.contacts()->events()[reported];
    std::printf("CONTACT t = %.3f s  %s  with %s  depth %.1f mm\n", static_cast<double>(e.time_ns) * 1e-9,
                loom::sim::scene::panda_link_name(e.link), scene.boxes[e.box].name.c_str(), e.depth_m * 1e3);
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace loom;
  // Line-buffered even into a file or pipe: a log read while the simulator runs (a test, the
  // demo) sees each event line when it happens.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  sim::arm::SimulatedArmConfig config;
  std::vector<std::string> interfaces;
  std::string log_path, scene_path;
  double duration_s = -1;
  std::vector<std::pair<int, double>> faults, freezes;
  bool cst = false;
  bool fd = false;
  bool virtual_mode = false;
  bool mit_actuators = false;
  long bus_count = 2;
  std::array<mit::Model, 7> mit_models{mit::Model::ak10_9, mit::Model::ak10_9, mit::Model::ak10_9,
                                       mit::Model::ak10_9, mit::Model::ak80_9, mit::Model::ak80_9,
                                       mit::Model::ak80_9};
  sim::program::VirtualRunOptions run;
  bool realtime = false;
  long period_us = 1000;  // the controller's period: simulated time per SYNC in lockstep
  // CLI11 takes the command line apart (flags, values, the interfaces); each value is then
  // checked here, in this order, with the program's own messages.
  std::string actuators_arg, mit_models_arg, buses_arg, target_arg, move_time, silent_at, print_every, tolerance,
      period_arg, q0_arg, friction, mode, timing, integrator, substeps, lose_frames, duration;
  std::vector<std::string> fault_args, freeze_args;
  CLI::App app{"loom-sim"};
  loom::programs::configure(app);
  app.add_flag("--virtual", virtual_mode);
  app.add_option("--actuators", actuators_arg);
  app.add_option("--mit-models", mit_models_arg);
  app.add_option("--buses", buses_arg);
  app.add_option("--target", target_arg);
  app.add_option("--move-time", move_time);
  app.add_option("--silent-at", silent_at);
  app.add_option("--print-every", print_every);
  app.add_option("--tolerance", tolerance);
  app.add_option("--trace", run.trace_path);
  app.add_flag("--fd", fd);
  app.add_option("--period-us", period_arg);
  app.add_option("--q0", q0_arg);
  app.add_option("--friction", friction);
  app.add_option("--mode", mode);
  app.add_option("--timing", timing);
  app.add_option("--integrator", integrator);
  app.add_option("--substeps", substeps);
  // Repeatable, one value per occurrence: the interfaces after them stay positional.
  app.add_option("--fault", fault_args)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)->allow_extra_args(false);
  app.add_option("--freeze", freeze_args)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)->allow_extra_args(false);
  app.add_option("--lose-frames", lose_frames);
  app.add_option("--scene", scene_path);
  app.add_option("--log", log_path);
  app.add_option("--duration", duration);
  app.add_option("interfaces", interfaces)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  if (const int status = loom::programs::parse(app, argc, argv, [] { print_help(); }, 2); status >= 0)
    return status;
  if (app.count("--actuators") > 0) {
    if (actuators_arg != "cia402" && actuators_arg != "mit") {
      std::fprintf(stderr, "loom-sim: --actuators is cia402 or mit\n");
      return 2;
    }
    mit_actuators = actuators_arg == "mit";
  }
  if (app.count("--mit-models") > 0 && !parse_mit_models(mit_models_arg.c_str(), mit_models)) {
    std::fprintf(stderr, "loom-sim: --mit-models needs one or 7 comma-separated names of: ");
    for (const auto& m : mit::model_table) std::fprintf(stderr, "%s ", m.name);
    std::fprintf(stderr, "\n");
    return 2;
  }
  if (app.count("--buses") > 0) {
    bus_count = std::atol(buses_arg.c_str());
    if (bus_count < 1 || bus_count > static_cast<long>(controller::panda_max_buses)) {
      std::fprintf(stderr, "loom-sim: --buses must be 1..%zu\n", controller::panda_max_buses);
      return 2;
    }
  }
  if (app.count("--target") > 0) {
    if (!parse_seven(target_arg.c_str(), run.target)) {
      std::fprintf(stderr, "loom-sim: --target needs 7 comma-separated angles in rad\n");
      return 2;
    }
    run.has_target = true;
  }
  const std::pair<const char*, std::string*> times[] = {
      {"--move-time", &move_time}, {"--silent-at", &silent_at}, {"--print-every", &print_every},
      {"--tolerance", &tolerance}};
  double* const time_fields[] = {&run.move_time_s, &run.silent_at_s, &run.print_every_s, &run.tolerance_rad};
  for (std::size_t k = 0; k < 4; ++k) {
    const std::string& v = *times[k].second;
    if (app.count(times[k].first) == 0) continue;
    char* end = nullptr;
    const double x = std::strtod(v.c_str(), &end);
    if (end == v.c_str() || *end != '\0' || !(x >= 0)) {
      std::fprintf(stderr, "loom-sim: %s needs a number >= 0\n", times[k].first);
      return 2;
    }
    *time_fields[k] = x;
  }
  if (app.count("--period-us") > 0) {
    period_us = std::atol(period_arg.c_str());
    if (period_us < 100 || period_us > 100000) {
      std::fprintf(stderr, "loom-sim: --period-us must be 100..100000\n");
      return 2;
    }
  }
  if (app.count("--q0") > 0 && !parse_seven(q0_arg.c_str(), config.q0)) {
    std::fprintf(stderr, "loom-sim: --q0 needs 7 comma-separated angles in rad\n");
    return 2;
  }
  if (app.count("--friction") > 0) config.model.friction = friction == "on";
  if (app.count("--mode") > 0) {
    if (mode != "csp" && mode != "cst") {
      std::fprintf(stderr, "loom-sim: --mode is csp or cst\n");
      return 2;
    }
    cst = mode == "cst";
  }
  if (app.count("--timing") > 0) {
    if (timing != "lockstep" && timing != "realtime") {
      std::fprintf(stderr, "loom-sim: --timing is lockstep or realtime\n");
      return 2;
    }
    realtime = timing == "realtime";
    config.timing = realtime ? sim::arm::TimingMode::free_running : sim::arm::TimingMode::lockstep;
  }
  if (app.count("--integrator") > 0)
    config.method =
        integrator == "rk4" ? sim::dynamics::IntegrationMethod::rk4 : sim::dynamics::IntegrationMethod::semi_implicit_euler;
  if (app.count("--substeps") > 0) {
    config.substeps = std::atoi(substeps.c_str());
    if (config.substeps < 1 || config.substeps > 1000) {
      std::fprintf(stderr, "loom-sim: --substeps must be 1..1000\n");
      return 2;
    }
  }
  for (const auto& [name, args, into] : {std::tuple{"--fault", &fault_args, &faults},
                                         std::tuple{"--freeze", &freeze_args, &freezes}}) {
    for (const std::string& v : *args) {
      int j = 0;
      double t = 0;
      if (!parse_joint_at(v.c_str(), j, t)) {
        std::fprintf(stderr, "loom-sim: %s needs JOINT@SECONDS, e.g. 3@1.5\n", name);
        return 2;
      }
      into->push_back({j - 1, t});
    }
  }
  if (app.count("--lose-frames") > 0) {
    config.lost_frame_ppm = static_cast<std::uint32_t>(std::atol(lose_frames.c_str()));
    if (const char* at = std::strchr(lose_frames.c_str(), '@')) {
      const double t = std::atof(at + 1);
      if (!(t >= 0)) {
        std::fprintf(stderr, "loom-sim: --lose-frames needs PPM or PPM@SECONDS, e.g. 10000@1.5\n");
        return 2;
      }
      config.lost_frame_from_ns = static_cast<std::uint64_t>(t * 1e9);
    }
  }
  if (app.count("--duration") > 0) duration_s = std::atof(duration.c_str());
  if (virtual_mode && !interfaces.empty()) {
    std::fprintf(stderr, "loom-sim: --virtual runs in-process; it takes no interfaces (see --help)\n");
    return 2;
  }
  if (!virtual_mode && (interfaces.empty() || interfaces.size() > controller::panda_max_buses)) {
    std::fprintf(stderr,
                 "loom-sim: give 1..%zu SocketCAN interfaces, e.g. `loom-sim vcan0 vcan1`, or --virtual (see "
                 "--help)\n",
                 controller::panda_max_buses);
    return 2;
  }
  const std::size_t buses_used = virtual_mode ? static_cast<std::size_t>(bus_count) : interfaces.size();
  config.buses = controller::make_panda_config(
      buses_used, fd && !mit_actuators, mit_actuators ? busplan::Protocol::mit : busplan::Protocol::cia402);
  config.buses.cycle_ns = static_cast<std::uint64_t>(period_us) * 1000;
  // Keep the integrator's step (10 kHz by default) when the cycle is longer.
  config.substeps = static_cast<int>(config.substeps * std::max(1L, period_us / 1000));
  for (int j = 0; j < 7; ++j) {
    config.buses.joints[j].mit_model = mit_models[j];
    config.buses.joints[j].drive.cycle_us = static_cast<std::uint32_t>(period_us);
    if (cst) config.buses.joints[j].drive.mode = cia402::OperationMode::cyclic_synchronous_torque;
  }

  sim::scene::Scene scene;
  if (!scene_path.empty()) {
    const sim::scene::SceneLoadResult r = sim::scene::load_scene(scene_path, scene);
    if (!r.ok) {
      std::fprintf(stderr, "loom-sim: %s:%d: %s\n", scene_path.c_str(), r.line, r.message.c_str());
      return 2;
    }
    std::printf("loom-sim: scene %s, %zu boxes\n", scene_path.c_str(), scene.boxes.size());
  }
  // Fault injection, log and scene: the same in both modes.
  const auto setup = [&](sim::arm::SimulatedArm& arm) {
    for (auto [j, t] : faults) arm.fault_injection(j).fault_at_ns = static_cast<std::uint64_t>(t * 1e9);
    for (auto [j, t] : freezes) arm.fault_injection(j).freeze_at_ns = static_cast<std::uint64_t>(t * 1e9);
    if (!log_path.empty() && !arm.open_log(log_path.c_str())) {
      std::fprintf(stderr, "loom-sim: cannot write %s\n", log_path.c_str());
      return false;
    }
    if (!scene_path.empty()) arm.set_scene(scene);
    return true;
  };
  std::string actuators = mit_actuators ? "MIT actuators (" : "CiA 402 drives";
  if (mit_actuators)
    for (int j = 0; j < 7; ++j)
      actuators += std::string(mit::ranges(mit_models[j]).name) + (j < 6 ? "," : ")");
  std::printf("loom-sim: 7 %s on %zu %s bus(es), %s, %s x%d, friction %s\n", actuators.c_str(), buses_used,
              virtual_mode ? "in-process" : "SocketCAN",
              virtual_mode ? (realtime ? "wall-clock paced" : "as fast as possible")
                           : (realtime ? "real-time timing" : "lockstep timing"),
              sim::dynamics::to_string(config.method), config.substeps, config.model.friction ? "on" : "off");

  install_stop_handlers();
  if (virtual_mode) {
    run.duration_s = duration_s >= 0 ? duration_s : run.move_time_s + 1.0;
    run.realtime = realtime;
    run.stop_signal = &g_stop_signal;
    std::size_t reported = 0;
    const sim::program::VirtualRunResult r = sim::program::run_virtual(
        config, run, setup, [&](sim::arm::SimulatedArm& arm) { print_contacts(arm, scene, reported); });
    if (r.exit_code != 0) return r.exit_code;
    return reported > 0 ? 3 : 0;
  }

  std::vector<std::unique_ptr<socketcan::SocketCanBus>> buses;
  std::vector<can::Bus*> endpoints;
  for (const std::string& name : interfaces) {
    auto bus = std::make_unique<socketcan::SocketCanBus>();
    socketcan::SocketCanOptions options;
    options.fd = fd && !mit_actuators;
    const socketcan::OpenStatus s = bus->open(name.c_str(), options);
    if (s != socketcan::OpenStatus::ok) {
      std::fprintf(stderr, "loom-sim: cannot open %s: %s (%s)\n", name.c_str(), socketcan::to_string(s),
                   bus->error_message());
      return 1;
    }
    endpoints.push_back(bus.get());
    buses.push_back(std::move(bus));
  }
  sim::arm::SimulatedArm arm(config, endpoints);
  arm.power_on();
  if (!setup(arm)) return 1;
  std::printf("loom-sim: drives powered on (boot-up sent), answering on %zu interface(s)\n", interfaces.size());
  std::size_t reported = 0;
  const auto cycle = std::chrono::nanoseconds(config.buses.cycle_ns);
  auto next = std::chrono::steady_clock::now();
  std::uint64_t last_report = 0;
  while ((duration_s < 0 || arm.time_ns() < static_cast<std::uint64_t>(duration_s * 1e9)) && g_stop_signal == 0) {
    if (config.timing == sim::arm::TimingMode::free_running) {
      next += cycle;
      std::this_thread::sleep_until(next);
      arm.step_cycle();
    } else if (!arm.step_cycle()) {
      std::this_thread::sleep_for(std::chrono::microseconds(20));  // wait for the master's SYNC
    }
    print_contacts(arm, scene, reported);
    if (arm.time_ns() - last_report >= 1000000000ull) {
      last_report = arm.time_ns();
      const auto& q = arm.state().q;
      std::printf("t = %6.1f s  q = [%.3f %.3f %.3f %.3f %.3f %.3f %.3f]  joint 1 %s\n",
                  static_cast<double>(arm.time_ns()) * 1e-9, q[0], q[1], q[2], q[3], q[4], q[5], q[6],
                  arm.is_mit(0) ? (arm.mit_actuator(0).motor_mode() ? "motor mode" : "menu")
                                : cia402::to_string(arm.drive(0).state()));
      std::fflush(stdout);
    }
  }
  if (g_stop_signal != 0)
    std::printf("loom-sim: %s received, stopped at t = %.3f s (%zu contact%s)\n", signal_name(g_stop_signal),
                static_cast<double>(arm.time_ns()) * 1e-9, reported, reported == 1 ? "" : "s");
  return reported > 0 ? 3 : 0;
}
