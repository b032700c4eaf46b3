// Output files that never look finished while partial: written under
// "<name>.partial" and renamed to their final name by commit(). A file never
// committed (the run failed or was interrupted) keeps its .partial name.
// A run resumed from a checkpoint reopens its growing files at the lengths
// the checkpoint recorded (flushed_length() at the time), so the finished
// files are the same as those of an uninterrupted run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>

namespace talus::pipeline {

// "<final_path>.partial": where an output is written until it is complete.
inline std::filesystem::path partial_path_of(const std::filesystem::path& final_path) { return final_path.string() + ".partial"; }

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path final_path);
  // Reopens the existing "<name>.partial" cut to `length` bytes, for appending;
  // throws InputError naming the file when it is missing or shorter.
  struct ResumeAt {
    std::uint64_t length;
  };
  AtomicFile(std::filesystem::path final_path, ResumeAt resume);
  // Flushes and returns the bytes written so far (what a checkpoint records).
  std::uint64_t flushed_length();
  std::ofstream& stream() { return stream_; }
  // Flushes and closes, leaving the .partial name (a run's outputs are renamed
  // together: StagedOutputs); throws InputError naming the file on failure.
  void close();
  // close(), then renames to the final name; throws InputError naming the file on failure.
  void commit();
  const std::filesystem::path& path() const { return final_path_; }

 private:
  std::filesystem::path final_path_, partial_path_;
  std::ofstream stream_;
};

// Writes a whole file atomically.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace talus::pipeline
