// The two rasters the report's maps are drawn from, computed here rather than
// by gnuplot so that they can be tested: the hillshade of the DTM (Horn's
// method, as GDAL's gdaldem computes it) and the deposit thickness (the balls'
// solid volume per grid cell over the cell area). Plain data, no IO.
#pragma once

#include "dem/height_grid.hpp"

#include <vector>

namespace talus::pipeline::report {

// Where the light comes from: azimuth clockwise from north, altitude above
// the horizon, degrees. The cartographic default: from the north-west, 45°.
struct LightDirection {
  double azimuth_deg = 315.0;
  double altitude_deg = 45.0;
};

// Hillshade of `grid` in [0, 1], row-major like the grid: the cosine of the
// angle between the surface normal and the light, clipped at 0 (cells facing
// away are black). The gradient is Horn's (1981) 3 × 3 estimate:
//   dz/dx = ((c + 2f + i) − (a + 2d + g)) / (8 dx),
//   dz/dy = ((a + 2b + c) − (g + 2h + i)) / (8 dy)   (y north, row 0 north),
// with a b c the row to the north, d e f the cell's row, g h i the row to the
// south, i.e. the 1-2-1 weighted mean of the central differences of the three
// rows (columns for dz/dy). At the grid's edge and next to cells without a
// value a row's difference is one-sided from the cell's own line, and a row
// without any difference drops out of the mean (weights renormalised), so the
// estimate stays exact on planes everywhere, as Horn's is inside. The normal is
// (−dz/dx, −dz/dy, 1) / |·|, the light (sin A cos h, cos A cos h, sin h).
// Cells without a value are NaN.
std::vector<double> hillshade(const dem::HeightGrid& grid, const LightDirection& light = {});

// Deposit thickness, m: Σ (4/3) π r³ over the balls whose centre lies in a
// cell, divided by the cell area. The grid is aligned to multiples of
// `cell_size` (m) and covers every ball centre.
struct DepositGrid : dem::GridGeometry {
  std::vector<double> thickness;  // m, row-major, row 0 north
};
DepositGrid deposit_thickness(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& radius,
                              double cell_size);

// The report's cell size for deposit maps: one diameter of the largest ball,
// so that a cell holds about one ball of a single layer. 0 without balls.
double deposit_cell_size(const std::vector<double>& radius);

}  // namespace talus::pipeline::report
