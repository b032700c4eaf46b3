// Height grids built in code for the terrain-meshing tests (plane, cone,
// V-valley, the wedge between two planes), and an error check independent of
// the mesher: every valid cell centre is located in the output mesh by a
// floating-point barycentric test in world coordinates and compared with the
// linear interpolation there.
#pragma once

#include "dem/height_grid.hpp"
#include "dem/triangle_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace talus::test {

// A grid at UTM-sized coordinates whose elevation is surface(east, south) in
// metres, with east and south measured from the centre of cell (0, 0).
inline dem::HeightGrid synthetic_grid(int width, int height, double cell_size,
                                      const std::function<double(double, double)>& surface) {
  dem::GridGeometry geometry;
  geometry.origin_x = 288776.25;  // m
  geometry.origin_y = 9120760.75;  // m
  geometry.dx = cell_size;
  geometry.dy = cell_size;
  geometry.width = width;
  geometry.height = height;
  dem::HeightGrid grid = dem::HeightGrid::filled(geometry, 0.0);
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) {
      grid.elevation(column, row) = surface(column * cell_size, row * cell_size);
    }
  }
  return grid;
}

struct NamedSurface {
  std::string name;
  std::function<double(double, double)> surface;  // (east m, south m) -> m
};

// Over a 200 m × 160 m extent (101 × 81 cells of 2 m).
inline std::vector<NamedSurface> test_surfaces() {
  return {
      {"cone", [](double east, double south) { return std::max(0.0, 60.0 - 0.6 * std::hypot(east - 100.0, south - 80.0)); }},
      {"V-valley", [](double east, double south) { return 0.35 * std::abs(east - 93.0) + 0.05 * south; }},
      {"wedge", [](double east, double south) {
         return std::max(0.4 * east + 0.1 * south, -0.3 * east + 0.25 * south + 50.0);
       }},
  };
}

struct IndependentError {
  double max_error = 0.0;  // m
  long located = 0;        // cell centres found in some triangle
  long missing = 0;        // valid cell centres in no triangle
};

// Brute force over triangles binned by bounding box into the raster cells.
inline IndependentError independent_vertical_error(const dem::HeightGrid& grid, const dem::TriangleMesh& mesh) {
  std::vector<std::vector<std::size_t>> bins(grid.cell_count());
  for (std::size_t triangle = 0; triangle < mesh.triangle_count(); ++triangle) {
    double min_x = 1e300, max_x = -1e300, min_y = 1e300, max_y = -1e300;
    for (int corner = 0; corner < 3; ++corner) {
      const auto point = mesh.vertex(triangle, corner);
      min_x = std::min(min_x, point.x()), max_x = std::max(max_x, point.x());
      min_y = std::min(min_y, point.y()), max_y = std::max(max_y, point.y());
    }
    const int column_begin = std::max(0, static_cast<int>(std::floor((min_x - grid.origin_x) / grid.dx - 0.5)));
    const int column_end = std::min(grid.width - 1, static_cast<int>(std::ceil((max_x - grid.origin_x) / grid.dx - 0.5)));
    const int row_begin = std::max(0, static_cast<int>(std::floor((grid.origin_y - max_y) / grid.dy - 0.5)));
    const int row_end = std::min(grid.height - 1, static_cast<int>(std::ceil((grid.origin_y - min_y) / grid.dy - 0.5)));
    for (int row = row_begin; row <= row_end; ++row) {
      for (int column = column_begin; column <= column_end; ++column) bins[grid.index(column, row)].push_back(triangle);
    }
  }
  IndependentError result;
  for (int row = 0; row < grid.height; ++row) {
    for (int column = 0; column < grid.width; ++column) {
      if (!grid.is_valid(column, row)) continue;
      const double x = grid.cell_centre_x(column), y = grid.cell_centre_y(row);
      bool found = false;
      for (const std::size_t triangle : bins[grid.index(column, row)]) {
        const auto a = mesh.vertex(triangle, 0), b = mesh.vertex(triangle, 1), c = mesh.vertex(triangle, 2);
        const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
        const double weight_a = ((b.x() - x) * (c.y() - y) - (b.y() - y) * (c.x() - x)) / area;
        const double weight_b = ((c.x() - x) * (a.y() - y) - (c.y() - y) * (a.x() - x)) / area;
        const double weight_c = 1.0 - weight_a - weight_b;
        if (std::min({weight_a, weight_b, weight_c}) < -1e-9) continue;
        const double z = weight_a * a.z() + weight_b * b.z() + weight_c * c.z();
        result.max_error = std::max(result.max_error, std::abs(z - grid.elevation(column, row)));
        found = true;
      }
      found ? ++result.located : ++result.missing;
    }
  }
  return result;
}

// Sum of the triangles' areas projected on the horizontal plane, m²
// (positive for counter-clockwise seen from above).
inline double projected_area(const dem::TriangleMesh& mesh) {
  double area = 0.0;
  for (std::size_t triangle = 0; triangle < mesh.triangle_count(); ++triangle) {
    const auto a = mesh.vertex(triangle, 0), b = mesh.vertex(triangle, 1), c = mesh.vertex(triangle, 2);
    area += 0.5 * ((b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()));
  }
  return area;
}

inline bool all_normals_up(const dem::TriangleMesh& mesh) {
  for (std::size_t triangle = 0; triangle < mesh.triangle_count(); ++triangle) {
    if (!(mesh.face_normal(triangle).z() > 0.0)) return false;
  }
  return true;
}

}  // namespace talus::test
