// Reading a whole file in a test: the outputs a run wrote, a log, a shipped
// config, a CSV file as cells. One helper for every stage's tests, so each
// compares the same bytes.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace talus::test {

// A file's whole content, byte for byte (empty when it cannot be read).
inline std::string text_of(const std::filesystem::path& file) {
  std::ifstream stream(file, std::ios::binary);
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

// A CSV file as rows of cells, the header row first (no quoting: Talus's CSV
// files hold numbers and plain words).
inline std::vector<std::vector<std::string>> csv_rows(const std::filesystem::path& file) {
  std::ifstream stream(file);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(stream, line);) {
    std::vector<std::string> cells;
    std::stringstream cells_stream(line);
    for (std::string cell; std::getline(cells_stream, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

}  // namespace talus::test
