#pragma once
// Host-only: the bus plan (platform/busplan) as a human-readable table and as one JSON object,
// for the programs that print the plan they use (loom-busplan, loom-panda). Allocates
// (std::string, nlohmann-json): host code, never linked into firmware.
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "loom/platform/busplan/busplan.hpp"

namespace loom::programs {


/// ns of bus time as a share of one cycle.
inline double cycle_share(std::uint64_t ns, std::uint64_t cycle_ns) {
  return cycle_ns == 0 ? 0.0 : static_cast<double>(ns) / static_cast<double>(cycle_ns);
}

/// A share rounded to 4 decimals, as the JSON gives it.
inline double round4(double x) {
  return std::round(x * 1e4) / 1e4;
}

/// {"buses":[{"name":...,"bitrate":...,"fd":...,"frames_per_cycle":...,"heartbeats":...,
///  "heartbeat_utilization":...,"utilization":...,"peak_cycle_utilization":...}],"fits":...}
/// (fields in this order; shares rounded to 4 decimals; utilization includes
/// heartbeat_utilization; peak_cycle_utilization: a cycle with every heartbeat in it).
template <std::size_t B>
std::string plan_json(const busplan::Plan<B>& p) {
  nlohmann::ordered_json buses = nlohmann::ordered_json::array();
  for (std::size_t b = 0; b < p.bus_count; ++b) {
    const busplan::BusLoad& l = p.buses[b];
    buses.push_back({{"name", l.bus.name},
                     {"bitrate", static_cast<unsigned>(l.bus.bitrate)},
                     {"fd", l.bus.fd},
                     {"frames_per_cycle", static_cast<unsigned>(l.frames_per_cycle)},
                     {"heartbeats", static_cast<unsigned>(l.heartbeat_producers)},
                     {"heartbeat_utilization", round4(cycle_share(l.heartbeat_ns, p.cycle_ns))},
                     {"utilization", round4(static_cast<double>(l.utilization))},
                     {"peak_cycle_utilization", round4(cycle_share(l.peak_cycle_ns, p.cycle_ns))}});
  }
  return nlohmann::ordered_json{{"buses", buses}, {"fits", p.fits()}}.dump();
}

/// A table, one row per bus, and a verdict line naming the reason if the plan is refused.
template <std::size_t J, std::size_t B>
void print_plan_table(std::FILE* out, const busplan::RobotBusConfig<J, B>& cfg, const busplan::Plan<B>& p) {
  std::fprintf(out, "bus plan: %zu joints, %zu buses, cycle %.3f ms, limit %.0f %%\n", cfg.joint_count,
               cfg.bus_count, static_cast<double>(cfg.cycle_ns) / 1e6, static_cast<double>(p.limit) * 100.0);
  for (std::size_t j = 0; j < cfg.joint_count; ++j) {
    const busplan::JointBusConfig& jc = cfg.joints[j];
    std::array<busplan::FrameSpec, 3> frames{};
    const std::size_t n = busplan::joint_frames(jc, frames);
    std::fprintf(out, "  %-13s bus %u  %-7s id %3u  frames:", jc.name, static_cast<unsigned>(jc.bus),
                 busplan::to_string(jc.protocol),
                 static_cast<unsigned>(jc.protocol == busplan::Protocol::mit ? jc.mit_motor_id : jc.drive.node_id));
    for (std::size_t k = 0; k < n; ++k)
      std::fprintf(out, " %u B%s", static_cast<unsigned>(frames[k].len), frames[k].fd ? " FD" : "");
    std::fprintf(out, "\n");
  }
  std::fprintf(out, "  %-6s %10s %10s %4s %7s %10s %12s %8s %10s %s\n", "bus", "bitrate", "data rate", "FD",
               "frames", "heartbeat", "busy (us)", "util", "peak cycle", "");
  for (std::size_t b = 0; b < p.bus_count; ++b) {
    const busplan::BusLoad& l = p.buses[b];
    std::fprintf(out, "  %-6s %10u %10u %4s %7u %3u %5.1f%% %12.1f %7.1f%% %9.1f%% %s\n", l.bus.name,
                 static_cast<unsigned>(l.bus.bitrate),
                 static_cast<unsigned>(l.bus.fd ? l.bus.data_bitrate : l.bus.bitrate), l.bus.fd ? "yes" : "no",
                 static_cast<unsigned>(l.frames_per_cycle), static_cast<unsigned>(l.heartbeat_producers),
                 cycle_share(l.heartbeat_ns, p.cycle_ns) * 100.0, static_cast<double>(l.busy_ns) / 1e3,
                 static_cast<double>(l.utilization) * 100.0, cycle_share(l.peak_cycle_ns, p.cycle_ns) * 100.0,
                 l.fits ? "ok" : "OVER LIMIT");
  }
  std::fprintf(out,
               "  (frames: cyclic frames per cycle; heartbeat: drives with 0x1017 > 0 and their share, in util;\n"
               "   peak cycle: a cycle in which every heartbeat falls, not held to the limit)\n");
  if (p.fits()) {
    std::fprintf(out, "plan fits: every bus at or below %.0f %%\n", static_cast<double>(p.limit) * 100.0);
  } else if (p.status == busplan::PlanStatus::over_limit) {
    const busplan::BusLoad& l = p.buses[p.offending_bus];
    std::fprintf(
        out, "plan refused: bus %s needs %.1f us of every %.1f us cycle (%.1f %%), above the %.0f %% limit\n",
        l.bus.name, static_cast<double>(l.busy_ns) / 1e3, static_cast<double>(p.cycle_ns) / 1e3,
        static_cast<double>(l.utilization) * 100.0, static_cast<double>(p.limit) * 100.0);
  } else {
    std::fprintf(out, "plan refused: %s (joint %zu, bus %zu)\n", busplan::to_string(p.status), p.offending_joint + 1,
                 p.offending_bus);
  }
}

}  // namespace loom::programs
