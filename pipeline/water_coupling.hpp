// The pipeline's side of the water entry (issue 5): from a scene's [water]
// body and [effects.water] table to the coupling stage's effects, and from the
// recorded events to the run-directory files and the summary figures. The
// water body, grid and CRS go from the ingest stage to coupling/ as plain
// data here, so coupling/ needs no GDAL.
#pragma once

#include "coupling/entry_source.hpp"
#include "coupling/source_files.hpp"
#include "coupling/water_entry.hpp"
#include "dem/effects.hpp"
#include "ingest/terrain_ingest.hpp"
#include "pipeline/config.hpp"
#include "pipeline/staged_outputs.hpp"

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace talus::pipeline {

struct WaterCoupling {
  std::shared_ptr<const coupling::WaterBody> body;
  std::shared_ptr<coupling::WaterEntryRecord> record;  // filled by the water_entry effect during the run
  dem::GridGeometry source_grid;
  double output_interval = 1.0;  // s
  bool dtopo = false;
  coupling::SourceMetadata metadata;
};

// When the scene has a water body and [effects.water], appends the
// water_entry effect (and water_forces with after_entry = "continue") to
// `effects` and returns what the run needs to write the source. Otherwise
// constructs nothing and returns no coupling; either way `log_line` says
// what was done. `inputs` is null for scenes without [terrain].
std::optional<WaterCoupling> add_water_coupling(const SceneConfig& config, const ingest::TerrainInputs* inputs,
                                                std::vector<std::unique_ptr<dem::Effect>>& effects, std::string& log_line);

// Writes water_entry.nc, water_entry_events.csv, water_entry_series.csv and,
// when asked, water_entry.dtopo under the names `staged` gives (renamed into
// the run directory with the run's other outputs), for a run that ended at
// end_time (s); returns the figures for summary.json.
coupling::EntryTotals write_water_entry_outputs(const WaterCoupling& coupling, StagedOutputs& staged, double end_time);

class RunContribution;
// The run's side of the coupling (pipeline/run_contribution.hpp): which balls
// entered the water (for the stop criterion and final_balls.csv), and at the
// end the source files and the summary figures entered_mass_kg,
// entered_volume_m3, first_entry_time_s, peak_entry_rate_kg_s, water_entry_events.
std::unique_ptr<RunContribution> make_water_contribution(WaterCoupling coupling);

// 64-bit FNV-1a of the text, 16 hex digits (the config hash in water_entry.nc).
std::string text_hash(const std::string& text);

}  // namespace talus::pipeline
