// See atomic_file.hpp.
#include "pipeline/atomic_file.hpp"

#include "pipeline/errors.hpp"

#include <fmt/format.h>

namespace talus::pipeline {

AtomicFile::AtomicFile(std::filesystem::path final_path)
    : final_path_(std::move(final_path)), partial_path_(partial_path_of(final_path_)) {
  stream_.open(partial_path_, std::ios::binary | std::ios::trunc);
  if (!stream_) throw InputError(fmt::format("cannot write '{}' (is the run directory writable?)", partial_path_.string()));
}

AtomicFile::AtomicFile(std::filesystem::path final_path, ResumeAt resume)
    : final_path_(std::move(final_path)), partial_path_(partial_path_of(final_path_)) {
  std::error_code error;
  const auto size = std::filesystem::file_size(partial_path_, error);
  if (error || size < resume.length)
    throw InputError(fmt::format("cannot resume: '{}' is {} (the checkpoint expects {} bytes)", partial_path_.string(),
                                 error ? "missing" : fmt::format("{} bytes long", size), resume.length));
  std::filesystem::resize_file(partial_path_, resume.length, error);
  if (error) throw InputError(fmt::format("cannot resume: cannot cut '{}' to {} bytes: {}", partial_path_.string(), resume.length, error.message()));
  stream_.open(partial_path_, std::ios::binary | std::ios::in | std::ios::out);  // not app: tellp must be the length
  stream_.seekp(0, std::ios::end);
  if (!stream_) throw InputError(fmt::format("cannot write '{}' (is the run directory writable?)", partial_path_.string()));
}

std::uint64_t AtomicFile::flushed_length() {
  stream_.flush();
  if (!stream_) throw InputError(fmt::format("writing '{}' failed (disk full?)", partial_path_.string()));
  return static_cast<std::uint64_t>(stream_.tellp());
}

void AtomicFile::close() {
  stream_.flush();
  const bool good = static_cast<bool>(stream_);
  stream_.close();
  if (!good) throw InputError(fmt::format("writing '{}' failed (disk full?)", partial_path_.string()));
}

void AtomicFile::commit() {
  close();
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
