// A regular, north-up grid of elevations in a projected metric frame: the one
// raster type shared by ingest (which fills it from GDAL rasters), mesh (which
// triangulates it) and coupling (which uses it for the water grid). Plain data
// with index arithmetic and cell-centre accessors; no IO, Eigen only.
//
// Layout: row 0 is the northernmost row, column 0 the westernmost column;
// elevations are row-major (index = row * width + column). A cell without a
// value (nodata) holds NaN. Units: metres throughout.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace talus::dem {

// Where the cells of a grid lie: the frame shared by a HeightGrid and any mask
// of the same shape (one std::uint8_t per cell, same order).
struct GridGeometry {
  double origin_x = 0.0;  // m, x of the west edge of column 0
  double origin_y = 0.0;  // m, y of the north edge of row 0
  double dx = 0.0;        // m, cell width (x step per column), > 0
  double dy = 0.0;        // m, cell height (y decreases by dy per row), > 0
  int width = 0;          // columns
  int height = 0;         // rows

  std::size_t cell_count() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
  std::size_t index(int column, int row) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(width) + static_cast<std::size_t>(column);
  }
  bool contains_cell(int column, int row) const { return column >= 0 && column < width && row >= 0 && row < height; }
  double cell_area() const { return dx * dy; }  // m²

  double cell_centre_x(int column) const { return origin_x + (column + 0.5) * dx; }  // m
  double cell_centre_y(int row) const { return origin_y - (row + 0.5) * dy; }        // m
  Eigen::Vector2d cell_centre(int column, int row) const { return {cell_centre_x(column), cell_centre_y(row)}; }

  double east_edge() const { return origin_x + width * dx; }    // m
  double south_edge() const { return origin_y - height * dy; }  // m
};

struct HeightGrid : GridGeometry {
  std::vector<double> elevations;  // m, row-major, row 0 north; NaN = nodata

  // A grid of the given geometry with every cell set to `value` (default nodata).
  static HeightGrid filled(const GridGeometry& geometry, double value = std::numeric_limits<double>::quiet_NaN()) {
    HeightGrid grid;
    static_cast<GridGeometry&>(grid) = geometry;
    grid.elevations.assign(geometry.cell_count(), value);
    return grid;
  }

  const GridGeometry& geometry() const { return *this; }

  double elevation(int column, int row) const { return elevations[index(column, row)]; }
  double& elevation(int column, int row) { return elevations[index(column, row)]; }
  bool is_valid(int column, int row) const { return !std::isnan(elevation(column, row)); }

  // Cell centre with its elevation (z is NaN for a nodata cell).
  Eigen::Vector3d cell_point(int column, int row) const {
    return {cell_centre_x(column), cell_centre_y(row), elevation(column, row)};
  }

  std::size_t valid_cell_count() const {
    std::size_t count = 0;
    for (const double value : elevations) count += std::isnan(value) ? 0 : 1;
    return count;
  }
};

}  // namespace talus::dem
