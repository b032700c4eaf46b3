// Internal to talus_mesh (not part of its public API): triangles whose
// corners are cell centres of a HeightGrid, named by cell index, and the exact
// integer scan that visits the cell centres inside such a triangle with the
// elevation the triangle interpolates there. The greedy TIN (greedy_tin.cpp),
// the full-resolution mesh and the error measurement (terrain_mesh.cpp) all
// use this one scan, so "inside" and "interpolated" mean the same thing
// everywhere. Also the meshable domain: the cell quads whose four corners are
// valid. No CGAL here.
#pragma once

#include "dem/height_grid.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace talus::mesh::detail {

// Corners as cell indices (row * width + column), counter-clockwise seen from
// above (x east, y north).
using CellTriangle = std::array<std::int32_t, 3>;

// The meshable part of a grid: the quad between the centres of cells
// (c, r), (c+1, r), (c, r+1), (c+1, r+1) belongs to it when all four cells
// are valid. Quad (c, r) is stored at r * (width - 1) + c.
struct RasterDomain {
  int quad_columns = 0;  // width - 1
  int quad_rows = 0;     // height - 1
  std::vector<std::uint8_t> quads;      // 1 = quad in the domain
  std::vector<std::uint8_t> cells;      // per cell: 1 = corner of a domain quad
  std::int64_t domain_cell_count = 0;   // cells with cells[i] == 1
  std::int64_t domain_quad_count = 0;

  bool quad(std::int64_t column, std::int64_t row) const {
    return column >= 0 && row >= 0 && column < quad_columns && row < quad_rows &&
           quads[static_cast<std::size_t>(row * quad_columns + column)] != 0;
  }
};

RasterDomain raster_domain(const dem::HeightGrid& grid);

// The full-resolution triangulation: two triangles per domain quad, split
// along the diagonal from its south-west to its north-east cell centre.
std::vector<CellTriangle> full_resolution_triangles(const dem::HeightGrid& grid, const RasterDomain& domain);

namespace scan_detail {
inline std::int64_t floor_divide(std::int64_t numerator, std::int64_t denominator) {
  std::int64_t quotient = numerator / denominator;
  if ((numerator % denominator != 0) && ((numerator < 0) != (denominator < 0))) --quotient;
  return quotient;
}
inline std::int64_t ceil_divide(std::int64_t numerator, std::int64_t denominator) {
  return -floor_divide(-numerator, denominator);
}
}  // namespace scan_detail

// Calls visit(cell_index, interpolated_elevation_m) for every cell centre
// inside the triangle or on its edges, corners included. Works in the
// integer (column, row) space of the grid, so the inside test is exact; the
// elevation is the barycentric interpolation of the corner elevations.
// Degenerate (collinear) triangles visit nothing.
template <class Visit>
void scan_triangle(const dem::HeightGrid& grid, const CellTriangle& triangle, Visit&& visit) {
  const std::int64_t width = grid.width;
  std::int64_t column[3], row[3];
  double z[3];
  for (int k = 0; k < 3; ++k) {
    column[k] = triangle[k] % width;
    row[k] = triangle[k] / width;
    z[k] = grid.elevations[static_cast<std::size_t>(triangle[k])];
  }
  // Edge function of the edge opposite corner k: twice the signed area of
  // (corner k+1, corner k+2, p); it is linear in p: slope * c + intercept(r).
  std::int64_t slope[3], row_factor[3], constant[3];
  for (int k = 0; k < 3; ++k) {
    const int from = (k + 1) % 3, to = (k + 2) % 3;
    const std::int64_t delta_column = column[to] - column[from], delta_row = row[to] - row[from];
    slope[k] = -delta_row;
    row_factor[k] = delta_column;
    constant[k] = -delta_column * row[from] + delta_row * column[from];
  }
  const std::int64_t doubled_area = slope[0] * column[0] + row_factor[0] * row[0] + constant[0];
  if (doubled_area == 0) return;
  const std::int64_t sign = doubled_area > 0 ? 1 : -1;
  const double inverse_area = 1.0 / static_cast<double>(doubled_area);
  const std::int64_t row_begin = std::min({row[0], row[1], row[2]});
  const std::int64_t row_end = std::max({row[0], row[1], row[2]});
  const std::int64_t column_min = std::min({column[0], column[1], column[2]});
  const std::int64_t column_max = std::max({column[0], column[1], column[2]});
  for (std::int64_t r = row_begin; r <= row_end; ++r) {
    std::int64_t low = column_min, high = column_max;
    std::int64_t intercept[3];
    for (int k = 0; k < 3 && low <= high; ++k) {
      intercept[k] = row_factor[k] * r + constant[k];
      // Inside: sign * (slope * c + intercept) >= 0.
      const std::int64_t a = sign * slope[k], b = sign * intercept[k];
      if (a > 0) low = std::max(low, scan_detail::ceil_divide(-b, a));
      else if (a < 0) high = std::min(high, scan_detail::floor_divide(-b, a));
      else if (b < 0) high = low - 1;
    }
    for (std::int64_t c = low; c <= high; ++c) {
      const double interpolated = (static_cast<double>(slope[0] * c + intercept[0]) * z[0] +
                                   static_cast<double>(slope[1] * c + intercept[1]) * z[1] +
                                   static_cast<double>(slope[2] * c + intercept[2]) * z[2]) * inverse_area;
      visit(static_cast<std::int32_t>(r * width + c), interpolated);
    }
  }
}

}  // namespace talus::mesh::detail
