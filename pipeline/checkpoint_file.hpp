// Checkpoint files: the engine's StateArchive plus what the pipeline needs to
// resume (config hash, thread count, output file lengths), written to HDF5
// atomically (a ".partial" name renamed when complete), so a run killed while
// writing one still has the previous checkpoint. One uint8 dataset per
// archive entry under /state (entry names become group paths); the metadata
// as attributes of the root group.
#pragma once

#include "dem/state_archive.hpp"

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace talus::pipeline {

struct CheckpointMetadata {
  std::string config_hash;     // of the resolved scene: a checkpoint from another config is refused
  std::string talus_version;
  std::string engine_fingerprint;  // of the engine build (pipeline/release_cache.hpp); empty: none recorded
  int threads = 0;             // OpenMP threads of the run (results are reproducible per thread count)
  std::uint64_t steps = 0;     // engine steps done
  double time = 0;             // s, simulated
  std::map<std::string, std::uint64_t> output_lengths;  // bytes of each growing output file at the checkpoint
  std::string config_path;                 // the scene file, absolute
  std::vector<std::string> overrides;      // the --set overrides of the run (output.directory included)
  std::string scenario;                    // empty: the base scene
};

void write_checkpoint(const std::filesystem::path& path, const dem::StateArchive& archive, const CheckpointMetadata& metadata);
// Throws InputError naming the file when it is missing or not a Talus checkpoint.
dem::StateArchive read_checkpoint(const std::filesystem::path& path, CheckpointMetadata& metadata);

}  // namespace talus::pipeline
