#pragma once
// Host-only: the bus plan as a human-readable table and as one JSON object.
// Used by loom-busplan and by the controller program to print the plan it uses.
// Allocates (std::string, nlohmann-json): host code, never linked into firmware.
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "loom/platform/busplan/busplan.hpp"

namespace loom::busplan {

/// {"buses":[{"name":...,"bitrate":...,"fd":...,"frames_per_cycle":...,"utilization":...}],"fits":...}
/// (fields in this order; utilization rounded to 4 decimals).
template <std::size_t B>
std::string plan_json(const Plan<B>& p) {
  nlohmann::ordered_json buses = nlohmann::ordered_json::array();
  for (std::size_t b = 0; b < p.bus_count; ++b) {
    const BusLoad& l = p.buses[b];
    buses.push_back({{"name", l.bus.name},
                     {"bitrate", static_cast<unsigned>(l.bus.bitrate)},
                     {"fd", l.bus.fd},
                     {"frames_per_cycle", static_cast<unsigned>(l.frames_per_cycle)},
                     {"utilization", std::round(static_cast<double>(l.utilization) * 1e4) / 1e4}});
  }
  return nlohmann::ordered_json{{"buses", buses}, {"fits", p.fits()}}.dump();
}

/// A table, one row per bus, and a verdict line naming the reason if the plan is refused.
template <std::size_t J, std::size_t B>
void print_plan_table(std::FILE* out, const RobotBusConfig<J, B>& cfg, const Plan<B>& p) {
  std::fprintf(out, "bus plan: %zu joints, %zu buses, cycle %.3f ms, limit %.0f %%\n", cfg.joint_count,
               cfg.bus_count, static_cast<double>(cfg.cycle_ns) / 1e6, static_cast<double>(p.limit) * 100.0);
  for (std::size_t j = 0; j < cfg.joint_count; ++j) {
    const JointBusConfig& jc = cfg.joints[j];
    std::array<FrameSpec, 3> frames{};
    const std::size_t n = joint_frames(jc, frames);
    std::fprintf(out, "  %-13s bus %u  %-7s id %3u  frames:", jc.name, static_cast<unsigned>(jc.bus),
                 to_string(jc.protocol),
                 static_cast<unsigned>(jc.protocol == Protocol::mit ? jc.mit_motor_id : jc.drive.node_id));
    for (std::size_t k = 0; k < n; ++k)
      std::fprintf(out, " %u B%s", static_cast<unsigned>(frames[k].len), frames[k].fd ? " FD" : "");
    std::fprintf(out, "\n");
  }
  std::fprintf(out, "  %-6s %10s %10s %4s %7s %12s %8s %s\n", "bus", "bitrate", "data rate", "FD", "frames",
               "busy (us)", "util", "");
  for (std::size_t b = 0; b < p.bus_count; ++b) {
    const BusLoad& l = p.buses[b];
    std::fprintf(
        out, "  %-6s %10u %10u %4s %7u %12.1f %7.1f%% %s\n", l.bus.name, static_cast<unsigned>(l.bus.bitrate),
        static_cast<unsigned>(l.bus.fd ? l.bus.data_bitrate : l.bus.bitrate), l.bus.fd ? "yes" : "no",
        static_cast<unsigned>(l.frames_per_cycle), static_cast<double>(l.busy_ns) / 1e3,
        static_cast<double>(l.utilization) * 100.0, l.fits ? "ok" : "OVER LIMIT");
  }
  if (p.fits()) {
    std::fprintf(out, "plan fits: every bus at or below %.0f %%\n", static_cast<double>(p.limit) * 100.0);
  } else if (p.status == PlanStatus::over_limit) {
    const BusLoad& l = p.buses[p.offending_bus];
    std::fprintf(
        out, "plan refused: bus %s needs %.1f us of every %.1f us cycle (%.1f %%), above the %.0f %% limit\n",
        l.bus.name, static_cast<double>(l.busy_ns) / 1e3, static_cast<double>(p.cycle_ns) / 1e3,
        static_cast<double>(l.utilization) * 100.0, static_cast<double>(p.limit) * 100.0);
  } else {
    std::fprintf(out, "plan refused: %s (joint %zu, bus %zu)\n", to_string(p.status), p.offending_joint + 1,
                 p.offending_bus);
  }
}

}  // namespace loom::busplan
