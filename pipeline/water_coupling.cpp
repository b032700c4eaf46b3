// add_water_coupling and write_water_entry_outputs (see water_coupling.hpp).
#include "pipeline/water_coupling.hpp"

#include "pipeline/build_identity.hpp"
#include "pipeline/run_contribution.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cstdint>
#include <vector>

namespace talus::pipeline {
namespace {

std::vector<std::string> input_files(const SceneConfig& config) {
  std::vector<std::string> files;
  auto add = [&](const std::optional<std::filesystem::path>& path) {
    if (path) files.push_back(path->string());
  };
  if (config.terrain) {
    files.push_back(config.terrain->dtm.string());
    add(config.terrain->detachment);
    add(config.terrain->release_area);
  }
  if (config.water) {
    add(config.water->mask_polygon);
    add(config.water->mask_raster);
    add(config.water->bathymetry);
  }
  return files;
}

std::vector<double> material_densities(const SceneConfig& config) {
  std::vector<double> densities;
  for (const MaterialConfig& material : config.materials) densities.push_back(material.density);
  return densities;
}

coupling::SourceMetadata source_metadata(const SceneConfig& config, const ingest::TerrainInputs& inputs) {
  const WaterEffectConfig& water = *config.effects.water;
  coupling::SourceMetadata metadata;
  metadata.scenario = config.scene.name;
  metadata.config_hash = text_hash(config.resolved_toml);
  metadata.talus_version = TALUS_VERSION;
  metadata.engine_fingerprint = engine_fingerprint();
  metadata.crs_wkt = inputs.crs_wkt;
  metadata.crs_name = inputs.crs_name;
  metadata.grid_mapping_name = inputs.crs_grid_mapping.name;
  metadata.grid_mapping_parameters = inputs.crs_grid_mapping.parameters;
  metadata.water_level = *inputs.water_level;
  metadata.entry_rule = water.entry_rule == WaterEntryRule::LowestPoint ? "lowest_point" : "centre";
  metadata.after_entry = water.continue_under_water ? "continue" : "remove";
  metadata.bonded = config.effects.bonds.has_value();
  metadata.input_files = input_files(config);
  return metadata;
}

dem::Vector3 gravity_of(const SceneConfig& config) {
  if (!config.effects.gravity) return dem::Vector3::Zero();
  const auto& g = config.effects.gravity->acceleration;
  return {g[0], g[1], g[2]};
}

}  // namespace

std::string text_hash(const std::string& text) {
  std::uint64_t hash = 14695981039346656037ull;
  for (const unsigned char c : text) hash = (hash ^ c) * 1099511628211ull;
  return fmt::format("{:016x}", hash);
}

std::optional<WaterCoupling> add_water_coupling(const SceneConfig& config, const ingest::TerrainInputs* inputs,
                                                std::vector<std::unique_ptr<dem::Effect>>& effects, std::string& log_line) {
  coupling::register_coupling_effects();  // every run's registry lists them; constructing is what costs
  if (!inputs || !inputs->water_level) {
    log_line = "water entry: the scene has no water body: no coupling effect is constructed and no tsunami source is written";
    return std::nullopt;
  }
  if (!config.effects.water) {
    log_line = fmt::format("water entry: water body at {} m but no [effects.water]: no coupling effect is constructed and no "
                           "tsunami source is written", *inputs->water_level);
    return std::nullopt;
  }
  const WaterEffectConfig& water = *config.effects.water;
  auto body = std::make_shared<coupling::WaterBody>();
  body->level = *inputs->water_level;
  body->grid = inputs->terrain.geometry();
  body->wet = inputs->water_mask;
  WaterCoupling result;
  try {
    result.source_grid = coupling::source_grid(*body, water.cell_size.value_or(0.0));
    coupling::check_source_size(result.source_grid, water.output_interval, config.time.duration);
  } catch (const std::invalid_argument& error) {
    throw InputError(fmt::format("{}: [effects.water]: {}", config.source_file.string(), error.what()));
  }
  result.body = body;
  result.record = std::make_shared<coupling::WaterEntryRecord>();
  result.output_interval = water.output_interval;
  result.dtopo = water.dtopo;
  result.metadata = source_metadata(config, *inputs);

  dem::EffectParameters entry;
  entry.objects["settings"] = coupling::WaterEntrySettings{body, water.entry_rule == WaterEntryRule::LowestPoint
                                                                     ? coupling::EntryRule::lowest_point
                                                                     : coupling::EntryRule::centre,
                                                           !water.continue_under_water, material_densities(config), result.record};
  effects.push_back(dem::make_effect("water_entry", entry));
  if (water.continue_under_water) {
    dem::EffectParameters forces;
    forces.objects["settings"] = coupling::WaterForcesSettings{body, material_densities(config), water.water_density,
                                                               water.drag_coefficient, gravity_of(config)};
    effects.push_back(dem::make_effect("water_forces", forces));
  }
  log_line = fmt::format("water entry: level {} m, rule {}, after entry {}; source grid {} x {} cells of {} m x {} m from ({}, {}), "
                         "every {} s{}",
                         body->level, result.metadata.entry_rule, result.metadata.after_entry, result.source_grid.width,
                         result.source_grid.height, result.source_grid.dx, result.source_grid.dy, result.source_grid.origin_x,
                         result.source_grid.origin_y, result.output_interval, result.dtopo ? ", with a GeoClaw dtopo file" : "");
  return result;
}

coupling::EntryTotals write_water_entry_outputs(const WaterCoupling& coupling, StagedOutputs& staged, double end_time) {
  const auto& events = coupling.record->events;
  const coupling::EntrySource source = coupling::grid_entries(events, coupling.source_grid, coupling.output_interval, end_time);
  // Each writer puts its file under the staged name (through its own temporary name and a rename).
  coupling::write_events_csv(staged.stage("water_entry_events.csv"), events);
  coupling::write_series_csv(staged.stage("water_entry_series.csv"), source);
  coupling::write_source_netcdf(staged.stage("water_entry.nc"), source, events, coupling.metadata);
  if (coupling.dtopo) coupling::write_source_dtopo(staged.stage("water_entry.dtopo"), source);
  return coupling::entry_totals(events, source);
}

namespace {

class WaterContribution final : public RunContribution {
 public:
  explicit WaterContribution(WaterCoupling coupling) : coupling_(std::move(coupling)) {}
  std::string name() const override { return "water_entry"; }
  void after_step(const dem::Simulation&) override {
    const auto& events = coupling_.record->events;
    for (; seen_ < events.size(); ++seen_) {
      const auto id = static_cast<std::size_t>(events[seen_].id);
      if (id >= entered_.size()) entered_.resize(id + 1, 0);
      entered_[id] = 1;
    }
  }
  // Asked for every ball not yet in the water at every step: a flag by id, not a hash lookup.
  bool entered_water(std::int64_t id) const override {
    return id >= 0 && static_cast<std::size_t>(id) < entered_.size() && entered_[static_cast<std::size_t>(id)];
  }
  void finish(const dem::Simulation& simulation, StagedOutputs& staged, SummaryFigures& figures) override {
    const coupling::EntryTotals totals = write_water_entry_outputs(coupling_, staged, simulation.time());
    figures.set("entered_mass_kg", totals.mass);
    figures.set("entered_volume_m3", totals.volume);
    figures.set_optional("first_entry_time_s", totals.first_time);
    figures.set("peak_entry_rate_kg_s", totals.peak_rate);
    figures.set("water_entry_events", static_cast<std::int64_t>(totals.event_count));
    spdlog::info("water entry: {} balls, {:.6g} kg, {:.6g} m³ entered; peak rate {:.6g} kg/s; source in water_entry.nc{}",
                 totals.event_count, totals.mass, totals.volume, totals.peak_rate, coupling_.dtopo ? " and water_entry.dtopo" : "");
  }

 private:
  WaterCoupling coupling_;
  std::size_t seen_ = 0;  // events already in entered_
  std::vector<std::uint8_t> entered_;  // by ball id: 1 once its entry event is recorded
};

}  // namespace

std::unique_ptr<RunContribution> make_water_contribution(WaterCoupling coupling) {
  return std::make_unique<WaterContribution>(std::move(coupling));
}

}  // namespace talus::pipeline
