// See atomic_file.hpp.
#include "pipeline/atomic_file.hpp"

#include "pipeline/errors.hpp"

#include <fmt/format.h>

namespace talus::pipeline {

AtomicFile::AtomicFile(std::filesystem::path final_path)
    : final_path_(std::move(final_path)), partial_path_(final_path_.string() + ".partial") {
  stream_.open(partial_path_, std::ios::binary | std::ios::trunc);
  if (!stream_) throw InputError(fmt::format("cannot write '{}' (is the run directory writable?)", partial_path_.string()));
}

void AtomicFile::commit() {
  stream_.flush();
  const bool good = static_cast<bool>(stream_);
  stream_.close();
  if (!good) throw InputError(fmt::format("writing '{}' failed (disk full?)", partial_path_.string()));
  std::error_code error;
  std::filesystem::rename(partial_path_, final_path_, error);
  if (error) throw InputError(fmt::format("cannot rename '{}' to '{}': {}", partial_path_.string(), final_path_.string(), error.message()));
}

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  AtomicFile file(path);
  file.stream() << text;
  file.commit();
}

}  // namespace talus::pipeline
