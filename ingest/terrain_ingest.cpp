// ingest_terrain (see terrain_ingest.hpp): the order of the ingest steps and
// the checks and sums on the common grid. The GDAL work happens behind
// target_frame, grid_warp and polygon_rasterize; this file only combines grids:
// nodata holes, the release mask (polygon or threshold), thickness and volume,
// and the water mask.
#include "ingest/terrain_ingest.hpp"

#include "ingest/gdal_support.hpp"
#include "ingest/grid_warp.hpp"
#include "ingest/polygon_rasterize.hpp"
#include "ingest/target_frame.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>

namespace talus::ingest {
namespace {

using detail::Resampling;
using detail::TargetFrame;
using Mask = std::vector<std::uint8_t>;

// Bounding box (cell edges, target CRS) and count of the cells where `select` holds.
struct CellSet {
  std::int64_t count = 0;
  double min_x = HUGE_VAL, max_x = -HUGE_VAL, min_y = HUGE_VAL, max_y = -HUGE_VAL;  // m

  void add(const dem::GridGeometry& grid, int column, int row) {
    ++count;
    min_x = std::min(min_x, grid.origin_x + column * grid.dx);
    max_x = std::max(max_x, grid.origin_x + (column + 1) * grid.dx);
    max_y = std::max(max_y, grid.origin_y - row * grid.dy);
    min_y = std::min(min_y, grid.origin_y - (row + 1) * grid.dy);
  }
  std::string extent() const {
    return fmt::format("x {:.3f} to {:.3f} m, y {:.3f} to {:.3f} m (target CRS)", min_x, max_x, min_y, max_y);
  }
};

template <typename Predicate>
CellSet cells_where(const dem::GridGeometry& grid, Predicate select) {
  CellSet set;
  for (int row = 0; row < grid.height; ++row) {
    for (int column = 0; column < grid.width; ++column) {
      if (select(grid.index(column, row))) set.add(grid, column, row);
    }
  }
  return set;
}

// Probes the file first: a missing, corrupt or CRS-less raster gets the
// probe's precise message, prefixed with the input's role.
RasterInfo probe_input(const std::string& role, const std::string& path) {
  try {
    return probe_raster(path);
  } catch (const IngestError& error) {
    throw IngestError(role + ": " + error.what());
  }
}

// Elevations must be in metres: a declared unit other than metres is refused
// (an undeclared unit is taken as metres, as most DTMs leave it unset).
void require_metre_elevations(const std::string& role, const std::string& path, const RasterInfo& info) {
  std::string unit = info.value_unit;
  for (char& c : unit) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  static const std::set<std::string> metres = {"", "m", "metre", "meter", "metres", "meters"};
  if (metres.count(unit) == 0)
    detail::fail(role + " raster file", path,
                 fmt::format("elevations are in '{}'; Talus needs metres (convert the raster, e.g. gdal_calc.py)", info.value_unit));
}

// One raster on the frame, its holes inside `area` (and the source's
// footprint) filled or refused.
dem::HeightGrid load_checked_raster(const std::string& role, const std::string& path, const TargetFrame& frame,
                                    const Mask& area, bool fill, std::int64_t& filled_cells) {
  require_metre_elevations(role, path, probe_input(role, path));
  detail::WarpedRaster warped = detail::warp_to_frame(role + " raster file", path, frame, Resampling::Bilinear);
  Mask used = warped.covered;
  for (std::size_t cell = 0; cell < used.size(); ++cell) used[cell] &= area.empty() ? 1 : area[cell];
  if (fill) filled_cells += detail::fill_nodata_cells(warped.grid, used);
  const std::vector<double>& values = warped.grid.elevations;
  const CellSet holes = cells_where(warped.grid, [&](std::size_t cell) { return used[cell] && std::isnan(values[cell]); });
  if (holes.count > 0) {
    detail::fail(role + " raster file", path,
                 fmt::format("{} nodata cell{} (holes) inside the area used, within {}; fix the raster or ask for "
                             "nodata filling",
                             holes.count, holes.count == 1 ? "" : "s", holes.extent()));
  }
  return std::move(warped.grid);
}

dem::HeightGrid load_unchecked_raster(const std::string& role, const std::string& path, const TargetFrame& frame,
                                      Resampling resampling) {
  probe_input(role, path);
  return detail::warp_to_frame(role + " raster file", path, frame, resampling).grid;
}

Mask valid_cells(const dem::HeightGrid& grid) {
  Mask valid(grid.cell_count());
  for (std::size_t cell = 0; cell < valid.size(); ++cell) valid[cell] = std::isnan(grid.elevations[cell]) ? 0 : 1;
  return valid;
}

Mask release_from_polygon(const IngestRequest& request, const TargetFrame& frame, const TerrainInputs& inputs) {
  const std::string& path = *request.release_polygon;
  Mask mask = detail::rasterize_polygons("release polygon file", path, frame, detail::PolygonExtent::InsideGrid);
  const auto& terrain = inputs.terrain.elevations;
  const CellSet bare = cells_where(inputs.terrain, [&](std::size_t cell) { return mask[cell] && std::isnan(terrain[cell]); });
  if (bare.count > 0) {
    detail::fail("release polygon file", path,
                 fmt::format("covers {} cells without terrain (beyond the terrain raster's edge), within {}",
                             bare.count, bare.extent()));
  }
  if (inputs.detachment) {
    const auto& detachment = inputs.detachment->elevations;
    const CellSet uncovered =
        cells_where(inputs.terrain, [&](std::size_t cell) { return mask[cell] && std::isnan(detachment[cell]); });
    if (uncovered.count > 0) {
      detail::fail("detachment raster file", *request.detachment,
                   fmt::format("does not cover {} cells of the release polygon '{}', within {}", uncovered.count,
                               path, uncovered.extent()));
    }
  }
  return mask;
}

Mask release_from_threshold(const IngestRequest& request, const TerrainInputs& inputs) {
  const auto& terrain = inputs.terrain.elevations;
  const auto& detachment = inputs.detachment->elevations;
  Mask mask(terrain.size(), 0);
  for (std::size_t cell = 0; cell < mask.size(); ++cell) {
    mask[cell] = terrain[cell] - detachment[cell] > request.release_threshold ? 1 : 0;  // false for NaN
  }
  if (std::none_of(mask.begin(), mask.end(), [](std::uint8_t cell) { return cell != 0; })) {
    detail::fail("detachment raster file", *request.detachment,
                 fmt::format("lies nowhere more than the release threshold {} m below the terrain: no release area",
                             request.release_threshold));
  }
  return mask;
}

ReleaseStatistics release_statistics(const IngestRequest& request, const TerrainInputs& inputs) {
  const dem::HeightGrid& terrain = inputs.terrain;
  const dem::HeightGrid& detachment = *inputs.detachment;
  const Mask& mask = inputs.release_mask;
  const double tolerance = request.negative_thickness_tolerance;
  const auto thickness = [&](std::size_t cell) { return terrain.elevations[cell] - detachment.elevations[cell]; };
  const CellSet above = cells_where(terrain, [&](std::size_t cell) { return mask[cell] && thickness(cell) < -tolerance; });
  ReleaseStatistics statistics;
  statistics.minimum_thickness = HUGE_VAL;
  statistics.maximum_thickness = -HUGE_VAL;
  for (std::size_t cell = 0; cell < mask.size(); ++cell) {
    if (!mask[cell]) continue;
    ++statistics.cell_count;
    statistics.volume += std::max(thickness(cell), 0.0) * terrain.cell_area();
    statistics.minimum_thickness = std::min(statistics.minimum_thickness, thickness(cell));
    statistics.maximum_thickness = std::max(statistics.maximum_thickness, thickness(cell));
  }
  if (above.count > 0) {
    detail::fail("detachment raster file", *request.detachment,
                 fmt::format("lies above the terrain by more than the tolerance {} m in {} release cell{} (by up to "
                             "{:.3f} m), within {}",
                             tolerance, above.count, above.count == 1 ? "" : "s", -statistics.minimum_thickness,
                             above.extent()));
  }
  statistics.area = static_cast<double>(statistics.cell_count) * terrain.cell_area();
  statistics.mean_thickness = statistics.volume / statistics.area;
  return statistics;
}

void ingest_release(const IngestRequest& request, const TargetFrame& frame, TerrainInputs& inputs) {
  if (request.release_polygon) {
    inputs.release_mask = release_from_polygon(request, frame, inputs);
  } else if (inputs.detachment) {
    inputs.release_mask = release_from_threshold(request, inputs);
  }
  if (inputs.detachment && !inputs.release_mask.empty()) inputs.release = release_statistics(request, inputs);
}

// Where water may be: everywhere, inside the polygon, or on nonzero cells of the mask raster.
Mask water_limit(const WaterRequest& water, const TargetFrame& frame) {
  Mask limit(frame.geometry.cell_count(), 1);
  if (water.mask_polygon) {
    limit = detail::rasterize_polygons("water mask polygon file", *water.mask_polygon, frame,
                                       detail::PolygonExtent::OverlapsGrid);
  }
  if (water.mask_raster) {
    const dem::HeightGrid mask = load_unchecked_raster("water mask", *water.mask_raster, frame, Resampling::Nearest);
    for (std::size_t cell = 0; cell < limit.size(); ++cell) {
      const double value = mask.elevations[cell];
      limit[cell] &= (!std::isnan(value) && value != 0.0) ? 1 : 0;
    }
  }
  return limit;
}

void ingest_water(const WaterRequest& water, const std::string& terrain_path, const TargetFrame& frame, TerrainInputs& inputs) {
  inputs.water_level = water.level;
  dem::HeightGrid bed = inputs.terrain;
  if (water.bathymetry) {
    inputs.bathymetry = load_unchecked_raster("bathymetry", *water.bathymetry, frame, Resampling::Bilinear);
    for (std::size_t cell = 0; cell < bed.elevations.size(); ++cell) {
      const double depth_surface = inputs.bathymetry->elevations[cell];
      if (!std::isnan(depth_surface)) bed.elevations[cell] = depth_surface;
    }
  }
  const Mask limit = water_limit(water, frame);
  inputs.water_mask.assign(bed.cell_count(), 0);
  for (std::size_t cell = 0; cell < bed.elevations.size(); ++cell) {
    inputs.water_mask[cell] = (limit[cell] && bed.elevations[cell] <= water.level) ? 1 : 0;  // false for NaN
  }
  // A level over every cell leaves no dry land to release from: a wrong level or vertical datum.
  double highest = -std::numeric_limits<double>::infinity();
  bool some_dry = false;
  for (std::size_t cell = 0; cell < bed.elevations.size(); ++cell) {
    const double elevation = inputs.terrain.elevations[cell];
    if (std::isnan(elevation)) continue;
    highest = std::max(highest, elevation);
    some_dry = some_dry || inputs.water_mask[cell] == 0;
  }
  if (!some_dry) {
    detail::fail("terrain raster file", terrain_path,
                 fmt::format("the water level {} m (water.level) is above every cell (the highest is {:.3f} m): no dry land is "
                             "left; check the level and the vertical datum of the rasters",
                             water.level, highest));
  }
  inputs.water_bed = std::move(bed);
}

}  // namespace

TerrainInputs ingest_terrain(const IngestRequest& request) {
  probe_input("terrain", request.terrain);
  const TargetFrame frame = detail::choose_target_frame(request.terrain, request.target_crs, request.area_of_interest);
  TerrainInputs inputs;
  inputs.crs_wkt = frame.crs_wkt;
  inputs.crs_name = frame.crs_name;
  inputs.crs_grid_mapping = frame.grid_mapping;
  inputs.terrain = load_checked_raster("terrain", request.terrain, frame, {}, request.fill_nodata,
                                       inputs.filled_cell_count);
  if (request.detachment) {
    inputs.detachment = load_checked_raster("detachment", *request.detachment, frame, valid_cells(inputs.terrain),
                                            request.fill_nodata, inputs.filled_cell_count);
  }
  ingest_release(request, frame, inputs);
  if (request.water) ingest_water(*request.water, request.terrain, frame, inputs);
  return inputs;
}

}  // namespace talus::ingest
