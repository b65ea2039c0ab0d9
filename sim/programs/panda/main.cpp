// loom-panda: the Panda cubby controller on real (or vcan) CAN buses at 1 kHz.
// Host program: parsing, printing and the model set-up allocate; the control
// loop (executive + PandaController + SocketCAN) does not.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "loom/platform/busplan/busplan.hpp"
#include "loom/platform/exec/executive.hpp"
#include "loom/platform/exec/interval_meter.hpp"
#include "loom/platform/exec/report.hpp"
#include "loom/platform/rt/monotonic_clock.hpp"
#include "loom/platform/rt/rt_setup.hpp"
#include "loom/platform/socketcan/socketcan_bus.hpp"
#include "loom/platform/canopen/dcf.hpp"
#include "loom/platform/canopen/identity.hpp"
#include "loom/platform/controller/controller.hpp"
#include "loom/platform/programs/busplan_report.hpp"
#include "loom/platform/programs/command_line.hpp"
#include "loom/robots/panda/cubby_fabric_params_by_name.hpp"
#if LOOM_PANDA_HAVE_SIM
#include "loom/platform/controller/lockstep.hpp"
#include "loom/sim/replay/controller_replay.hpp"
#include "loom/sim/scene/cubby_world.hpp"
#include "loom/sim/arm/simulated_arm.hpp"
#endif

using namespace loom;
using namespace loom::controller;

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_signal(int sig) {
  g_stop_signal = sig;
}

constexpr const char* default_tour = "front-mid-left,left-high,front-low-center,front-mid-center,left-low";

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: loom-panda [--bus vcan0,vcan1 | --virtual] [--targets LIST] [--targets-file F]\n"
               "                  [--base x,y,yaw] [--speed m/s] [--duration s] [--period-us 1000]\n"
               "                  [--dwell s] [--target-timeout s] [--priority P] [--cpu N] [--no-rt] "
               "[--json] [--help]\n"
               "                  [--set NAME=VALUE]... [--dcf [JOINT=]FILE]... [--no-sync-counter]\n"
               "                  [--actuators cia402|mit] [--buses N]\n"
               "\n"
               "Runs the Panda cubby fabric (paper: geometric fabrics, Franka arm experiments) as the\n"
               "controller of seven CiA 402 drives: brings them up (NMT, SDO start-up writes, CiA 402\n"
               "enable), drives the arm through the targets at 1 kHz with every command checked by the\n"
               "supervisor, and quick-stops the drives at the end, on SIGINT/SIGTERM or on a fault.\n"
               "With --actuators mit the joints are MIT-mode actuators instead: enter motor mode, impedance\n"
               "commands, and at the end a hold at the last position (the protocol has no quick stop).\n"
               "\n"
               "  --actuators KIND   cia402 (default): CiA 402 drives, two CAN FD buses; mit: MIT-mode\n"
               "                     actuators (AK10-9 on joints 1-4, AK80-9 on 5-7, classic CAN, motor IDs\n"
               "                     1..7) driven by impedance commands with the arm's gravity as\n"
               "                     feed-forward, on as many buses as --bus names (with --virtual: 4,\n"
               "                     what one command and one reply per joint need at 1 kHz)\n"
               "  --buses N          the joints spread over N buses (1..4) in order, as loom-sim does\n"
               "  --bus IF0,IF1      SocketCAN interfaces, one per bus of the plan (default vcan0,vcan1);\n"
               "                     without CAN hardware run under scripts/vcan next to loom-sim:\n"
               "                       scripts/vcan -- sh -c 'loom-sim vcan0 vcan1 & loom-panda'\n"
               "  --virtual          the in-process virtual bus with the simulated arm (lockstep); the\n"
               "                     simulator checks its arm capsules against the cubby walls and\n"
               "                     prints a CONTACT line per contact (its depth when it began)\n"
               "  --log FILE.csv     with --virtual: the simulated arm's true state per cycle, and\n"
               "                     FILE.replay.json beside it: the data of its replay page\n"
               "                     (scripts/replay FILE.replay.json writes the page)\n"
               "  --targets LIST     cubby names separated by ',' (e.g. front-mid-left,left-high) or\n"
               "                     points x,y,z separated by ';' (world frame, m); default:\n"
               "                     %s\n"
               "  --targets-file F   one target per line (a cubby name or x,y,z); '#' starts a comment\n"
               "  --base x,y,yaw     robot base pose in the cubby world (m, m, rad; default 0,0,0)\n"
               "  --speed m/s        end-effector execution speed of the fabric, 0.01 to 2.5 (default 0.5)\n"
               "  --set NAME=VALUE   change a fabric parameter (CubbyFabricParams, robots/panda\n"
               "                     cubby_fabric.hpp) for this run, e.g. --set collision.k_b=0.02;\n"
               "                     the names are those of loom-paper's --set\n"
               "  --duration s       stop after this long at most (default: when the tour is done)\n"
               "  --period-us US     control period (default 1000 = 1 kHz)\n"
               "  --dwell s          time to stay at a reached target (default 0.2)\n"
               "  --target-timeout s give a target up after this long (default 20)\n"
               "  --priority P       SCHED_FIFO priority (default 80; 0 = normal scheduler)\n"
               "  --cpu N            pin the control thread to CPU N\n"
               "  --no-rt            skip the real-time set-up (mlockall, SCHED_FIFO, ...)\n"
               "  --no-sync-counter  plain CiA 402 set-points (RPDO1 controlword + target, SYNC without\n"
               "                     counter), for drives without the set-point SYNC counter 0x2F00;\n"
               "                     by default each set-point carries the counter of the SYNC that is to\n"
               "                     apply it, so a drive can drop one overtaken or late on the way\n"
               "  --max-late N       late cycles in a row that trip the safe stop (default 3; 0 = never,\n"
               "                     for machines that cannot keep the period, e.g. user-mode Linux)\n"
               "  --dcf [JOINT=]FILE a DCF (CiA 306) for the drive of joint JOINT (1..7; without it,\n"
               "                     every joint's, $NODEID taken as each one's node ID): its 0x1000 /\n"
               "                     0x1018 values are the device checked before the configuration, its\n"
               "                     writable objects with a ParameterValue replace the built-in start-up\n"
               "                     writes (keep the PDO layout: RPDO1 0x6040 + 0x607A [+ 0x2F00 without\n"
               "                     --no-sync-counter], TPDO1 0x6041 +\n"
               "                     0x6064 ...; sim/drives/loom_virtual_drive.eds describes the simulated drive)\n"
               "  --json             print one JSON object with the summary as the last line\n"
               "\n"
               "cubbies: front-{low,mid}-{left,center,right}, left-{low,high}, right-{low,high}\n"
               "exit status: 0 tour completed (or stopped on request), 1 a target missed, a start-up\n"
               "failure or a supervisor fault, 2 bad arguments or a bus plan that does not fit, 3 a bus\n"
               "that cannot be opened, 4 (--virtual) the simulator reported a contact with the walls.\n",
               default_tour);
}

