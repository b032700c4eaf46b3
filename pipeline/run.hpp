// Entry point of a configuration-driven run: `talus run` validates the scene,
// then hands it here. Owned by the pipeline stage; builds the engine from the
// scene, runs it and writes the run directory.
#pragma once

#include <string>

namespace talus::pipeline {

struct SceneConfig;

struct RunOptions {
  std::string config_path;     // the scene file as given on the command line
  std::string run_directory;   // empty: the scene's output.directory
  int threads = 0;             // 0: OpenMP's default
};

// Runs the scene to its end; throws talus::InputError for bad input.
void run_scene(const SceneConfig& scene, const RunOptions& options);

}  // namespace talus::pipeline
