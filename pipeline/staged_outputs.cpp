// See staged_outputs.hpp.
#include "pipeline/staged_outputs.hpp"

#include "pipeline/errors.hpp"

#include <fmt/format.h>

namespace talus::pipeline {

std::filesystem::path StagedOutputs::stage(const std::string& name) {
  add(directory_ / name);
  return partial_path_of(final_paths_.back());
}

void StagedOutputs::add(const std::filesystem::path& final_path) {
  for (const auto& staged : final_paths_)
    if (staged == final_path) throw std::logic_error("output staged twice: " + final_path.string());
  final_paths_.push_back(final_path);
}

void StagedOutputs::add(AtomicFile& file) {
  file.close();
  add(file.path());
}

void StagedOutputs::write(const std::string& name, const std::string& text) {
  AtomicFile file(directory_ / name);
  file.stream() << text;
  add(file);
}

void StagedOutputs::publish() {
  for (const auto& final_path : final_paths_)  // all present before any is renamed
    if (!std::filesystem::exists(partial_path_of(final_path)))
      throw InputError(fmt::format("cannot finish the run: '{}' was never written", partial_path_of(final_path).string()));
  for (const auto& final_path : final_paths_) {
    std::error_code error;
    std::filesystem::rename(partial_path_of(final_path), final_path, error);
    if (error)
      throw InputError(fmt::format("cannot rename '{}' to '{}': {}", partial_path_of(final_path).string(), final_path.string(), error.message()));
  }
  final_paths_.clear();
}

}  // namespace talus::pipeline
