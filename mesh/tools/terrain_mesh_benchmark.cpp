// Meshing benchmark: an N × N synthetic raster (smooth hills, ridges and a
// tilt, 5 m cells) meshed at several vertical tolerances; prints one
// Markdown table row per tolerance (time, triangle count, maximum and RMS
// error), as recorded in bench/RESULTS.md under "Meshing".
// Usage: talus_mesh_benchmark [N=2000] [tolerance m ...]
#include "mesh/terrain_mesh.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

talus::dem::HeightGrid synthetic_terrain(int size) {
  talus::dem::GridGeometry geometry;
  geometry.origin_x = 288776.25;  // m
  geometry.origin_y = 9120760.75;  // m
  geometry.dx = geometry.dy = 10000.0 / size;  // m: always a 10 km square
  geometry.width = geometry.height = size;
  talus::dem::HeightGrid grid = talus::dem::HeightGrid::filled(geometry, 0.0);
  for (int row = 0; row < size; ++row) {
    for (int column = 0; column < size; ++column) {
      const double x = (column + 0.5) * geometry.dx, y = (row + 0.5) * geometry.dy;  // m
      const double hill = 300.0 * std::exp(-(std::pow(x - 4000.0, 2) + std::pow(y - 6000.0, 2)) / (2 * 1500.0 * 1500.0));
      const double waves = 80.0 * std::sin(x / 700.0) * std::cos(y / 900.0) + 20.0 * std::sin(x / 170.0 + y / 230.0);
      const double ridge = -0.05 * std::abs(x - 0.6 * y - 2000.0);  // a crease oblique to the grid
      grid.elevation(column, row) = hill + waves + ridge + 0.01 * x;
    }
  }
  return grid;
}

}  // namespace

int main(int argument_count, char** arguments) {
  const int size = argument_count > 1 ? std::atoi(arguments[1]) : 2000;
  std::vector<double> tolerances;
  for (int index = 2; index < argument_count; ++index) tolerances.push_back(std::atof(arguments[index]));
  if (tolerances.empty()) tolerances = {0.05, 0.1, 0.5, 1.0, 5.0};
  const talus::dem::HeightGrid grid = synthetic_terrain(size);
  std::printf("| raster | tolerance (m) | triangles | vertices | max error (m) | RMS error (m) | meshing (s) | measuring (s) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const double tolerance : tolerances) {
    talus::mesh::MeshOptions options;
    options.vertical_tolerance = tolerance;
    const talus::mesh::MeshResult result = talus::mesh::mesh_height_grid(grid, options);
    const auto& report = result.report;
    std::printf("| %d × %d | %g | %lld | %lld | %.4f | %.4f | %.2f | %.2f |%s\n", size, size, tolerance,
                static_cast<long long>(report.triangle_count), static_cast<long long>(report.vertex_count),
                report.max_vertical_error, report.rms_vertical_error, report.meshing_seconds,
                report.measuring_seconds, report.tolerance_met ? "" : " (triangle limit)");
    std::fflush(stdout);
  }
  return 0;
}
