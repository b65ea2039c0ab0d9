#pragma once
// Minimal CSV reader for the Panda reference tables in tests/data/panda
// (quoted fields may hold commas; "" is a quote). Host-only test helper: it
// allocates (std::string, std::vector).
#include <fstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

namespace loom::test {

using CsvRow = std::vector<std::string>;

inline CsvRow split_csv_line(const std::string& line) {
  CsvRow fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  return fields;
}

/// All rows after the header; empty when the file cannot be read (use
/// reference_rows() in a test, which fails naming the file instead).
inline std::vector<CsvRow> read_csv(const std::string& path, CsvRow* header = nullptr) {
  std::ifstream in(path);
  std::vector<CsvRow> rows;
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (first) {
      if (header) *header = split_csv_line(line);
      first = false;
      continue;
    }
    rows.push_back(split_csv_line(line));
  }
  return rows;
}

inline std::string reference_path(const std::string& file) {
  return std::string(LOOM_SOURCE_DIR) + "/tests/data/panda/" + file;
}

/// The rows of a reference table, each with as many fields as the header; a
/// missing or empty file, or a row of another width, fails the test case here,
/// naming the file, and gives no rows (or drops that row). The Panda tests build
/// without exceptions, where a failed REQUIRE does not leave the test case, so
/// callers index rows only after checking their count.
inline std::vector<CsvRow> reference_rows(const std::string& file, CsvRow* header = nullptr) {
  const std::string path = reference_path(file);
  CsvRow columns;
  std::vector<CsvRow> rows = read_csv(path, &columns);
  CHECK_MESSAGE(!rows.empty(), "reference table missing or empty: " << path);
  std::vector<CsvRow> whole;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    CHECK_MESSAGE(rows[i].size() == columns.size(), path << ": data row " << i + 1 << " has " << rows[i].size()
                                                          << " fields, the header " << columns.size());
    if (rows[i].size() == columns.size()) whole.push_back(rows[i]);
  }
  if (header) *header = columns;
  return whole;
}

}  // namespace loom::test
