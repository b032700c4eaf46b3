// A fresh directory under the system temp directory for one test case,
// removed (with its contents) when the test case ends. Names carry the label,
// the process id, a random number and a counter, so tests running in parallel
// (or one test's several directories) never share one. One class for every
// stage's tests.
#pragma once

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <unistd.h>

namespace talus::test {

class ScratchDirectory {
 public:
  explicit ScratchDirectory(const std::string& label = "test") {
    static std::atomic<int> counter{0};
    std::random_device entropy;
    const std::string name = "talus-" + label + "-" + std::to_string(::getpid()) + "-" + std::to_string(entropy()) + "-" +
                             std::to_string(counter++);
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::create_directories(path_);
  }
  ~ScratchDirectory() {
    if (std::getenv("TALUS_KEEP_SCRATCH")) return;  // set it to look at a failed test's files
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;

  const std::filesystem::path& path() const { return path_; }

  // Full path of `file_name` inside the directory.
  std::string file(const std::string& file_name) const { return (path_ / file_name).string(); }

  // Writes `bytes` to path()/relative (creating its folders) and returns the full path.
  std::filesystem::path write(const std::filesystem::path& relative, const std::string& bytes) const {
    const std::filesystem::path full_path = path_ / relative;
    std::filesystem::create_directories(full_path.parent_path());
    std::ofstream(full_path, std::ios::binary) << bytes;
    return full_path;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace talus::test
