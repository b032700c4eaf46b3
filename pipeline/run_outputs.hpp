// The files a verification run writes besides the log: the energy series,
// per-ball trajectories at an interval, the removed balls, the bond breaks
// and intact count (scenes with bonds) and summary.json.
// Each is written under a .partial name and renamed when the run completes.
#pragma once

#include "dem/bonds.hpp"
#include "dem/simulation.hpp"
#include "pipeline/atomic_file.hpp"

#include <filesystem>
#include <memory>
#include <string>

namespace talus::pipeline {

class RunOutputs {
 public:
  RunOutputs(const std::filesystem::path& run_directory, bool trajectories);
  void write_energy(const dem::Simulation& simulation);
  void write_trajectories(const dem::Simulation& simulation);
  // Writes removed_balls.csv and summary.json (from the given JSON text), then renames everything.
  void finish(const dem::Simulation& simulation, const std::string& summary_json);

 private:
  void write_bonds(const dem::BondEffect& bonds, double end_time);

  std::filesystem::path directory_;
  AtomicFile energy_;
  std::unique_ptr<AtomicFile> trajectories_;
  bool energy_header_written_ = false;
};

}  // namespace talus::pipeline
