// Output files that never look finished while partial: written under
// "<name>.partial" and renamed to their final name by commit(). A file never
// committed (the run failed or was interrupted) keeps its .partial name.
#pragma once

#include <filesystem>
#include <fstream>

namespace talus::pipeline {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path final_path);
  std::ofstream& stream() { return stream_; }
  // Flushes, closes and renames; throws InputError naming the file on failure.
  void commit();
  const std::filesystem::path& path() const { return final_path_; }

 private:
  std::filesystem::path final_path_, partial_path_;
  std::ofstream stream_;
};

// Writes a whole file atomically.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace talus::pipeline
