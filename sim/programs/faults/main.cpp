// loom-faults: runs the fault campaign (sim/faults) -- the Panda controller and
// the simulated arm in lockstep on the in-process virtual bus through every
// fault case -- and prints the table of outcomes (or one JSON line), optionally the soak. Host program:
// its command line is parsed by CLI11.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "loom/platform/programs/command_line.hpp"
#include "loom/sim/faults/campaign.hpp"
#include "loom/sim/faults/case_recorder.hpp"

namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: loom-faults [--case ID]... [--list] [--soak CYCLES] [--seed LIST] [--out DIR] [--quiet] [--json]\n"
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
               "  --seed LIST     the soak's fault seeds: N, A-B or a comma list (default 1); one soak\n"
               "                  per seed, then the worst value of every invariant over them\n"
               "  --out DIR       write each case's run: case_<ID>.csv (t_s, q1..q7: the simulated arm's\n"
               "                  true state per cycle) and case_<ID>.replay.json, its replay page's data\n"
               "                  (scripts/replay DIR/case_<ID>.replay.json writes the page; not the soak)\n"
               "  --quiet         only the table\n"
               "  --json          one JSON line instead of the tables: every case's columns and\n"
               "                  invariants (docs/results/faults.md is made from it by scripts/report);\n"
               "                  per seed the soak's totals and invariants, the worst over the seeds\n"
               "                  and the seed that gave it\n"
               "  --help          this text\n"
               "\n"
               "Exit status: 0 if every case (and the soak) passed, 1 otherwise, 2 on bad arguments.\n");
}

void soak_progress(std::uint64_t done, std::uint64_t total) {
  std::fprintf(stderr, "soak: %llu / %llu cycles\n", static_cast<unsigned long long>(done),
               static_cast<unsigned long long>(total));
}

/// "7", "1-10", "1,4,9" (or a mix: "1-3,8"); false on anything else.
bool parse_seeds(const std::string& t, std::vector<unsigned long long>& out) {
  out.clear();
  std::size_t at = 0;
  while (at <= t.size()) {
    const std::size_t comma = t.find(',', at);
    const std::string item = t.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    char* end = nullptr;
    const unsigned long long a = std::strtoull(item.c_str(), &end, 10);
    if (end == item.c_str()) return false;
    unsigned long long b = a;
    if (*end == '-') {
      const char* second = end + 1;
      b = std::strtoull(second, &end, 10);
      if (end == second || b < a || b - a > 1000) return false;
    }
    if (*end != '\0') return false;
    for (unsigned long long v = a; v <= b; ++v) out.push_back(v);
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return !out.empty();
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> only;
  unsigned long long soak = 0;
  std::string seed_list = "1";
  std::vector<unsigned long long> seeds;
  bool quiet = false, list = false, json = false;
  std::string out_dir;
  CLI::App app{"loom-faults"};
  loom::programs::configure(app);
  app.add_flag("--list", list);
  app.add_option("--case", only)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--soak", soak);
  app.add_option("--seed", seed_list);
  app.add_flag("--quiet", quiet);
  app.add_flag("--json", json);
  app.add_option("--out", out_dir);
  if (const int status = loom::programs::parse(app, argc, argv, [] { usage(stdout); }, 2); status >= 0)
    return status;
  if (!parse_seeds(seed_list, seeds)) {
    std::fprintf(stderr, "loom-faults: --seed wants N, A-B or a comma list of them, got '%s'\n", seed_list.c_str());
    return 2;
  }
  if (list) {
    for (const loom::sim::faults::CaseInfo& c : loom::sim::faults::campaign_cases()) std::printf("%-26s %s\n", c.id, c.group);
    return 0;
  }
  for (const std::string& id : only) {
    if (loom::sim::faults::find_case(id.c_str()) == nullptr) {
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
  std::vector<loom::sim::faults::CaseResult> results;
  bool ok = true;
  for (const loom::sim::faults::CaseInfo& c : loom::sim::faults::campaign_cases()) {
    bool wanted = only.empty();
    for (const std::string& id : only) wanted = wanted || id == c.id;
    if (!wanted) continue;
    auto recorder = out_dir.empty() ? nullptr : std::make_unique<loom::sim::faults::CaseRecorder>();
    loom::sim::faults::CaseResult r = c.run(model);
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
    if (!quiet) std::fprintf(stderr, "%s\n", loom::sim::faults::describe(r).c_str());
    results.push_back(r);
  }
  if (!json) std::printf("%s", loom::sim::faults::format_table(results).c_str());
  std::vector<loom::sim::faults::SoakResult> soaks;
  if (soak > 0) {
    for (const unsigned long long seed : seeds) {
      if (!quiet) std::fprintf(stderr, "soak: seed %llu\n", seed);
      const loom::sim::faults::SoakResult s =
          loom::sim::faults::run_soak(model, soak, seed, quiet ? nullptr : soak_progress);
      ok = ok && s.pass();
      if (!json) std::printf("\nseed %llu: %s\n", seed, loom::sim::faults::format_soak(s).c_str());
      if (!quiet)
        std::fprintf(stderr, "%s",
                     loom::sim::faults::format_soak_details(s, loom::sim::scene::scene_from_cubbies(model.scene)).c_str());
      soaks.push_back(s);
    }
    if (!json && soaks.size() > 1) std::printf("\n%s", loom::sim::faults::format_soak_worst(soaks).c_str());
  }
  if (json) std::printf("%s\n", loom::sim::faults::results_json(results, soaks, false).c_str());
  return ok ? 0 : 1;
}
