// A run's outputs appear under their final names together, when the run is
// complete, or not at all. Each output is written under "<name>.partial"
// (AtomicFile, the snapshot writer, the coupling and mesh writers given the
// staged name) and registered here; publish() renames them all in the order
// they were staged, summary.json and run.log last. A run that fails or is
// interrupted at any point before publish() leaves only .partial names (and
// resolved_config.toml, written first so that a failed run's scene can be
// read), so no set of outputs looks finished when part of it is missing.
#pragma once

#include "pipeline/atomic_file.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace talus::pipeline {

class StagedOutputs {
 public:
  explicit StagedOutputs(std::filesystem::path directory) : directory_(std::move(directory)) {}
  const std::filesystem::path& directory() const { return directory_; }
  // Registers the output `name` of the run directory and returns the path to
  // write it to until publish(): "<directory>/<name>.partial".
  std::filesystem::path stage(const std::string& name);
  // Registers a file already written under "<final_path>.partial".
  void add(const std::filesystem::path& final_path);
  // Closes the file (it keeps its .partial name: AtomicFile::close) and registers it.
  void add(AtomicFile& file);
  // Writes `text` to "<name>.partial" in the run directory and registers it.
  void write(const std::string& name, const std::string& text);
  // Renames every staged file to its final name, in the order staged; throws
  // InputError naming a staged file that was never written or a failed rename.
  void publish();

 private:
  std::filesystem::path directory_;
  std::vector<std::filesystem::path> final_paths_;
};

}  // namespace talus::pipeline
