#pragma once
// The subcommands of loom-paper. Each experiment lives in its own source file
// and exposes one entry point; main.cpp only dispatches. To add a subcommand,
// add a file with a `*_command` function and one line to the table in main.cpp.
#include <string>

namespace loom::paper {

/// Options every subcommand understands.
struct CommonOptions {
  std::string out_dir;  ///< --out DIR: write CSV trajectories and PNG plots there (empty: none)
  bool json = false;    ///< --json: print one JSON summary object as the last line of stdout
  bool help = false;    ///< --help
};

/// Parses the common options from argv[first..argc). \return an error message
/// for an unknown or incomplete option, empty on success.
std::string parse_common_options(int argc, char** argv, int first, CommonOptions& options);

/// The text printed for --help of every subcommand (after its own summary).
const char* common_options_help();

/// The start of a subcommand with only the common options: parses them,
/// prints "loom-paper NAME: error (try --help)" or, for --help, `summary`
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

}  // namespace loom::paper
