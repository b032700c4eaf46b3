// Entry point of a configuration-driven run: `talus run` validates the scene,
// then hands it here. Owned by the pipeline stage; builds the engine from the
// scene, runs it and writes the run directory. Interrupted runs (Ctrl-C,
// SIGTERM) write a checkpoint and stop; resume_run continues one to the same
// result as the uninterrupted run (for the same thread count).
#pragma once

#include "dem/state_archive.hpp"
#include "pipeline/checkpoint_file.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace talus::pipeline {

struct SceneConfig;

struct RunOptions {
  std::string config_path;             // the scene file as given on the command line
  std::string run_directory;           // empty: the scene's output.directory
  int threads = 0;                     // 0: OpenMP's default
  std::vector<std::string> overrides;  // the --set overrides the scene was loaded with (for resuming)
};

// The run directory's checkpoint (written at output.checkpoint_interval and when interrupted).
inline constexpr const char* checkpoint_file_name = "checkpoint.h5";

// A run stopped by a signal after writing its checkpoint; the CLI exits with 128 + signal.
class RunInterrupted : public std::runtime_error {
 public:
  RunInterrupted(int signal_number, const std::string& message) : std::runtime_error(message), signal_number_(signal_number) {}
  int signal_number() const { return signal_number_; }

 private:
  int signal_number_;
};

// A checkpoint read back, to continue from.
struct ResumePoint {
  dem::StateArchive archive;
  CheckpointMetadata metadata;
};

// Runs the scene to its end (from `resume` when given); throws talus::InputError
// for bad input, RunInterrupted when a signal stopped it.
void run_scene(const SceneConfig& scene, const RunOptions& options, const ResumePoint* resume = nullptr);

// `talus run --resume RUN_DIR`: reads RUN_DIR/checkpoint.h5, reloads its scene
// with the same overrides, refuses a scene that changed since (InputError), and
// continues with the checkpoint's thread count.
void resume_run(const std::string& run_directory);

}  // namespace talus::pipeline
