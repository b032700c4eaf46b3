// Reading a whole file in a test: the outputs a run wrote, a log, a shipped
// config. One helper for every stage's tests, so each compares the same bytes.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace talus::test {

// A file's whole content, byte for byte (empty when it cannot be read).
inline std::string text_of(const std::filesystem::path& file) {
  std::ifstream stream(file, std::ios::binary);
  std::ostringstream text;
  text << stream.rdbuf();
  return text.str();
}

}  // namespace talus::test