struct Options {
  std::vector<std::string> interfaces{"vcan0", "vcan1"};
  bool virtual_bus = false;
  bool mit = false;  ///< --actuators mit
  int buses = 0;     ///< --buses N (0: the default plan)
  std::string log_path;  ///< --log: the simulated arm's true state (--virtual only)
  std::string targets = default_tour;
  std::string targets_file;
  double base_x = 0, base_y = 0, base_yaw = 0;
  double speed = 0.5;
  std::vector<std::pair<std::string, double>> fabric_params;  ///< --set NAME=VALUE
  double duration_s = 0;
  int period_us = 1000;
  double dwell_s = 0.2;
  double target_timeout_s = 20;
  int priority = 80;
  int cpu = -1;
  int max_late = 3;
  bool rt = true;
  bool json = false;
  bool sync_counter = true;  ///< set-points carry the SYNC counter (--no-sync-counter: plain CiA 402)
  std::vector<std::pair<int, std::string>> dcf_files;  ///< --dcf [JOINT=]FILE (joint 0: all)
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(s.c_str(), &end);
  return errno == 0 && end != nullptr && *end == '\0' && std::isfinite(out);
}

bool parse_triple(const std::string& s, double& a, double& b, double& c) {
  const auto parts = split(s, ',');
  return parts.size() == 3 && parse_double(trim(parts[0]), a) && parse_double(trim(parts[1]), b) &&
         parse_double(trim(parts[2]), c);
}

/// One item: a cubby name, or x,y,z. Items are separated by ';' (points) or ',' (names).
bool add_targets(const panda::CubbyScene& scene, const std::string& text, std::vector<Target>& out,
                 std::string& error) {
  for (const std::string& piece_raw : split(text, ';')) {
    const std::string piece = trim(piece_raw);
    if (piece.empty()) continue;
    double x, y, z;
    if (parse_triple(piece, x, y, z)) {
      const Target t = make_point_target(scene, Vec<3>(Scalar(x), Scalar(y), Scalar(z)));
      // The controller would refuse it too, at its turn in the tour; here it is a usage error.
      if (refusal_of(scene, t.goal, ControllerOptions{}.reached_distance_m) == TargetRefusal::beyond_reach) {
        char message[200];
        std::snprintf(
            message, sizeof message,
            "target %s is %.3f m from the shoulder (robot frame); the Panda's TCP reaches at most %.3f m",
            piece.c_str(), static_cast<double>(distance_from_shoulder_m(t.goal.target)),
            panda::PandaModel::tcp_reach_bound_m);
        error = message;
        return false;
      }
      out.push_back(t);
      continue;
    }
    for (const std::string& name_raw : split(piece, ',')) {
      const std::string name = trim(name_raw);
      if (name.empty()) continue;
      Target t;
      if (!make_cubby_target(scene, name.c_str(), t)) {
        error = "unknown target '" + name + "': give a cubby name (see --help) or x,y,z";
        return false;
      }
      const int i = t.goal.cubby;
      if (i >= 0 && !scene.cubbies[static_cast<std::size_t>(i)].reachable) {
        error = "cubby '" + name + "' is out of the Panda's reach (the front shelf's top row)";
        return false;
      }
      out.push_back(t);
    }
  }
  return true;
}

/// The values as given (CLI11 takes the command line apart; parse_args checks them in this order).
struct Arguments {
  std::string bus, log, base, speed, duration, period_us, dwell, target_timeout, priority, cpu, max_late,
      actuators, buses;
  std::vector<std::string> set, dcf;  ///< every --set, every --dcf
};

