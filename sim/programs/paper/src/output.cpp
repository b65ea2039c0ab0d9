// Host-only: allocates freely (strings, vectors, files, a child process).
#include "loom/sim/paper/output.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace loom::sim::paper {

std::string format(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, copy);
  va_end(copy);
  std::string out(n > 0 ? std::size_t(n) : 0, '\0');
  if (n > 0) std::vsnprintf(out.data(), out.size() + 1, fmt, args);
  va_end(args);
  return out;
}

std::string make_directories(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return "cannot create directory '" + dir + "': " + ec.message();
  return {};
}

std::string write_csv(const std::string& path, const CsvTable& table) {
  std::ofstream f(path);
  if (!f) return "cannot write '" + path + "'";
  for (std::size_t i = 0; i < table.columns.size(); ++i) f << (i ? "," : "") << table.columns[i];
  f << '\n';
  char buf[40];
  for (const auto& row : table.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%.9g", row[i]);
      f << (i ? "," : "") << buf;
    }
    f << '\n';
  }
  if (!f) return "error while writing '" + path + "'";
  return {};
}

std::string run_gnuplot(const std::string& script_path, const std::string& script) {
  {
    std::ofstream f(script_path);
    if (!f) return "cannot write '" + script_path + "'";
    f << script;
  }
  const std::string command = "gnuplot '" + script_path + "' 2>&1";
  const int rc = std::system(command.c_str());
  if (rc != 0)
    return "gnuplot failed on '" + script_path +
           "' (is gnuplot installed? Debian: apt-get install gnuplot; see scripts/deps/paper.list)";
  return {};
}

}  // namespace loom::sim::paper
