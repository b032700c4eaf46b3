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
  // A new name for every input (a 12-digit count), the previous input and any side file a reader
  // wrote next to it (GDAL's .aux.xml) removed: no cache keyed by file name and modification time
  // can carry one input's state into the next, which made the raster harness nondeterministic.
  static std::uint64_t count = 0;
  static std::filesystem::path previous;
  if (!previous.empty()) {
    std::filesystem::remove(previous);
    std::filesystem::remove(previous.string() + ".aux.xml");
  }
  std::string number = std::to_string(++count);
  number.insert(0, 12 - std::min<std::size_t>(12, number.size()), '0');
  const auto path = folder / ("input-" + number + extension);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  previous = path;
  return path;
}

}  // namespace talus::fuzz
