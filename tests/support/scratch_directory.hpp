// A fresh directory under the system temp directory for one test case,
// removed (with its contents) when the test case ends. Names carry the
// process id and a random suffix, so tests running in parallel never share one.
#pragma once

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <unistd.h>

namespace talus::test {

class ScratchDirectory {
 public:
  explicit ScratchDirectory(const std::string& label) {
    std::random_device entropy;
    const std::string name = "talus-" + label + "-" + std::to_string(::getpid()) + "-" +
                             std::to_string(entropy());
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::create_directories(path_);
  }
  ~ScratchDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;

  // Full path of `file_name` inside the directory.
  std::string file(const std::string& file_name) const { return (path_ / file_name).string(); }

  // Writes `bytes` to `file_name` and returns its full path.
  std::string write(const std::string& file_name, const std::string& bytes) const {
    const std::string full_path = file(file_name);
    std::ofstream stream(full_path, std::ios::binary);
    stream << bytes;
    return full_path;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace talus::test
