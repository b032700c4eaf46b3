// Ingest -> mesh -> pack and settle, for terrain-driven scenes (see the header).
#include "pipeline/terrain_scene.hpp"

#include "mesh/release_packing.hpp"
#include "mesh/terrain_mesh.hpp"
#include "pipeline/release_cache.hpp"
#include "pipeline/terrain_inputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace talus::pipeline {

namespace {

// The surface the rock slides on: the detachment over the release cells, the
// bed (bathymetry where given) under the water, the terrain elsewhere.
dem::HeightGrid sliding_surface(const ingest::TerrainInputs& inputs) {
  dem::HeightGrid surface = inputs.terrain;
  for (std::size_t cell = 0; cell < surface.elevations.size(); ++cell) {
    if (inputs.bathymetry && inputs.water_mask[cell] != 0) surface.elevations[cell] = inputs.water_bed->elevations[cell];
    if (inputs.release_mask[cell] != 0) surface.elevations[cell] = inputs.detachment->elevations[cell];
  }
  return surface;
}

// Cells on either side of the shoreline (the bed crossing the water level
// between 4-neighbours): kept at full resolution, where the rock enters the water.
void mark_shoreline(const dem::HeightGrid& terrain, double level, std::vector<std::uint8_t>& keep) {
  auto wet = [&](int column, int row) { return terrain.elevation(column, row) <= level; };
  for (int row = 0; row < terrain.height; ++row)
    for (int column = 0; column < terrain.width; ++column) {
      if (!terrain.is_valid(column, row)) continue;
      const int neighbours[4][2] = {{column + 1, row}, {column - 1, row}, {column, row + 1}, {column, row - 1}};
      for (const auto& [c, r] : neighbours)
        if (terrain.contains_cell(c, r) && terrain.is_valid(c, r) && wet(c, r) != wet(column, row))
          keep[terrain.index(column, row)] = 1;
    }
}

mesh::PackingOptions packing_options(const SceneConfig& config, int threads) {
  const ReleaseConfig& release = *config.release;
  mesh::PackingOptions options;
  options.minimum_radius = release.r_min;
  options.maximum_radius = release.r_max;
  options.target_count = release.ball_count;
  options.rock_density = config.materials.at(release.material_index).density;
  options.seed = release.seed;
  options.max_settling_steps = release.settling_steps;
  options.safety_factor = release.settling_safety_factor;
  options.threads = threads;
  return options;
}

std::filesystem::path cache_directory(const SceneConfig& config) {
  return config.output.stage_cache.empty() ? config.output.directory.parent_path() / ".talus-cache" : config.output.stage_cache;
}

// The settled release from the cache beside the run directories, or packed now (and cached).
std::vector<dem::BallDefinition> packed_release(const SceneConfig& config, const ingest::TerrainInputs& inputs, int threads,
                                                std::vector<std::string>& report_lines) {
  const mesh::PackingOptions options = packing_options(config, threads);
  const std::uint64_t key = release_cache_key(inputs.terrain, *inputs.detachment, inputs.release_mask, inputs.crs_wkt, options);
  const std::filesystem::path cache = cache_directory(config);
  const CacheEntryLock lock(cache, fmt::format("release-{:016x}", key));
  if (auto cached = load_cached_release(cache, key)) {
    report_lines.push_back(fmt::format("release: reused the packed release {:016x} from {}: {}", key, cache.string(), cached->summary));
    return std::move(cached->balls);
  }
  const mesh::PackingResult packing = mesh::pack_release_volume(inputs.terrain, *inputs.detachment, inputs.release_mask, options);
  report_lines.push_back("release: " + packing.summary);
  if (!packing.target_met)
    throw InputError(fmt::format("{}: release.ball_count = {} balls of r = {} to {} m do not fit in the release volume "
                                 "({} fitted); lower ball_count or the radii",
                                 config.source_file.string(), config.release->ball_count, config.release->r_min,
                                 config.release->r_max, packing.ball_count));
  try {  // a cache that cannot be written only costs time next run
    store_cached_release(cache, key, {packing.balls, packing.summary});
  } catch (const std::exception& error) {
    report_lines.push_back(fmt::format("release: not cached ({})", error.what()));
  }
  return packing.balls;
}

// The sliding-surface mesh from the cache, or meshed now (and cached).
dem::TriangleMesh meshed_surface(const SceneConfig& config, const ingest::TerrainInputs& inputs, std::vector<std::string>& report_lines) {
  mesh::MeshOptions options;
  options.vertical_tolerance = config.terrain->mesh_tolerance;
  options.keep_full_resolution = inputs.release_mask;
  if (inputs.water_level) mark_shoreline(*inputs.water_bed, *inputs.water_level, options.keep_full_resolution);
  const dem::HeightGrid surface = sliding_surface(inputs);
  const std::uint64_t key = mesh_cache_key(surface, options.keep_full_resolution, options.vertical_tolerance, options.max_triangle_count);
  const std::filesystem::path cache = cache_directory(config);
  const CacheEntryLock lock(cache, fmt::format("mesh-{:016x}", key));
  if (auto cached = load_cached_mesh(cache, key)) {
    report_lines.push_back(fmt::format("sliding surface: reused the mesh {:016x} from {}: {}", key, cache.string(), cached->summary));
    return std::move(cached->mesh);
  }
  mesh::MeshResult meshed = mesh::mesh_height_grid(surface, options);
  const std::string summary = mesh::summary(meshed.report);
  report_lines.push_back("sliding surface: " + summary);
  try {  // a cache that cannot be written only costs time next run
    store_cached_mesh(cache, key, {meshed.mesh, summary});
  } catch (const std::exception& error) {
    report_lines.push_back(fmt::format("sliding surface: not cached ({})", error.what()));
  }
  return std::move(meshed.mesh);
}

dem::Box footprint(const dem::HeightGrid& grid, double reach) {
  double low = INFINITY, high = -INFINITY;
  for (const double z : grid.elevations)
    if (std::isfinite(z)) {
      low = std::min(low, z);
      high = std::max(high, z);
    }
  return {dem::Vector3(grid.origin_x, grid.south_edge(), low - reach), dem::Vector3(grid.east_edge(), grid.origin_y, high + 100.0 * reach)};
}

}  // namespace

TerrainScene build_terrain_scene(const SceneConfig& config, int threads) {
  const std::string file = config.source_file.string();
  if (!config.release) throw InputError(fmt::format("{}: a [terrain] scene needs a [release] table (r_min, r_max, ball_count)", file));
  ingest::TerrainInputs inputs = ingest_scene_terrain(config);
  if (!inputs.detachment || inputs.release_mask.empty())
    throw InputError(fmt::format("{}: terrain.detachment is needed to know the release volume", file));
  TerrainScene scene;
  scene.report_lines.push_back(summarize_terrain(inputs));
  try {
    scene.domain = footprint(sliding_surface(inputs), 10.0 * config.release->r_max);  // the bed under the water included
    scene.walls.push_back(dem::make_mesh_wall("sliding_surface", meshed_surface(config, inputs, scene.report_lines)));

    scene.balls = packed_release(config, inputs, threads, scene.report_lines);
    for (auto& ball : scene.balls) ball.material = static_cast<std::int32_t>(config.release->material_index);
  } catch (const mesh::TerrainMeshError& error) {
    throw InputError(fmt::format("{}: meshing the terrain: {}", file, error.what()));
  } catch (const std::invalid_argument& error) {
    throw InputError(fmt::format("{}: filling the release volume: {}", file, error.what()));
  }
  scene.inputs = std::move(inputs);
  return scene;
}

}  // namespace talus::pipeline