/// -1: go on; otherwise the exit status (0 after --help, 2 for bad arguments, the reason on stderr).
int parse_args(int argc, char** argv, Options& o) {
  CLI::App app{"loom-panda"};
  programs::configure(app);
  Arguments a;
  app.add_option("--bus", a.bus);
  app.add_flag("--virtual", o.virtual_bus);
  app.add_option("--log", a.log);
  app.add_option("--targets", o.targets);
  app.add_option("--targets-file", o.targets_file);
  app.add_option("--base", a.base);
  app.add_option("--speed", a.speed);
  programs::add_repeatable_option(app, "--set", a.set);
  app.add_option("--duration", a.duration);
  app.add_option("--period-us", a.period_us);
  app.add_option("--dwell", a.dwell);
  app.add_option("--target-timeout", a.target_timeout);
  app.add_option("--priority", a.priority);
  app.add_option("--cpu", a.cpu);
  app.add_option("--max-late", a.max_late);
  app.add_flag_callback("--no-rt", [&o] { o.rt = false; });
  app.add_flag_callback("--no-sync-counter", [&o] { o.sync_counter = false; });
  programs::add_repeatable_option(app, "--dcf", a.dcf);
  app.add_option("--actuators", a.actuators);
  app.add_option("--buses", a.buses);
  app.add_flag("--json", o.json);
  if (const int status = programs::parse(app, argc, argv, [] { usage(stdout); }, 2); status >= 0) return status;
  auto given = [&](const char* name) { return app.count(name) > 0; };
  // A number in [lo, hi], or the usage error naming the option.
  auto number = [](const char* name, const std::string& v, double& out, double lo, double hi) {
    if (!parse_double(v, out) || out < lo || out > hi) {
      std::fprintf(stderr, "loom-panda: %s must be a number in [%g, %g], got '%s'\n", name, lo, hi, v.c_str());
      return false;
    }
    return true;
  };
  double d = 0;
  if (given("--bus")) {
    o.interfaces.clear();
    for (const std::string& s : split(a.bus, ','))
      if (!trim(s).empty()) o.interfaces.push_back(trim(s));
  }
  if (given("--log")) o.log_path = a.log;
  if (given("--base") && !parse_triple(a.base, o.base_x, o.base_y, o.base_yaw)) {
    std::fprintf(stderr, "loom-panda: --base wants x,y,yaw (m, m, rad), got '%s'\n", a.base.c_str());
    return 2;
  }
  if (given("--speed") && !number("--speed", a.speed, o.speed, 0.01, max_execution_speed_m_s)) return 2;
  for (const std::string& v : a.set) {
    const std::size_t eq = v.find('=');
    panda::CubbyFabricParams probe;
    double x = 0;
    if (eq == std::string::npos || !parse_double(v.substr(eq + 1), x) ||
        panda::cubby_fabric_param(probe, v.substr(0, eq).c_str()) == nullptr) {
      std::fprintf(stderr, "loom-panda: --set wants NAME=VALUE with NAME one of:");
      for (const panda::CubbyFabricParamField& f : panda::cubby_fabric_param_fields)
        std::fprintf(stderr, " %s", f.name);
      std::fprintf(stderr, "; got '%s'\n", v.c_str());
      return 2;
    }
    o.fabric_params.emplace_back(v.substr(0, eq), x);
  }
  if (given("--duration") && !number("--duration", a.duration, o.duration_s, 0, 1e6)) return 2;
  if (given("--period-us")) {
    if (!number("--period-us", a.period_us, d, 100, 100000)) return 2;
    o.period_us = static_cast<int>(d);
  }
  if (given("--dwell") && !number("--dwell", a.dwell, o.dwell_s, 0, 60)) return 2;
  if (given("--target-timeout") && !number("--target-timeout", a.target_timeout, o.target_timeout_s, 0.1, 3600))
    return 2;
  if (given("--priority")) {
    if (!number("--priority", a.priority, d, 0, 99)) return 2;
    o.priority = static_cast<int>(d);
  }
  if (given("--cpu")) {
    if (!number("--cpu", a.cpu, d, 0, 4095)) return 2;
    o.cpu = static_cast<int>(d);
  }
  if (given("--max-late")) {
    if (!number("--max-late", a.max_late, d, 0, 1e6)) return 2;
    o.max_late = static_cast<int>(d);
  }
  for (const std::string& v : a.dcf) {
    const std::size_t eq = v.find('=');
    int joint = 0;
    if (eq != std::string::npos && eq > 0 && v.find_first_not_of("0123456789") == eq) {
      joint = std::atoi(v.substr(0, eq).c_str());
      if (joint < 1 || joint > joint_count) {
        std::fprintf(stderr, "loom-panda: --dcf JOINT=FILE needs a joint 1..%d\n", joint_count);
        return 2;
      }
    }
    o.dcf_files.emplace_back(joint, joint > 0 ? v.substr(eq + 1) : v);
  }
  if (given("--actuators")) {
    if (a.actuators != "cia402" && a.actuators != "mit") {
      std::fprintf(stderr, "loom-panda: --actuators is cia402 or mit, got '%s'\n", a.actuators.c_str());
      return 2;
    }
    o.mit = a.actuators == "mit";
  }
  if (given("--buses")) {
    if (!number("--buses", a.buses, d, 1, static_cast<double>(controller::panda_max_buses))) return 2;
    o.buses = static_cast<int>(d);
  }
  return -1;
}

std::string describe_startup(const StartupFailure& f, const BusConfig& cfg,
                             const std::vector<std::string>& ifs) {
  char buf[512];
  const char* joint = f.joint >= 0 ? cfg.joints[static_cast<std::size_t>(f.joint)].name : "?";
  const std::string bus = f.bus < ifs.size() ? ifs[f.bus] : std::to_string(f.bus);
  switch (f.error) {
    case StartupError::no_boot_up:
      std::snprintf(
          buf, sizeof buf,
          "drive %s (node %u on %s) sent no boot-up message after %u NMT reset communication commands: "
          "check that the drive (or loom-sim) runs on %s, its node id and its power",
          joint, f.node, bus.c_str(), static_cast<unsigned>(f.attempts), bus.c_str());
      break;
    case StartupError::sdo_write_failed:
      if (f.maps_object) {
        bool receive = false;
        const unsigned pdo = canopen::pdo_number_of(f.object.index, receive);
        std::snprintf(buf, sizeof buf,
                      "drive %s (node %u on %s) refused to map 0x%04X:%02X into %s%u (start-up write "
                      "0x%04X:%02X = 0x%08X): %s (0x%08X)",
                      joint, f.node, bus.c_str(), f.mapped_object.index, f.mapped_object.sub,
                      receive ? "RPDO" : "TPDO", pdo, f.object.index, f.object.sub, static_cast<unsigned>(f.value),
                      canopen::sdo_abort_description(f.abort_code), static_cast<unsigned>(f.abort_code));
      } else {
        std::snprintf(buf, sizeof buf,
                      "drive %s (node %u on %s) refused start-up write 0x%04X:%02X = 0x%X: %s (0x%08X)", joint,
                      f.node, bus.c_str(), f.object.index, f.object.sub, static_cast<unsigned>(f.value),
                      canopen::sdo_abort_description(f.abort_code), static_cast<unsigned>(f.abort_code));
      }
      break;
    case StartupError::wrong_device_type:
      std::snprintf(buf, sizeof buf,
                    "drive %s (node %u on %s) is not the device expected: device type 0x1000 is 0x%08X, "
                    "expected 0x%08X (a CiA 402 drive has 402 = 0x0192 in the low 16 bits)",
                    joint, f.node, bus.c_str(), static_cast<unsigned>(f.read_value), static_cast<unsigned>(f.value));
      break;
    case StartupError::wrong_identity: {
      const char* field = canopen::identity_field_name(f.object);
      std::snprintf(buf, sizeof buf,
                    "drive %s (node %u on %s) is not the device expected: %s 0x%04X:%02X is 0x%08X, expected "
                    "0x%08X",
                    joint, f.node, bus.c_str(), field != nullptr ? field : "identity", f.object.index,
                    f.object.sub, static_cast<unsigned>(f.read_value), static_cast<unsigned>(f.value));
      break;
    }
    case StartupError::identity_unreadable:
      std::snprintf(buf, sizeof buf, "drive %s (node %u on %s) refused the read of 0x%04X:%02X: %s (0x%08X)",
                    joint, f.node, bus.c_str(), f.object.index, f.object.sub,
                    canopen::sdo_abort_description(f.abort_code), static_cast<unsigned>(f.abort_code));
      break;
    case StartupError::actuator_no_reply:
      std::snprintf(buf, sizeof buf,
                    "MIT actuator %s (motor id %u on %s) did not answer enter motor mode after %u frames: "
                    "check that the actuator (or loom-sim --actuators mit) runs on %s, its motor id and its power",
                    joint, f.node, bus.c_str(), static_cast<unsigned>(f.attempts), bus.c_str());
      break;
    case StartupError::invalid_configuration:
      std::snprintf(buf, sizeof buf, "drive %s (node %u): %s", joint, f.node, to_string(f.error));
      break;
    case StartupError::sdo_write_unanswered:
      std::snprintf(buf, sizeof buf,
                    "drive %s (node %u on %s) did not answer start-up write 0x%04X:%02X in %u attempts: "
                    "check the bus and the drive",
                    joint, f.node, bus.c_str(), f.object.index, f.object.sub,
                    static_cast<unsigned>(f.attempts));
      break;
    case StartupError::rebooted_while_configuring:
      std::snprintf(buf, sizeof buf,
                    "drive %s (node %u on %s) sent %u boot-up messages during its start-up writes (the "
                    "last during 0x%04X:%02X) and lost its configuration each time: check the drive's "
                    "power and its own fault log",
                    joint, f.node, bus.c_str(), static_cast<unsigned>(f.attempts), f.object.index,
                    f.object.sub);
      break;
    case StartupError::enable_failed:
      if (f.joint < 0)
        std::snprintf(buf, sizeof buf,
                      "the bus configuration does not match the buses given (one per bus, CiA 402)");
      else
        std::snprintf(buf, sizeof buf, "drive %s (node %u on %s) could not be enabled: %s", joint, f.node,
                      bus.c_str(), cia402::to_string(f.drive_status));
      break;
    case StartupError::supervisor_refused:
      std::snprintf(buf, sizeof buf, "the supervisor refused to enable: %s (joint %d)",
                    supervisor::to_string(f.supervisor_reason), f.joint + 1);
      break;
    case StartupError::invalid_execution_speed:
      std::snprintf(buf, sizeof buf, "%s (the model's speed is not one this controller runs)",
                    to_string(f.error));
      break;
    case StartupError::none:
      std::snprintf(buf, sizeof buf, "none");
      break;
  }
  return buf;
}

