// loom-faults: runs the fault campaign (sim/faults) -- the Panda controller and
// the simulated arm in lockstep on the in-process virtual bus through every
// fault case -- and prints the README table, optionally the soak.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "loom/sim/faults/campaign.hpp"

namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "usage: loom-faults [--case ID]... [--list] [--soak CYCLES] [--seed LIST] [--json] [--quiet]\n"
               "\n"
               "Runs the fault campaign: the Panda controller and the simulated arm\n"
               "(virtual CiA 402 drives) in lockstep on the in-process virtual bus, through bus,\n"
               "drive, hostile-input, bad-command and process faults, with the safety invariants\n"
               "(positions inside the limits, commanded velocity/acceleration/jerk and arm velocity\n"
               "within the limits, no contact, no NaN) checked every cycle. Prints one line per\n"
               "case while running, then the Markdown table of the README.\n"
               "\n"
               "  --case ID       run only this case (repeatable; see --list)\n"
               "  --list          list the cases and exit\n"
               "  --soak CYCLES   also run the soak: a cubby tour of CYCLES control cycles with\n"
               "                  random bus faults at a low rate (1000000 = about 17 min of robot time)\n"
               "  --seed LIST     the soak's fault seeds: N, A-B or a comma list (default 1); one soak\n"
               "                  per seed, then the worst value of every invariant over them\n"
               "  --json          print the results as one JSON object on the last line (cases with\n"
               "                  their invariants; per seed the soak's totals and invariants; the\n"
               "                  worst over the seeds and the seed that gave it)\n"
               "  --quiet         only the table\n"
               "  --help          this text\n"
               "\n"
               "Exit status: 0 if every case (and the soak) passed, 1 otherwise, 2 on bad arguments.\n");
}

void soak_progress(std::uint64_t done, std::uint64_t total) {
  std::fprintf(stderr, "soak: %llu / %llu cycles\n", static_cast<unsigned long long>(done),
               static_cast<unsigned long long>(total));
}

/// "7", "1-10", "1,4,9" (or a mix: "1-3,8"); false on anything else.
bool parse_seeds(const char* text, std::vector<unsigned long long>& out) {
  out.clear();
  std::string t = text;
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
  std::vector<unsigned long long> seeds{1};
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
    } else if (a == "--soak") {
      const char* v = value("--soak");
      char* end = nullptr;
      soak = std::strtoull(v, &end, 10);
      if (end == v || *end != '\0') {
        std::fprintf(stderr, "loom-faults: --soak wants a whole number, got '%s'\n", v);
        return 2;
      }
    } else if (a == "--seed") {
      const char* v = value("--seed");
      if (!parse_seeds(v, seeds)) {
        std::fprintf(stderr, "loom-faults: --seed wants N, A-B or a comma list of them, got '%s'\n", v);
        return 2;
      }
    } else if (a == "--json") {
      json = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else {
      std::fprintf(stderr, "loom-faults: unknown argument '%s' (see --help)\n", a.c_str());
      return 2;
    }
  }

  const loom::panda::CubbyFabricModel model = loom::panda::make_cubby_fabric_model();
  std::vector<loom::faults::CaseResult> results;
  bool ok = true;
  for (const loom::faults::CaseInfo& c : loom::faults::campaign_cases()) {
    bool wanted = only.empty();
    for (const std::string& id : only) wanted = wanted || id == c.id;
    if (!wanted) continue;
    loom::faults::CaseResult r = c.run(model);
    r.id = c.id;
    ok = ok && r.pass();
    if (!quiet) std::fprintf(stderr, "%s\n", loom::faults::describe(r).c_str());
    results.push_back(r);
  }
  std::printf("%s", loom::faults::format_table(results).c_str());
  std::vector<loom::faults::SoakResult> soaks;
  if (soak > 0) {
    for (const unsigned long long seed : seeds) {
      if (!quiet) std::fprintf(stderr, "soak: seed %llu\n", seed);
      const loom::faults::SoakResult s =
          loom::faults::run_soak(model, soak, seed, quiet ? nullptr : soak_progress);
      ok = ok && s.pass();
      std::printf("\nseed %llu: %s\n", seed, loom::faults::format_soak(s).c_str());
      if (!quiet)
        std::fprintf(stderr, "%s",
                     loom::faults::format_soak_details(s, loom::sim::scene_from_cubbies(model.scene)).c_str());
      soaks.push_back(s);
    }
    if (soaks.size() > 1) std::printf("\n%s", loom::faults::format_soak_worst(soaks).c_str());
  }
  if (json) std::printf("%s\n", loom::faults::results_json(results, soaks, false).c_str());
  return ok ? 0 : 1;
}
