// The small interface through which optional run-out effects (water entry,
// bonds, ...) take part in a run without run.cpp knowing them: each one is
// told about every step, may say which balls have entered the water (they
// then count as finished for the stop criterion and are "water" in
// final_balls.csv), writes its own files at the end (staged, to be renamed
// with the run's other outputs) and adds its figures to summary.json.
// make_run_contributions builds only those the scene switches on, so a scene
// without them pays nothing.
//
// Keys a contribution adds are the contract's (SI units in the name):
// entered_mass_kg, entered_volume_m3, first_entry_time_s, peak_entry_rate_kg_s
// (water entry); intact_bonds_start, intact_bonds_end (bonds). A figure that
// does not exist for the run (no entry happened) is added as absent (JSON null).
#pragma once

#include "dem/simulation.hpp"
#include "pipeline/config.hpp"
#include "pipeline/staged_outputs.hpp"
#include "pipeline/water_coupling.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace talus::pipeline {

// Ordered summary.json entries: a number, an integer, a text, a list of texts or absent (null).
class SummaryFigures {
 public:
  using Value = std::variant<std::monostate, double, std::int64_t, std::string, std::vector<std::string>>;
  void set(const std::string& key, Value value);
  void set_optional(const std::string& key, const std::optional<double>& value) {
    set(key, value ? Value(*value) : Value(std::monostate{}));
  }
  const std::vector<std::pair<std::string, Value>>& entries() const { return entries_; }
  std::string json() const;  // the entries as a JSON object, in order (non-finite numbers as null)

 private:
  std::vector<std::pair<std::string, Value>> entries_;  // a key set twice keeps its first place, last value
};

class RunContribution {
 public:
  virtual ~RunContribution() = default;
  virtual std::string name() const = 0;
  // After every step, with the engine's state at the end of the step.
  virtual void after_step(const dem::Simulation& /*simulation*/) {}
  // Whether the ball with this id has entered the water.
  virtual bool entered_water(std::int64_t /*id*/) const { return false; }
  // Once, after the last step: writes its files under the names `staged` gives and adds its figures.
  virtual void finish(const dem::Simulation& /*simulation*/, StagedOutputs& /*staged*/, SummaryFigures& /*figures*/) {}
};

struct WaterCoupling;

// The contributions the scene switches on: water entry (when the scene built a
// coupling, pipeline/water_coupling.cpp) and bonds (when the engine has them).
std::vector<std::unique_ptr<RunContribution>> make_run_contributions(const SceneConfig& config, const dem::Simulation& simulation,
                                                                     std::optional<WaterCoupling> water);

}  // namespace talus::pipeline
