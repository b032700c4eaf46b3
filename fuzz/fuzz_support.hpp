// Shared by the libFuzzer harnesses: the fuzzer's bytes written to a file of
// a given extension (the readers under test take paths, as Talus reads
// user files), in a per-process scratch folder on a RAM disk when there is one.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace talus::fuzz {

inline std::filesystem::path input_file(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  // The folder name has a fixed length (the process id padded to 10 digits) and starts empty, so
  // that the path, which the readers copy into their messages, takes the same code paths in every
  // process: with a fixed -seed and -runs a harness then reproduces its run exactly.
  static const std::filesystem::path folder = [] {
    const std::filesystem::path base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
    std::string process = std::to_string(::getpid());
    process.insert(0, 10 - std::min<std::size_t>(10, process.size()), '0');
    auto path = base / ("talus-fuzz-" + process);
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
    return path;
  }();
  const auto path = folder / ("input" + extension);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace talus::fuzz
