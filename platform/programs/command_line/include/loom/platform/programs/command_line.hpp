#pragma once
// How loom's host programs read their command line: CLI11 takes it apart, the
// program keeps its own --help text, error messages and exit statuses.
//   CLI::App app{"loom-x"};
//   loom::programs::configure(app);
//   app.add_option(...);
//   if (const int status = loom::programs::parse(app, argc, argv, print_help, 2); status >= 0) return status;
// Host code (CLI11 allocates and throws); never part of a firmware library.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <vector>

namespace loom::programs {

/// Repeated options take their last value (repeatable ones opt out with
/// MultiOptionPolicy::TakeAll), and -h/--help is answered by parse() below. Before any add_option.
inline void configure(CLI::App& app) {
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.set_help_flag("-h,--help");
}

/// An option that may be given several times (--set A=1 --set B=2): every value, in order, one
/// per occurrence (a value that follows is not taken as a second one).
template <class T>
CLI::Option* add_repeatable_option(CLI::App& app, const std::string& name, std::vector<T>& values) {
  return app.add_option(name, values)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)->allow_extra_args(false);
}

/// Parses argv. -1: go on. Otherwise the exit status: 0 after -h/--help (print_help() printed the
/// program's text), `usage_status` after a malformed command line (printed on stderr as
/// "NAME: what is wrong (see --help)").
template <class PrintHelp>
int parse(CLI::App& app, int argc, char** argv, PrintHelp&& print_help, int usage_status) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    print_help();
    return 0;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s (see --help)\n", app.get_name().c_str(), e.what());
    return usage_status;
  }
  return -1;
}

}  // namespace loom::programs
