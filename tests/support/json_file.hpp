// A JSON file in a test (summary.json, a report's data), parsed with
// nlohmann/json. Apart from file_text.hpp so that only the tests that read
// JSON include the JSON library.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace talus::test {

// The file parsed (throws when it is missing or malformed).
inline nlohmann::json json_of(const std::filesystem::path& file) {
  std::ifstream stream(file);
  if (!stream) throw std::runtime_error("cannot open " + file.string());
  return nlohmann::json::parse(stream);
}

}  // namespace talus::test
