// terrain_ingest_request, ingest_scene_terrain and summarize_terrain (see
// terrain_inputs.hpp): a field-by-field copy of the typed config into the
// ingest request, and the summary `talus validate` prints.
#include "pipeline/terrain_inputs.hpp"

#include "pipeline/errors.hpp"

#include <fmt/format.h>

namespace talus::pipeline {
namespace {

std::optional<std::string> path_text(const std::optional<std::filesystem::path>& path) {
  return path ? std::optional<std::string>(path->string()) : std::nullopt;
}

}  // namespace

ingest::IngestRequest terrain_ingest_request(const SceneConfig& config) {
  const TerrainConfig& terrain = config.terrain.value();
  ingest::IngestRequest request;
  request.terrain = terrain.dtm.string();
  request.detachment = path_text(terrain.detachment);
  request.release_polygon = path_text(terrain.release_area);
  request.target_crs = terrain.target_crs;
  request.fill_nodata = terrain.fill_nodata;
  request.release_threshold = terrain.release_threshold;
  request.negative_thickness_tolerance = terrain.negative_thickness_tolerance;
  if (const auto& box = terrain.area_of_interest) request.area_of_interest = ingest::BoundingBox{(*box)[0], (*box)[1], (*box)[2], (*box)[3]};
  if (config.water) {
    ingest::WaterRequest water;
    water.level = config.water->level;
    water.mask_polygon = path_text(config.water->mask_polygon);
    water.mask_raster = path_text(config.water->mask_raster);
    water.bathymetry = path_text(config.water->bathymetry);
    request.water = water;
  }
  return request;
}

ingest::TerrainInputs ingest_scene_terrain(const SceneConfig& config) {
  try {
    return ingest::ingest_terrain(terrain_ingest_request(config));
  } catch (const ingest::IngestError& error) {
    throw InputError(error.what());
  }
}

std::string summarize_terrain(const ingest::TerrainInputs& inputs) {
  const auto& grid = inputs.terrain;
  std::string text = fmt::format("terrain: {} x {} cells of {:.2f} m x {:.2f} m in {}", grid.width, grid.height,
                                 grid.dx, grid.dy, inputs.crs_name);
  if (inputs.filled_cell_count > 0) text += fmt::format(", {} nodata cells filled", inputs.filled_cell_count);
  if (inputs.release) {
    text += fmt::format("; release {} cells, {:.4g} m³ (thickness {:.2f} to {:.2f} m)", inputs.release->cell_count,
                        inputs.release->volume, inputs.release->minimum_thickness, inputs.release->maximum_thickness);
  } else if (!inputs.release_mask.empty()) {
    text += "; release area without detachment (no volume)";
  }
  if (inputs.water_level) {
    std::size_t wet = 0;
    for (const auto cell : inputs.water_mask) wet += cell;
    text += fmt::format("; water at {} m on {} cells", *inputs.water_level, wet);
  }
  return text;
}

}  // namespace talus::pipeline
