// loom-faults: runs the fault campaign (sim/faults) -- the Panda controller and
// the simulated arm in lockstep on the in-process virtual bus through every
// fault case -- and prints the table of outcomes (or one JSON line), optionally the soak.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "loom/sim/faults/campaign.hpp"

namespace {

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      o += b;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string json_invariants(const loom::faults::Invariants& i) {
  return "{\"command_position_margin_rad\":" + json_number(i.command_position_margin_rad) +
         ",\"command_velocity_ratio\":" + json_number(i.command_velocity_ratio) +
         ",\"command_acceleration_ratio\":" + json_number(i.command_acceleration_ratio) +
         ",\"command_jerk_ratio\":" + json_number(i.command_jerk_ratio) +
         ",\"sim_position_margin_rad\":" + json_number(i.sim_position_margin_rad) +
         ",\"sim_velocity_ratio\":" + json_number(i.sim_velocity_ratio) +
         ",\"contact_depth_m\":" + json_number(i.contact_depth_m) + ",\"contacts\":" +
         std::to_string(i.contacts) + ",\"non_finite\":" + std::to_string(i.non_finite) +
         ",\"judged_cycles\":" + std::to_string(i.judged_cycles) +
         ",\"tracking_gap_rad\":" + json_number(i.tracking_gap_rad) +
         ",\"violated\":" + json_string(loom::faults::describe(i.violated())) + "}";
}

std::string json_case(const loom::faults::CaseResult& r, const char* group) {
  return "{\"id\":" + json_string(r.id) + ",\"group\":" + json_string(group) +
         ",\"fault\":" + json_string(r.fault) + ",\"injected\":" + json_string(r.injected) +
         ",\"expected\":" + json_string(r.expected) + ",\"outcome\":" + json_string(r.outcome) +
         ",\"note\":" + json_string(r.note) + ",\"seen_as\":" + json_string(r.visible_as) +
         ",\"worst\":" + json_string(loom::faults::worst_invariant_text(r.invariants, r.invariants.judged_cycles > 0)) +
         ",\"expected_met\":" + (r.expected_met ? "true" : "false") +
         ",\"visible\":" + (r.visible ? "true" : "false") + ",\"pass\":" + (r.pass() ? "true" : "false") +
         ",\"cycles\":" + std::to_string(r.cycles) + ",\"invariants\":" + json_invariants(r.invariants) + "}";
}

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: loom-faults [--case ID]... [--list] [--soak CYCLES] [--seed N] [--quiet] [--json]\n"
               "\n"
               "Runs the fault campaign: the Panda controller and the simulated arm\n"
               "(virtual CiA 402 drives) in lockstep on the in-process virtual bus, through bus,\n"
               "drive, hostile-input, bad-command and process faults, with the safety invariants\n"
               "(positions inside the limits, commanded velocity/acceleration/jerk and arm velocity\n"
               "within the limits, no contact, no NaN) checked every cycle. Prints one line per\n"
               "case while running, then the Markdown table of the outcomes.\n"
               "\n"
               "  --case ID       run only this case (repeatable; see --list)\n"
               "  --list          list the cases and exit\n"
               "  --soak CYCLES   also run the soak: a cubby tour of CYCLES control cycles with\n"
               "                  random bus faults at a low rate (1000000 = about 17 min of robot time)\n"
               "  --seed N        the soak's fault seed (default 1)\n"
               "  --quiet         only the table\n"
               "  --json          one JSON line instead of the table: every case's columns and\n"
               "                  invariants (docs/results/faults.md is made from it by scripts/report)\n"
               "  --help          this text\n"
               "\n"
               "Exit status: 0 if every case (and the soak) passed, 1 otherwise, 2 on bad arguments.\n");
}

void soak_progress(std::uint64_t done, std::uint64_t total) {
  std::fprintf(stderr, "soak: %llu / %llu cycles\n", static_cast<unsigned long long>(done),
               static_cast<unsigned long long>(total));
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> only;
  unsigned long long soak = 0, seed = 1;
  bool quiet = false, json = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* name) -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "loom-faults: %s needs a value\n", name);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      usage(stdout);
      return 0;
    } else if (a == "--list") {
      for (const loom::faults::CaseInfo& c : loom::faults::campaign_cases())
        std::printf("%-26s %s\n", c.id, c.group);
      return 0;
    } else if (a == "--case") {
      const char* id = value("--case");
      if (loom::faults::find_case(id) == nullptr) {
        std::fprintf(stderr, "loom-faults: no case '%s' (see --list)\n", id);
        return 2;
      }
      only.push_back(id);
    } else if (a == "--soak" || a == "--seed") {
      const char* v = value(a.c_str());
      char* end = nullptr;
      const unsigned long long n = std::strtoull(v, &end, 10);
      if (end == v || *end != '\0') {
        std::fprintf(stderr, "loom-faults: %s wants a whole number, got '%s'\n", a.c_str(), v);
        return 2;
      }
      (a == "--soak" ? soak : seed) = n;
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--json") {
      json = true;
    } else {
      std::fprintf(stderr, "loom-faults: unknown argument '%s' (see --help)\n", a.c_str());
      return 2;
    }
  }

  const loom::panda::CubbyFabricModel model = loom::panda::make_cubby_fabric_model();
  std::vector<loom::faults::CaseResult> results;
  std::string cases_json;
  bool ok = true;
  for (const loom::faults::CaseInfo& c : loom::faults::campaign_cases()) {
    bool wanted = only.empty();
    for (const std::string& id : only) wanted = wanted || id == c.id;
    if (!wanted) continue;
    loom::faults::CaseResult r = c.run(model);
    r.id = c.id;
    ok = ok && r.pass();
    if (!quiet) std::fprintf(stderr, "%s\n", loom::faults::describe(r).c_str());
    cases_json += (cases_json.empty() ? "" : ",") + json_case(r, c.group);
    results.push_back(r);
  }
  if (!json) std::printf("%s", loom::faults::format_table(results).c_str());
  std::string soak_json = "null";
  if (soak > 0) {
    const loom::faults::SoakResult s =
        loom::faults::run_soak(model, soak, seed, quiet ? nullptr : soak_progress);
    ok = ok && s.pass();
    soak_json = "{\"cycles\":" + std::to_string(s.cycles) + ",\"seed\":" + std::to_string(seed) +
                ",\"pass\":" + (s.pass() ? "true" : "false") +
                ",\"summary\":" + json_string(loom::faults::format_soak(s)) +
                ",\"invariants\":" + json_invariants(s.invariants) + "}";
    if (!json) std::printf("\n%s\n", loom::faults::format_soak(s).c_str());
    if (!quiet)
      std::fprintf(stderr, "%s",
                   loom::faults::format_soak_details(s, loom::sim::scene_from_cubbies(model.scene)).c_str());
  }
  if (json) {
    std::size_t passed = 0;
    for (const loom::faults::CaseResult& r : results) passed += r.pass() ? 1 : 0;
    std::printf("{\"cases\":[%s],\"passed\":%zu,\"failed\":%zu,\"soak\":%s}\n", cases_json.c_str(), passed,
                results.size() - passed, soak_json.c_str());
  }
  return ok ? 0 : 1;
}