/// The executive's phases, forwarded to the controller; each SYNC's send timed on the clock.
struct PandaCycle {
  PandaController* controller = nullptr;
  rt::MonotonicClock* clock = nullptr;
  exec::IntervalMeter* sync_intervals = nullptr;
  void receive(const exec::CycleContext& c) { controller->receive(c.wake_ns); }
  void transmit(const exec::CycleContext&) { controller->transmit(); }
  void sync(const exec::CycleContext&) {
    const std::uint64_t before = controller->syncs_sent();
    const std::uint64_t t = clock->now_ns();
    controller->sync();
    if (controller->syncs_sent() != before) sync_intervals->record(t, clock->now_ns() - t);
  }
  void estimate(const exec::CycleContext&) { controller->estimate(); }
  void supervise_pre(const exec::CycleContext&) { controller->supervise_pre(); }
  void compute(const exec::CycleContext&) { controller->compute(); }
  void supervise_post(const exec::CycleContext&) { controller->supervise_post(); }
  void on_timing_fault(const exec::TimingFault&) { controller->on_timing_fault(); }
};

void print_event(const ControllerEvent& e, const ControllerReport& r, const std::vector<std::string>& ifs,
                 const BusConfig& cfg) {
  const double t = static_cast<double>(e.time_ns - r.start_ns) * 1e-9;
  const std::size_t n = r.target_count;
  switch (e.kind) {
    case EventKind::phase_changed:
      std::printf("[%8.3f s] phase: %s\n", t, to_string(e.phase));
      break;
    case EventKind::target_started:
      std::printf("[%8.3f s] target %d/%zu %s: moving\n", t, e.target + 1, n,
                  r.targets[static_cast<std::size_t>(e.target)].target.name.data());
      break;
    case EventKind::target_reached:
      std::printf("target %d/%zu %s reached in %.2f s, clearance %.3f m, error %.4f m\n", e.target + 1, n,
                  r.targets[static_cast<std::size_t>(e.target)].target.name.data(),
                  static_cast<double>(e.time_s), static_cast<double>(e.clearance_m),
                  static_cast<double>(e.error_m));
      break;
    case EventKind::target_missed: {
      const TargetResult& tr = r.targets[static_cast<std::size_t>(e.target)];
      if (tr.refusal != TargetRefusal::none)
        std::printf("target %d/%zu %s REFUSED: %s; the next one is taken\n", e.target + 1, n,
                    tr.target.name.data(), to_string(tr.refusal));
      else
        std::printf("target %d/%zu %s MISSED after %.2f s (still %.3f m away)\n", e.target + 1, n,
                    tr.target.name.data(), static_cast<double>(e.time_s), static_cast<double>(e.error_m));
      break;
    }
    case EventKind::stop_requested:
      std::printf("[%8.3f s] stop requested: safe stop, then quick stop of the drives\n", t);
      break;
    case EventKind::supervisor_stop:
      std::printf("[%8.3f s] supervisor stop: %s (joint %d", t, supervisor::to_string(e.reason),
                  r.supervisor_joint + 1);
      if (r.supervisor_emcy_code != 0)
        std::printf(", EMCY 0x%04X: %s", r.supervisor_emcy_code,
                    canopen::emcy_class_name(r.supervisor_emcy_code));
      std::printf(")\n");
      break;
    case EventKind::startup_failed:
      for (std::size_t i = 0; i < r.startup_failure_count; ++i)
        std::fprintf(stderr, "loom-panda: start-up failed: %s\n",
                     describe_startup(r.startup_failures[i], cfg, ifs).c_str());
      break;
    case EventKind::startup_emcy:
      std::printf("[%8.3f s] EMCY during the start-up (%s): joint %d, code 0x%04X: %s\n", t, to_string(e.phase),
                  e.joint + 1, e.emcy_code, canopen::emcy_class_name(e.emcy_code));
      break;
    case EventKind::finished:
      std::printf("[%8.3f s] finished: %s\n", t, to_string(r.outcome));
      break;
  }
  std::fflush(stdout);
}

