// The still water body as the coupling stage sees it: a level and the wet
// cells of the common metric grid, handed over by the pipeline from the
// ingest stage as plain data (coupling/ needs no GDAL). A point is in the
// water body when it lies over a wet cell; the grid's frame and CRS are
// those of the terrain.
#pragma once

#include "dem/height_grid.hpp"

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace talus::coupling {

struct WaterBody {
  double level = 0.0;               // m, elevation of the still water surface
  dem::GridGeometry grid;           // the terrain grid (row 0 north)
  std::vector<std::uint8_t> wet;    // one per cell of `grid`: 1 = water may be there

  // The cell under (x, y) in m, if inside the grid.
  std::optional<std::size_t> cell_at(double x, double y) const {
    const double column = std::floor((x - grid.origin_x) / grid.dx), row = std::floor((grid.origin_y - y) / grid.dy);
    if (!(column >= 0.0 && row >= 0.0 && column < grid.width && row < grid.height)) return std::nullopt;
    return grid.index(static_cast<int>(column), static_cast<int>(row));
  }
  bool covers(double x, double y) const {
    const auto cell = cell_at(x, y);
    return cell && wet[*cell] != 0;
  }
};

}  // namespace talus::coupling
