// Host-only (std::string).
#include "loom/sim/paper/command.hpp"

#include <cstdio>
#include <string_view>

namespace loom::paper {

std::string parse_common_options(int argc, char** argv, int first, CommonOptions& options) {
  for (int i = first; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      options.help = true;
    } else if (arg == "--json") {
      options.json = true;
    } else if (arg == "--out") {
      if (i + 1 >= argc) return "--out needs a directory";
      options.out_dir = argv[++i];
    } else if (arg.rfind("--out=", 0) == 0) {
      options.out_dir = std::string(arg.substr(6));
      if (options.out_dir.empty()) return "--out needs a directory";
    } else {
      return "unknown option '" + std::string(arg) + "'";
    }
  }
  return {};
}

const char* common_options_help() {
  return "options:\n"
         "  --out DIR   write CSV trajectories and PNG plots (gnuplot) into DIR\n"
         "  --json      print one JSON summary object as the last line of stdout\n"
         "  --help      this text\n"
         "progress goes to stderr; the exit code is 0 when every expected outcome holds, 1 when one\n"
         "does not, 2 on a usage error.\n";
}

int begin_command(const char* name, const char* summary, int argc, char** argv, CommonOptions& options) {
  if (const std::string e = parse_common_options(argc, argv, 1, options); !e.empty()) {
    std::fprintf(stderr, "loom-paper %s: %s (try --help)\n", name, e.c_str());
    return 2;
  }
  if (options.help) {
    std::printf("%s\n%s", summary, common_options_help());
    return 0;
  }
  return -1;
}

void progress_to_stderr(const char* line) {
  std::fprintf(stderr, "%s\n", line);
}

}  // namespace loom::paper