int print_summary(const ControllerReport& r, const exec::ExecutiveStats* st, const exec::IntervalMeter* sync,
                  const Options& o, const BusConfig& bus_config, const busplan::Plan<max_buses>& plan) {
  auto stdout_sink = [](const char* s) { std::fputs(s, stdout); };
  static const exec::LatencyHistogram empty_histogram;
  const exec::LatencyHistogram& wl = st != nullptr ? st->wake_latency : empty_histogram;
  // Summary.
  std::printf("\nsummary: %s\n", to_string(r.outcome));
  std::printf("  targets reached %zu/%zu (missed %zu", r.targets_reached, r.target_count, r.targets_missed);
  if (r.targets_refused > 0) std::printf(", %zu of them refused before any motion", r.targets_refused);
  std::printf(")\n");
  for (std::size_t i = 0; i < r.target_count; ++i) {
    const TargetResult& t = r.targets[i];
    if (t.refusal != TargetRefusal::none) {
      std::printf("    %2zu %-22s REFUSED  %s\n", i + 1, t.target.name.data(), to_string(t.refusal));
      continue;
    }
    std::printf("    %2zu %-22s %-8s %7.2f s  clearance %.3f m  error %.4f m  path %.3f m\n", i + 1,
                t.target.name.data(),
                t.outcome == TargetOutcome::reached  ? "reached"
                : t.outcome == TargetOutcome::missed ? "MISSED"
                                                     : "not run",
                static_cast<double>(t.time_s),
                static_cast<double>(t.outcome == TargetOutcome::pending ? 0 : t.min_clearance_m),
                static_cast<double>(t.final_error_m), static_cast<double>(t.path_length_m));
  }
  std::printf("  minimum clearance %.3f m (fabric collision spheres vs cubby walls)\n",
              static_cast<double>(r.min_clearance_m));
  std::printf(
      "  supervisor %s%s%s, drives %s\n", supervisor::to_string(r.supervisor_state),
      r.supervisor_reason != supervisor::Reason::none ? ", first fault: " : "",
      r.supervisor_reason != supervisor::Reason::none ? supervisor::to_string(r.supervisor_reason) : "",
      r.drives_quick_stopped ? "quick-stopped"
      : !r.drives_enabled    ? "never enabled"
                             : "NOT all quick-stopped");
  if (r.outcome == Outcome::startup_failed) {
    for (std::size_t i = 0; i < r.startup_failure_count; ++i)
      std::printf("  start-up failure: %s\n",
                  describe_startup(r.startup_failures[i], bus_config, o.interfaces).c_str());
    if (r.nodes_sent_to_pre_operational)
      std::printf("  every drive was sent NMT enter pre-operational (no PDOs) after the failure\n");
  }
  for (std::size_t i = 0; i < r.startup_emcy_count && i < r.startup_emcys.size(); ++i) {
    const controller::StartupEmcy& e = r.startup_emcys[i];
    std::printf("  EMCY during the start-up (%s): joint %d (node %u), code 0x%04X (%s), error register 0x%02X\n",
                cia402::to_string(e.phase), e.joint + 1, e.node, e.error_code, canopen::emcy_class_name(e.error_code),
                e.error_register);
  }
  std::printf("  NMT start-up: %u resets sent again after no boot-up message\n",
              static_cast<unsigned>(r.nmt_retries));
  std::printf(
      "  SDO start-up: %u requests retried after a timeout, %u late answers rejected, %u drives configured "
      "again after a reboot\n",
      static_cast<unsigned>(r.sdo_retries), static_cast<unsigned>(r.sdo_stale_responses),
      static_cast<unsigned>(r.sdo_reconfigurations));
  std::printf("  trajectory: max velocity %.0f %%, acceleration %.0f %%, jerk %.0f %% of the Panda limits\n",
              static_cast<double>(r.max_velocity_ratio) * 100,
              static_cast<double>(r.max_acceleration_ratio) * 100,
              static_cast<double>(r.max_jerk_ratio) * 100);
  const double cycles = static_cast<double>(std::max<std::uint64_t>(r.cycles, 1));
  for (std::size_t b = 0; b < r.bus_count; ++b) {
    const BusReport& br = r.buses[b];
    const std::uint64_t lost = br.counters.dropped + br.send_failures;
    std::printf(
        "  bus %s (%s): sent %llu, received %llu, lost %llu, unexpected %llu, duplicates %llu, "
        "conflicting %llu, feedback missing %llu, %.1f frames/cycle, planned utilisation %.1f %%\n",
        bus_config.buses[b].name, o.interfaces[b].c_str(), static_cast<unsigned long long>(br.sent),
        static_cast<unsigned long long>(br.received), static_cast<unsigned long long>(lost),
        static_cast<unsigned long long>(br.unexpected), static_cast<unsigned long long>(br.duplicates),
        static_cast<unsigned long long>(br.conflicts), static_cast<unsigned long long>(br.feedback_missing),
        static_cast<double>(br.sent + br.received) / cycles,
        static_cast<double>(plan.buses[b].utilization) * 100.0);
  }
  const double us = 1e-3;
  const auto sync_us = [&](std::uint64_t ns) { return static_cast<double>(ns) * us; };
  if (sync != nullptr && sync->intervals() > 0)
    std::printf(
        "  SYNC on the wire, by its send times: %llu sent, interval %.1f .. %.1f us (mean %.1f, period %.1f); "
        "deviation from the period mean %.1f, p99 %.1f, max %.1f us; longest send %.1f us\n",
        static_cast<unsigned long long>(sync->events()), sync_us(sync->min_interval_ns()),
        sync_us(sync->max_interval_ns()), sync_us(sync->mean_interval_ns()), sync_us(sync->period_ns()),
        sync_us(sync->mean_deviation_ns()), sync_us(sync->deviation_percentile_ns(exec::p99_ppm)),
        sync_us(sync->max_deviation_ns()), sync_us(sync->max_send_ns()));
  else if (sync == nullptr)
    std::printf("  SYNC: virtual time (lockstep), one every period exactly\n");
  std::printf("\nexecutive (deadline misses = late cycles):\n");
  if (st != nullptr) {
    exec::print_stats(stdout_sink, *st);
  } else {
    std::printf("  (virtual time, lockstep: no wake-up latency; deadlines cannot be missed)\n");
  }
  const double p50 = static_cast<double>(wl.percentile_ns(exec::p50_ppm)) * us;
  const double p99 = static_cast<double>(wl.percentile_ns(exec::p99_ppm)) * us;
  const double p999 = static_cast<double>(wl.percentile_ns(exec::p999_ppm)) * us;
  const double pmax = static_cast<double>(wl.max_ns()) * us;

  if (o.json) {
    // Fields in this order, numbers rounded as the text above prints them.
    auto rounded = [](double x, double scale) { return std::round(x * scale) / scale; };
    nlohmann::ordered_json times = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < r.target_count; ++i) times.push_back(rounded(static_cast<double>(r.targets[i].time_s), 1e3));
    nlohmann::ordered_json buses = nlohmann::ordered_json::array();
    for (std::size_t b = 0; b < r.bus_count; ++b) {
      const BusReport& br = r.buses[b];
      buses.push_back({{"name", bus_config.buses[b].name},
                       {"interface", o.interfaces[b]},
                       {"sent", br.sent},
                       {"received", br.received},
                       {"lost", br.counters.dropped + br.send_failures},
                       {"unexpected", br.unexpected},
                       {"duplicates", br.duplicates},
                       {"conflicts", br.conflicts},
                       {"planned_utilization", rounded(static_cast<double>(plan.buses[b].utilization), 1e4)}});
    }
    nlohmann::ordered_json j{{"program", "loom-panda"},
                                   {"outcome", to_string(r.outcome)},
                                   {"targets", r.target_count},
                                   {"reached", r.targets_reached},
                                   {"missed", r.targets_missed},
                                   {"refused", r.targets_refused},
                                   {"min_clearance_m", rounded(static_cast<double>(r.min_clearance_m), 1e4)},
                                   {"deadline_misses", r.deadline_misses},
                                   {"cycles", r.cycles},
                                   {"nmt_retries", r.nmt_retries},
                                   {"sdo_retries", r.sdo_retries},
                                   {"sdo_stale_responses", r.sdo_stale_responses},
                                   {"sdo_reconfigurations", r.sdo_reconfigurations},
                                   {"wake_p50_us", rounded(p50, 10)},
                                   {"wake_p99_us", rounded(p99, 10)},
                                   {"wake_p999_us", rounded(p999, 10)},
                                   {"wake_max_us", rounded(pmax, 10)},
                                   {"supervisor", supervisor::to_string(r.supervisor_state)},
                                   {"supervisor_reason", supervisor::to_string(r.supervisor_reason)},
                                   {"drives_enabled", r.drives_enabled},
                                   {"quick_stopped", r.drives_quick_stopped},
                                   {"startup_failures", r.startup_failure_count},
                                   {"startup_emcys", r.startup_emcy_count},
                                   {"nodes_pre_operational", r.nodes_sent_to_pre_operational},
                                   {"time_per_target_s", times},
                                   {"buses", buses}};
    if (sync != nullptr)
      j["sync"] = {{"sent", sync->events()},
                   {"period_us", rounded(sync_us(sync->period_ns()), 10)},
                   {"interval_min_us", rounded(sync_us(sync->min_interval_ns()), 10)},
                   {"interval_mean_us", rounded(sync_us(sync->mean_interval_ns()), 10)},
                   {"interval_max_us", rounded(sync_us(sync->max_interval_ns()), 10)},
                   {"deviation_mean_us", rounded(sync_us(sync->mean_deviation_ns()), 10)},
                   {"deviation_p99_us", rounded(sync_us(sync->deviation_percentile_ns(exec::p99_ppm)), 10)},
                   {"deviation_max_us", rounded(sync_us(sync->max_deviation_ns()), 10)},
                   {"send_max_us", rounded(sync_us(sync->max_send_ns()), 10)}};
    std::printf("%s\n", j.dump().c_str());
  }
  std::fflush(stdout);
  const bool ok =
      r.outcome == Outcome::completed || (r.outcome == Outcome::stopped_on_request && r.targets_missed == 0);
  return ok && r.targets_missed == 0 ? 0 : 1;
}

