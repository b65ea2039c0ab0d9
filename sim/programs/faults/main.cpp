// loom-faults: runs the fault campaign (sim/faults) -- the Panda controller and
// the simulated arm in lockstep on the in-process virtual bus through every
// fault case -- and prints the table of outcomes (or one JSON line), optionally the soak. Host program:
// its command line is parsed by CLI11.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "loom/platform/programs/command_line.hpp"
#include "loom/sim/faults/campaign.hpp"
#include "loom/sim/faults/case_recorder.hpp"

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
               "usage: loom-faults [--case ID]... [--list] [--soak CYCLES] [--seed N] [--out DIR] [--quiet] [--json]\n"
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
               "  --out DIR       write each case's run: case_<ID>.csv (t_s, q1..q7: the simulated arm's\n"
               "                  true state per cycle) and case_<ID>.replay.json, its replay page's data\n"
               "                  (scripts/replay DIR/case_<ID>.replay.json writes the page; not the soak)\n"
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
  bool quiet = false, list = false, json = false;
  std::string out_dir;
  CLI::App app{"loom-faults"};
  loom::programs::configure(app);
  app.add_flag("--list", list);
  app.add_option("--case", only)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--soak", soak);
  app.add_option("--seed", seed);
  app.add_flag("--quiet", quiet);
  app.add_flag("--json", json);
  app.add_option("--out", out_dir);
  if (const int status = loom::programs::parse(app, argc, argv, [] { usage(stdout); }, 2); status >= 0)
    return status;
  if (list) {
    for (const loom::faults::CaseInfo& c : loom::faults::campaign_cases()) std::printf("%-26s %s\n", c.id, c.group);
    return 0;
  }
  for (const std::string& id : only) {
    if (loom::faults::find_case(id.c_str()) == nullptr) {
      std::fprintf(stderr, "loom-faults: no case '%s' (see --list)\n", id.c_str());
      return 2;
    }
  }

  if (!out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) {
      std::fprintf(stderr, "loom-faults: cannot create %s: %s\n", out_dir.c_str(), ec.message().c_str());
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
    auto recorder = out_dir.empty() ? nullptr : std::make_unique<loom::faults::CaseRecorder>();
    loom::faults::CaseResult r = c.run(model);
    r.id = c.id;
    if (recorder) {
      std::string error;
      for (const std::string& path : recorder->write(out_dir, r, error))
        std::fprintf(stderr, "replay data: %s\n", path.c_str());
      if (!error.empty()) {
        std::fprintf(stderr, "loom-faults: %s\n", error.c_str());
        return 2;
      }
      recorder.reset();
    }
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
