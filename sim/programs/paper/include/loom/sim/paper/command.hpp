#pragma once
// The subcommands of loom-paper. Each experiment lives in its own source file
// and exposes one entry point; main.cpp only dispatches. To add a subcommand,
// add a file with a `*_command` function and one line to the table in main.cpp.
// The command lines are read with CLI11 (command.cpp, loom::programs::configure / parse); this
// header keeps CLI11 out of the experiments' interface.
#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace loom::sim::paper {

/// Options every subcommand understands.
struct CommonOptions {
  std::string out_dir;  ///< --out DIR: write CSV trajectories and PNG plots there (empty: none)
  bool json = false;    ///< --json: print one JSON summary object as the last line of stdout
};

/// Adds --out DIR and --json to `app`, a command line set up by loom::programs::configure.
void add_common_options(CLI::App& app, CommonOptions& options);

/// Parses argv (argv[0]: the subcommand's name) with `app`. \return -1 to go on running,
/// otherwise the exit code: 0 after -h/--help (print_help() printed the text), 2 on a usage error
/// (printed as "loom-paper NAME: what is wrong (see --help)").
int parse_command_line(CLI::App& app, int argc, char** argv, const std::function<void()>& print_help);

/// The text printed for --help of every subcommand (after its own summary).
const char* common_options_help();

/// The start of a subcommand with only the common options: parses them,
/// prints "loom-paper NAME: error (see --help)" or, for --help, `summary`
/// followed by common_options_help(). \return -1 to go on running, otherwise
/// the exit code (0 after --help, 2 on a usage error).
int begin_command(const char* name, const char* summary, int argc, char** argv, CommonOptions& options);

/// Progress sink of the experiments: one line on stderr.
void progress_to_stderr(const char* line);

/// "yes" / "NO" for the expected-outcome lines.
inline const char* yes_no(bool b) {
  return b ? "yes" : "NO";
}

// One entry point per experiment: argv[0] is the subcommand name. They return
// the process exit code (0 ok, 1 the experiment's expected outcome failed, 2 usage).
int planar_command(int argc, char** argv);
int particles_command(int argc, char** argv);

}  // namespace loom::sim::paper
