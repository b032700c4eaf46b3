// The files a run writes besides the log and the snapshots: the energy series,
// per-ball trajectories at an interval, the removed balls, the final state of
// every ball, the bond breaks and intact count (scenes with bonds) and
// summary.json.
// Each is written under a .partial name and staged (StagedOutputs): renamed
// with the run's other outputs when the run completes.
#pragma once

#include "dem/bonds.hpp"
#include "dem/simulation.hpp"
#include "pipeline/atomic_file.hpp"
#include "pipeline/run_statistics.hpp"
#include "pipeline/staged_outputs.hpp"

#include <filesystem>
#include <map>
#include <memory>
#include <string>

namespace talus::pipeline {

class RunOutputs {
 public:
  RunOutputs(const std::filesystem::path& run_directory, bool trajectories);
  // Resuming from a checkpoint: the growing files' .partial versions reopened at
  // the lengths the checkpoint recorded (record_lengths) and appended to.
  RunOutputs(const std::filesystem::path& run_directory, bool trajectories, const std::map<std::string, std::uint64_t>& lengths);
  void record_lengths(std::map<std::string, std::uint64_t>& lengths);
  void write_energy(const dem::Simulation& simulation);
  void write_trajectories(const dem::Simulation& simulation);
  // Writes removed_balls.csv, the bond files and summary.json (from the given
  // JSON text) and stages every file, summary.json last.
  void finish(const dem::Simulation& simulation, const std::string& summary_json, StagedOutputs& staged);

 private:
  void write_bonds(const dem::BondEffect& bonds, double end_time, StagedOutputs& staged);

  std::filesystem::path directory_;
  AtomicFile energy_;
  std::unique_ptr<AtomicFile> trajectories_;
  bool energy_header_written_ = false;
};

// final_balls.csv: id,x_m,y_m,z_m,radius_m,mass_kg,state (moving|rest|water|removed);
// removed balls and balls in the water at the position where that happened.
void write_final_balls(const std::vector<BallOutcome>& balls, StagedOutputs& staged);

}  // namespace talus::pipeline
