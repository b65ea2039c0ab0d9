// loom-busplan: print the CAN bus plan of a joint configuration (the default
// Panda one without arguments) as a table, or with --json as one JSON object
// on the last line. Exit status 0 if the plan fits, 2 if it is refused, 1 on usage errors.
// Host program: may allocate.
#include <cstdio>
#include <string>

#include "loom/platform/busplan/busplan.hpp"
#include "loom/platform/busplan/joint_config.hpp"
#include "loom/platform/programs/busplan_report.hpp"
#include "loom/platform/controller/panda_bus_plan.hpp"
#include "loom/platform/programs/command_line.hpp"

namespace {

using namespace loom::busplan;
using loom::programs::plan_json;
using loom::programs::print_plan_table;
using loom::controller::make_panda_config;
using loom::controller::panda_default_config;
using loom::controller::PandaBusConfig;

struct Named {
  const char* name;
  const char* description;
  PandaBusConfig (*make)();
};

const Named configs[] = {
    {"panda", "default: 2 CAN FD buses (1 Mbit/s / 5 Mbit/s), CiA 402 CSP, joints 1-4 | 5-7",
     [] { return panda_default_config(); }},
    {"panda-fd-1", "1 CAN FD bus, CiA 402 CSP", [] { return make_panda_config(1, true); }},
    {"panda-classic-1", "1 classic 1 Mbit/s bus, CiA 402 CSP", [] { return make_panda_config(1, false); }},
    {"panda-classic-2", "2 classic 1 Mbit/s buses, CiA 402 CSP", [] { return make_panda_config(2, false); }},
    {"panda-classic-4", "4 classic 1 Mbit/s buses, CiA 402 CSP", [] { return make_panda_config(4, false); }},
    {"panda-mit-1", "1 classic bus, MIT mode", [] { return make_panda_config(1, false, Protocol::mit); }},
    {"panda-mit-2", "2 classic buses, MIT mode", [] { return make_panda_config(2, false, Protocol::mit); }},
    {"panda-mit-4", "4 classic buses, MIT mode", [] { return make_panda_config(4, false, Protocol::mit); }},
};

void usage(std::FILE* out) {
  std::fprintf(
      out,
      "usage: loom-busplan [--json] [--config NAME] [--limit PERCENT] [--cycle-us US]\n"
      "                    [--sync-counter | --no-sync-counter]\n"
      "Compute the worst-case CAN load of one control cycle (a command and the feedback of\n"
      "every joint, plus SYNC on CiA 402 buses) and check it against a utilisation limit.\n"
      "  --json          print the plan as one JSON object on the last line\n"
      "  --config NAME   joint/bus configuration (default: panda)\n"
      "  --limit PERCENT refuse a plan with a bus above this load (default 70)\n"
      "  --cycle-us US   control cycle in microseconds (default 1000)\n"
      "  --sync-counter  SYNC frames carry the 1-byte counter (the CiA 402 configurations do:\n"
      "                  their set-points carry it too, RPDO1 one byte longer)\n"
      "  --no-sync-counter  plain CiA 402 set-points and SYNC without counter (drives without\n"
      "                  the set-point SYNC counter 0x2F00)\n"
      "  --help          this text\n"
      "exit status: 0 plan fits, 2 plan refused, 1 usage error\n"
      "configurations:\n");
  for (const Named& c : configs) std::fprintf(out, "  %-16s %s\n", c.name, c.description);
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  bool sync_counter = false, no_sync_counter = false;
  std::string config_name = "panda";
  double limit_percent = 70.0;
  double cycle_us = 1000.0;
  CLI::App app{"loom-busplan"};
  loom::programs::configure(app);
  app.add_flag("--json", json);
  app.add_flag("--sync-counter", sync_counter);
  app.add_flag("--no-sync-counter", no_sync_counter);
  app.add_option("--config", config_name);
  CLI::Option* limit = app.add_option("--limit", limit_percent);
  CLI::Option* cycle = app.add_option("--cycle-us", cycle_us);
  if (const int status = loom::programs::parse(app, argc, argv, [] { usage(stdout); }, 1); status >= 0)
    return status;
  if (limit->count() > 0 && !(limit_percent > 0 && limit_percent <= 100)) {
    std::fprintf(stderr, "loom-busplan: --limit must be a percentage in (0, 100]\n");
    return 1;
  }
  if (cycle->count() > 0 && !(cycle_us >= 1 && cycle_us <= 1e6)) {
    std::fprintf(stderr, "loom-busplan: --cycle-us must be between 1 and 1000000\n");
    return 1;
  }
  if (sync_counter && no_sync_counter) {
    std::fprintf(stderr, "loom-busplan: --sync-counter and --no-sync-counter exclude each other\n");
    return 1;
  }
  const Named* chosen = nullptr;
  for (const Named& c : configs)
    if (config_name == c.name) chosen = &c;
  if (chosen == nullptr) {
    std::fprintf(stderr, "loom-busplan: unknown configuration '%s'; known:", config_name.c_str());
    for (const Named& c : configs) std::fprintf(stderr, " %s", c.name);
    std::fprintf(stderr, "\n");
    return 1;
  }
  PandaBusConfig cfg = chosen->make();
  cfg.cycle_ns = static_cast<std::uint64_t>(cycle_us * 1000.0 + 0.5);
  if (sync_counter) cfg.sync_counter = true;
  if (no_sync_counter) cfg = without_setpoint_counter(cfg);
  const auto plan = compute_plan(cfg, static_cast<loom::Scalar>(limit_percent / 100.0));
  std::printf("configuration %s: %s\n", chosen->name, chosen->description);
  print_plan_table(stdout, cfg, plan);
  if (json) std::printf("%s\n", plan_json(plan).c_str());
  if (!plan.fits()) {
    std::fprintf(stderr, "loom-busplan: plan refused: %s\n", to_string(plan.status));
    return 2;
  }
  return 0;
}