#if LOOM_PANDA_HAVE_SIM
/// --log FILE.csv: the replay page's data as FILE.replay.json (docs/replay.md); false if it cannot be
/// written.
bool write_replay(sim::replay::ControllerReplay& replay, const Options& o, const ControllerReport& r,
                  std::size_t contacts) {
  sim::replay::ReplayRunInfo& info = replay.recorder().info();
  char speed[32];
  std::snprintf(speed, sizeof speed, "%.2f", o.speed);
  info.label = std::string("loom-panda ") + speed + " m/s";
  info.program = std::string("loom-panda --virtual --speed ") + speed + " --targets " + o.targets;
  info.csv = o.log_path.substr(o.log_path.find_last_of('/') + 1);
  info.facts = {
      {"outcome", to_string(r.outcome)},
      {"targets reached", std::to_string(r.targets_reached) + " of " + std::to_string(r.target_count)},
      {"simulator contacts", std::to_string(contacts)}};
  const std::string path = sim::replay::replay_path_for(o.log_path);
  if (const std::string error = replay.recorder().write(path); !error.empty()) {
    std::fprintf(stderr, "loom-panda: %s\n", error.c_str());
    return false;
  }
  std::printf("replay data: %s (the page: scripts/replay %s)\n", path.c_str(), path.c_str());
  return true;
}

