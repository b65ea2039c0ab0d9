#pragma once
// Host-only output helpers of loom-paper: JSON (nlohmann-json), CSV files and
// gnuplot PNGs. These allocate (std::string, std::vector) -- host code only.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace loom::sim::paper {

/// One JSON value; objects keep their fields in insertion order. dump() writes it on one line;
/// numbers round trip, non-finite numbers become null (JSON has no NaN).
using Json = nlohmann::ordered_json;

/// A table of doubles written as CSV with a header line.
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};

/// printf into a std::string (no length limit).
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

/// Creates `dir` and its parents. \return an error message, empty on success.
std::string make_directories(const std::string& dir);

/// Writes `table` to `path`. \return an error message, empty on success.
std::string write_csv(const std::string& path, const CsvTable& table);

/// Writes `script` next to the PNG it makes and runs gnuplot on it.
/// \return an error message (gnuplot missing or failing), empty on success.
std::string run_gnuplot(const std::string& script_path, const std::string& script);

}  // namespace loom::sim::paper
