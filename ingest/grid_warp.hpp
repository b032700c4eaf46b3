// Resampling one raster input onto the common target frame with GDAL's warper
// (into an in-memory dataset), and filling nodata holes with GDAL's
// FillNodata. Internal to ingest; no GDAL types here.
#pragma once

#include "dem/height_grid.hpp"
#include "ingest/target_frame.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace talus::ingest::detail {

enum class Resampling { Bilinear, Nearest };

struct WarpedRaster {
  dem::HeightGrid grid;  // band 1 on the frame's cells; NaN = nodata or outside the source
  // 1 where the cell centre falls inside the source raster's footprint: a NaN
  // cell there is a hole in the source, elsewhere just beyond its edge.
  std::vector<std::uint8_t> covered;
};

// Reads band 1 of `path` resampled onto `frame` (the source's nodata value
// honoured). `description` names the input in errors ("detachment raster
// file"). Throws IngestError when the file cannot be opened or read, has no
// CRS, or its CRS cannot be transformed to the frame's.
WarpedRaster warp_to_frame(const std::string& description, const std::string& path, const TargetFrame& frame,
                           Resampling resampling);

// Fills the NaN cells of `grid` where `fill_area` is 1 with GDAL's FillNodata
// (inverse-distance interpolation from the valid cells, searching up to the
// whole grid); cells outside `fill_area` stay as they were. Returns the number
// of cells that received a value.
std::int64_t fill_nodata_cells(dem::HeightGrid& grid, const std::vector<std::uint8_t>& fill_area);

}  // namespace talus::ingest::detail