/// --virtual: the controller and sim's simulated arm in lockstep on the
/// in-process virtual bus (virtual time: as fast as the host runs).
int run_virtual(const Options& o, const BusConfig& bus_config, const panda::CubbyFabricModel& model,
                const std::vector<Target>& targets, const ControllerOptions& copt,
                const busplan::Plan<max_buses>& plan) {
  using Harness = Lockstep<sim::arm::SimulatedArm, sim::arm::SimulatedArmConfig>;
  sim::arm::SimulatedArmConfig arm;
  arm.buses = bus_config;
  for (int j = 0; j < joint_count; ++j) arm.q0(j) = model.default_configurations[2](j);  // hand in front
  auto h = std::make_unique<Harness>(model, copt, bus_config, arm);
  // Cannot fail: main() checked that there are 1 to max_targets, and the controller is idle.
  (void)h->controller().set_targets(targets);
  if (!o.log_path.empty() && !h->drives().open_log(o.log_path.c_str())) {
    std::fprintf(stderr, "loom-panda: cannot write %s\n", o.log_path.c_str());
    return 2;
  }
  // The simulator's independent contact check: its capsules of the arm against
  // the cubby walls of the fabric's own scene (for the chosen base).
  const sim::scene::Scene scene = sim::scene::scene_from_cubbies(model.scene);
  h->drives().set_scene(scene);
  std::size_t contacts_reported = 0;
  auto print_contacts = [&] {
    const sim::scene::ContactMonitor* monitor = h->drives().contacts();
    for (; monitor != nullptr && contacts_reported < monitor->events().size(); ++contacts_reported) {
      const sim::scene::ContactEvent& c = monitor->events()[contacts_reported];
      std::printf("CONTACT t = %.3f s  %s  with %s  depth %.1f mm\n", static_cast<double>(c.time_ns) * 1e-9,
                  sim::scene::panda_link_name(c.link), scene.boxes[c.box].name.c_str(), c.depth_m * 1e3);
    }
  };
  std::printf(
      "virtual bus: the simulated arm (sim/arm) in lockstep, virtual time; contacts checked against %zu "
      "walls\n",
      scene.boxes.size());
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // --log: the replay page's data (sim/replay), written beside the CSV at the end.
  std::unique_ptr<sim::replay::ControllerReplay> replay;
  if (!o.log_path.empty())
    replay = std::make_unique<sim::replay::ControllerReplay>(model, targets);
  // A refused start finishes the controller: its events and report below say why, and the exit
  // status follows its outcome.
  (void)h->start();
  const double limit_s = o.duration_s > 0
                             ? o.duration_s
                             : static_cast<double>(targets.size()) * (o.target_timeout_s + o.dwell_s) + 10;
  const auto max_cycles = static_cast<std::uint64_t>(limit_s * 1e9 / static_cast<double>(copt.period_ns));
  ControllerEvent e;
  bool stop_sent = false;
  for (std::uint64_t k = 0; !h->controller().finished() && k < max_cycles + 10'000; ++k) {
    const std::uint64_t arm_ns = h->drives().time_ns();
    h->step();
    // A sample per cycle of the arm's, at the arm's time, as its CSV has a row per cycle: the arm
    // moves on a SYNC, and there is none before the drives are configured for the set-point
    // counter, nor after the end.
    if (replay && h->drives().time_ns() != arm_ns)
      replay->on_cycle(double(h->drives().time_ns()) * 1e-9, h->drives().state().q, h->controller());
    if (!stop_sent && (g_stop_signal != 0 || k >= max_cycles)) {
      if (g_stop_signal != 0)
        std::printf("\nloom-panda: %s received\n", g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM");
      h->controller().request_stop();
      stop_sent = true;
    }
    while (h->controller().poll_event(e)) {
      print_event(e, h->controller().last_report(), o.interfaces, bus_config);
      if (replay) replay->on_event(e);
    }
    print_contacts();
  }
  while (h->controller().poll_event(e)) {
    print_event(e, h->controller().last_report(), o.interfaces, bus_config);
    if (replay) replay->on_event(e);
  }
  print_contacts();
  if (replay && !write_replay(*replay, o, h->controller().report(), contacts_reported)) return 2;
  const int rc = print_summary(h->controller().report(), nullptr, nullptr, o, bus_config, plan);
  if (contacts_reported > 0) {
    // A CONTACT line gives the depth when the contact began; the deepest point comes later.
    const sim::scene::ContactMonitor* monitor = h->drives().contacts();
    std::fprintf(stderr,
                 "loom-panda: the simulator reported %zu contact(s) with the cubby walls, deepest %.1f mm\n",
                 contacts_reported, monitor != nullptr ? monitor->max_depth() * 1e3 : 0.0);
    return rc != 0 ? rc : 4;
  }
  return rc;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int rc = parse_args(argc, argv, o); rc >= 0) return rc;

  // The bus plan: the controller prints what it uses and refuses one that does not fit.
  BusConfig bus_config = controller::panda_default_config();
  if (o.mit || o.buses > 0) {
    // MIT actuators are classic CAN; the joints in order over the buses, as loom-sim spreads them.
    const std::size_t n = o.buses > 0        ? static_cast<std::size_t>(o.buses)
                          : o.virtual_bus ? controller::panda_max_buses
                                          : std::max<std::size_t>(o.interfaces.size(), 1);
    bus_config = controller::make_panda_config(n, !o.mit, o.mit ? busplan::Protocol::mit : busplan::Protocol::cia402);
  }
  if (!o.sync_counter) bus_config = busplan::without_setpoint_counter(bus_config);
  bus_config.cycle_ns = static_cast<std::uint64_t>(o.period_us) * 1000u;
  for (std::size_t j = 0; j < bus_config.joint_count; ++j)
    bus_config.joints[j].drive.cycle_us = static_cast<std::uint32_t>(o.period_us);
  // --dcf: the drives' start-up configurations, read and parsed now, kept for the whole run (the
  // controller's DriveConfig::configuration points into them).
  static std::array<canopen::DeviceConfiguration<cia402::configuration_write_capacity>, joint_count> dcf_config{};
  for (const auto& [joint, path] : o.dcf_files) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "loom-panda: cannot read --dcf %s: %s\n", path.c_str(), std::strerror(errno));
      return 2;
    }
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (int j = 0; j < joint_count; ++j) {
      if (joint != 0 && joint != j + 1) continue;
      cia402::DriveConfig& d = bus_config.joints[static_cast<std::size_t>(j)].drive;
      const auto parsed = canopen::parse_dcf<cia402::configuration_write_capacity>(text, d.node_id);
      if (!parsed.status.ok()) {
        std::fprintf(stderr, "loom-panda: %s:%zu: %s\n", path.c_str(), parsed.status.line,
                     canopen::to_string(parsed.status.error));
        return 2;
      }
      dcf_config[static_cast<std::size_t>(j)] = parsed.config;
      d.identity = dcf_config[static_cast<std::size_t>(j)].identity;
      d.configuration = std::span<const canopen::SdoWrite>(dcf_config[static_cast<std::size_t>(j)].writes.writes.data(),
                                                           dcf_config[static_cast<std::size_t>(j)].writes.count);
      std::printf("loom-panda: joint %d (node %u): %zu start-up writes from %s\n", j + 1, d.node_id,
                  dcf_config[static_cast<std::size_t>(j)].writes.count, path.c_str());
    }
  }
  const auto plan = busplan::compute_plan(bus_config);
  programs::print_plan_table(stdout, bus_config, plan);
  if (!plan.fits()) {
    std::fprintf(stderr, "loom-panda: the bus plan does not fit at a %d us period (see above)\n",
                 o.period_us);
    return 2;
  }
  if (o.virtual_bus) o.interfaces = {"virtual0", "virtual1", "virtual2", "virtual3"};
  o.interfaces.resize(std::min(o.interfaces.size(), std::max<std::size_t>(bus_config.bus_count, 1)));
  if (o.interfaces.size() != bus_config.bus_count) {
    std::fprintf(stderr, "loom-panda: the bus plan has %zu buses, --bus gave %zu interfaces\n",
                 bus_config.bus_count, o.interfaces.size());
    return 2;
  }

  // Model and targets (allocation here, before the loop).
  panda::CubbyFabricParams params;
  params.desired_speed_m_s = Scalar(o.speed);
  for (const auto& [name, value] : o.fabric_params)
    *panda::cubby_fabric_param(params, name.c_str()) = Scalar(value);
  const panda::BasePose base{Scalar(o.base_x), Scalar(o.base_y), Scalar(o.base_yaw)};
  auto model = std::make_unique<panda::CubbyFabricModel>(panda::make_cubby_fabric_model(base, params));
  std::vector<Target> targets;
  std::string error;
  if (!o.targets_file.empty()) {
    std::ifstream in(o.targets_file);
    if (!in) {
      std::fprintf(stderr, "loom-panda: cannot read --targets-file %s: %s\n", o.targets_file.c_str(),
                   std::strerror(errno));
      return 2;
    }
    std::string line;
    while (std::getline(in, line)) {
      line = trim(line.substr(0, line.find('#')));
      if (!line.empty() && !add_targets(model->scene, line, targets, error)) {
        std::fprintf(stderr, "loom-panda: %s: %s\n", o.targets_file.c_str(), error.c_str());
        return 2;
      }
    }
  } else if (!add_targets(model->scene, o.targets, targets, error)) {
    std::fprintf(stderr, "loom-panda: %s\n", error.c_str());
    return 2;
  }
  if (targets.empty() || targets.size() > max_targets) {
    std::fprintf(stderr, "loom-panda: give 1 to %zu targets (got %zu)\n", max_targets, targets.size());
    return 2;
  }

  ControllerOptions copt;
  copt.period_ns = static_cast<std::uint64_t>(o.period_us) * 1000u;
  copt.dwell_ns = static_cast<std::uint64_t>(o.dwell_s * 1e9);
  copt.target_time_limit_ns = static_cast<std::uint64_t>(o.target_timeout_s * 1e9);
  if (o.virtual_bus) {
#if LOOM_PANDA_HAVE_SIM
    return run_virtual(o, bus_config, *model, targets, copt, plan);
#else
    std::fprintf(stderr,
                 "loom-panda: --virtual needs the simulated arm (sim/arm), which this build does not have\n");
    return 2;
#endif
  }

  // Buses.
  static socketcan::SocketCanBus sockets[max_buses];
  std::array<can::Bus*, max_buses> buses{};
  for (std::size_t b = 0; b < o.interfaces.size(); ++b) {
    if (sockets[b].open(o.interfaces[b].c_str()) != socketcan::OpenStatus::ok) {
      std::fprintf(stderr, "loom-panda: cannot open CAN interface %s: %s\n", o.interfaces[b].c_str(),
                   sockets[b].error_message());
      std::fprintf(
          stderr,
          "  without CAN hardware: run loom-sim and loom-panda under scripts/vcan, which brings up vcan0 "
          "and vcan1:\n    scripts/vcan -- sh -c 'build/bin/loom-sim vcan0 vcan1 & build/bin/loom-panda'\n");
      return 3;
    }
    buses[b] = &sockets[b];
    std::printf("bus %s: %s, %s\n", bus_config.buses[b].name, o.interfaces[b].c_str(),
                sockets[b].fd_enabled() ? "CAN FD" : "classic CAN");
  }

  static std::unique_ptr<PandaController> controller;
  controller = std::make_unique<PandaController>(
      std::span<can::Bus* const>(buses.data(), o.interfaces.size()), *model, copt, bus_config);
  // Cannot fail: checked above that there are 1 to max_targets, and the controller is idle.
  (void)controller->set_targets(targets);
  std::printf("tour: %zu targets, speed %.2f m/s, base (%.3f, %.3f, %.3f)\n", targets.size(), o.speed,
              o.base_x, o.base_y, o.base_yaw);

  // Real-time set-up, each step reported.
  rt::RtSetup setup;
  auto stdout_sink = [](const char* s) { std::fputs(s, stdout); };
  if (o.rt) {
    rt::RtOptions ro;
    ro.fifo_priority = o.priority;
    ro.cpu = o.cpu;
    setup.apply_and_print(ro, stdout_sink);
  } else {
    std::printf("real-time setup skipped (--no-rt)\n");
  }

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  static rt::MonotonicClock clock;
  static exec::IntervalMeter sync_intervals(copt.period_ns);
  static PandaCycle cycle;
  cycle.controller = controller.get();
  cycle.clock = &clock;
  cycle.sync_intervals = &sync_intervals;
  exec::ExecutiveConfig ecfg;
  ecfg.period_ns = copt.period_ns;
  ecfg.max_consecutive_misses = static_cast<std::uint32_t>(o.max_late);
  static std::unique_ptr<exec::Executive<rt::MonotonicClock, PandaCycle>> executive;
  executive = std::make_unique<exec::Executive<rt::MonotonicClock, PandaCycle>>(clock, cycle, ecfg);
  std::fflush(stdout);

  executive->start();
  const std::uint64_t t0 = clock.now_ns();
  (void)controller->start(t0);  // a refusal finishes it: reported below, as in run_virtual
  const std::uint64_t duration_ns = static_cast<std::uint64_t>(o.duration_s * 1e9);
  std::uint64_t stop_at_ns = 0;
  bool stop_sent = false;
  ControllerEvent e;
  while (!controller->finished()) {
    executive->step();
    controller->set_deadline_misses(executive->stats().late_cycles);
    const std::uint64_t now = clock.now_ns();
    if (!stop_sent && (g_stop_signal != 0 || (duration_ns != 0 && now - t0 > duration_ns))) {
      if (g_stop_signal != 0)
        std::printf("\nloom-panda: %s received\n", g_stop_signal == SIGINT ? "SIGINT" : "SIGTERM");
      controller->request_stop();
      stop_sent = true;
      stop_at_ns = now;
    }
    while (controller->poll_event(e)) print_event(e, controller->last_report(), o.interfaces, bus_config);
    if (stop_sent && now - stop_at_ns > 5'000'000'000ull) {
      std::fprintf(stderr,
                   "loom-panda: the drives did not stop within 5 s of the request; leaving the loop\n");
      break;
    }
  }
  while (controller->poll_event(e)) print_event(e, controller->last_report(), o.interfaces, bus_config);
  const ControllerReport& r = controller->report();
  const exec::ExecutiveStats& st = executive->stats();

  return print_summary(r, &st, &sync_intervals, o, bus_config, plan);
}
