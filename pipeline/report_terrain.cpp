// The scene behind a run directory, for the report's maps (see
// report_data.hpp): resolved_config.toml is read with toml++ (only the keys
// the maps need, so a run written by a newer Talus with more keys still
// reports), and its DTM and water body go through the ingest stage exactly as
// the run read them (same target CRS and area of interest, hence the same
// grid). GDAL stays in the ingest stage.
#include "pipeline/report_data.hpp"

#include "ingest/terrain_ingest.hpp"
#include "pipeline/errors.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <toml++/toml.h>

namespace talus::pipeline::report {
namespace {

std::optional<std::string> optional_text(const toml::table& table, std::string_view key) {
  if (const auto value = table[key].value<std::string>()) return *value;
  return std::nullopt;
}

ingest::IngestRequest ingest_request(const toml::table& terrain, const toml::table* water) {
  ingest::IngestRequest request;
  request.terrain = optional_text(terrain, "dtm").value_or("");
  request.target_crs = optional_text(terrain, "target_crs");
  request.fill_nodata = terrain["fill_nodata"].value_or(false);
  if (const auto* box = terrain["area_of_interest"].as_table()) {
    request.area_of_interest = ingest::BoundingBox{(*box)["min_x"].value_or(0.0), (*box)["min_y"].value_or(0.0),
                                                   (*box)["max_x"].value_or(0.0), (*box)["max_y"].value_or(0.0)};
  }
  if (water) {
    ingest::WaterRequest water_request;
    water_request.level = (*water)["level"].value_or(0.0);
    water_request.mask_polygon = optional_text(*water, "mask_polygon");
    water_request.mask_raster = optional_text(*water, "mask_raster");
    water_request.bathymetry = optional_text(*water, "bathymetry");
    request.water = water_request;
  }
  return request;
}

}  // namespace

SceneOfRun read_scene_of_run(const std::filesystem::path& resolved_config) {
  SceneOfRun scene;
  if (!std::filesystem::exists(resolved_config)) {
    scene.terrain_note = fmt::format("no {} in the run directory", resolved_config.filename().string());
    return scene;
  }
  toml::table root;
  try {
    root = toml::parse_file(resolved_config.string());
  } catch (const toml::parse_error& error) {
    throw InputError(fmt::format("{}:{}:{}: {}", resolved_config.string(), error.source().begin.line,
                                 error.source().begin.column, error.description()));
  }
  scene.known = true;
  const toml::table* water = root["water"].as_table();
  scene.has_water = water != nullptr;
  const toml::table* terrain = root["terrain"].as_table();
  if (!terrain || !optional_text(*terrain, "dtm")) {
    scene.terrain_note = "the scene has no [terrain] DTM";
    return scene;
  }
  try {
    ingest::TerrainInputs inputs = ingest::ingest_terrain(ingest_request(*terrain, water));
    scene.terrain = RunTerrain{std::move(inputs.terrain), std::move(inputs.water_mask), inputs.crs_name};
  } catch (const ingest::IngestError& error) {
    // The run's outputs still report; the maps say why they have no hillshade.
    scene.terrain_note = fmt::format("the DTM could not be read: {}", error.what());
    spdlog::warn("{}: {}", resolved_config.string(), scene.terrain_note);
  }
  return scene;
}

}  // namespace talus::pipeline::report
