// Host-only (std::string, CLI11).
#include "loom/sim/paper/command.hpp"

#include <cstdio>

#include "loom/platform/programs/command_line.hpp"

namespace loom::sim::paper {

void add_common_options(CLI::App& app, CommonOptions& options) {
  // An empty directory is refused, as a missing one is.
  app.add_option("--out", options.out_dir)->check([](const std::string& dir) {
    return dir.empty() ? std::string("--out needs a directory") : std::string();
  });
  app.add_flag("--json", options.json);
}

int parse_command_line(CLI::App& app, int argc, char** argv, const std::function<void()>& print_help) {
  return programs::parse(app, argc, argv, print_help, 2);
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
  CLI::App app{std::string("loom-paper ") + name};
  programs::configure(app);
  add_common_options(app, options);
  return parse_command_line(app, argc, argv, [&] { std::printf("%s\n%s", summary, common_options_help()); });
}

void progress_to_stderr(const char* line) {
  std::fprintf(stderr, "%s\n", line);
}

}  // namespace loom::sim::paper
