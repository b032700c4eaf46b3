// Turns a HeightGrid into an engine wall mesh (full resolution or greedy TIN)
// and measures how far it lies from every valid cell centre; also the cap
// wall over the release area. The TIN itself is built in greedy_tin.cpp (the
// only CGAL user of this path); here are the domain, the full-resolution
// triangles, the error measurement and the assembly of dem::TriangleMesh.
#include "mesh/terrain_mesh.hpp"

#include "mesh/greedy_tin.hpp"
#include "mesh/grid_triangles.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

namespace talus::mesh {
namespace detail {

RasterDomain raster_domain(const dem::HeightGrid& grid) {
  RasterDomain domain;
  domain.quad_columns = std::max(grid.width - 1, 0);
  domain.quad_rows = std::max(grid.height - 1, 0);
  domain.quads.assign(static_cast<std::size_t>(domain.quad_columns) * static_cast<std::size_t>(domain.quad_rows), 0);
  domain.cells.assign(grid.cell_count(), 0);
  for (int row = 0; row < domain.quad_rows; ++row) {
    for (int column = 0; column < domain.quad_columns; ++column) {
      if (!grid.is_valid(column, row) || !grid.is_valid(column + 1, row) || !grid.is_valid(column, row + 1) ||
          !grid.is_valid(column + 1, row + 1)) {
        continue;
      }
      domain.quads[static_cast<std::size_t>(row) * static_cast<std::size_t>(domain.quad_columns) +
                   static_cast<std::size_t>(column)] = 1;
      ++domain.domain_quad_count;
      for (const auto& [c, r] : {std::pair{column, row}, {column + 1, row}, {column, row + 1}, {column + 1, row + 1}}) {
        domain.cells[grid.index(c, r)] = 1;
      }
    }
  }
  for (const std::uint8_t in_domain : domain.cells) domain.domain_cell_count += in_domain;
  return domain;
}

std::vector<CellTriangle> full_resolution_triangles(const dem::HeightGrid& grid, const RasterDomain& domain) {
  std::vector<CellTriangle> triangles;
  triangles.reserve(static_cast<std::size_t>(2 * domain.domain_quad_count));
  for (int row = 0; row < domain.quad_rows; ++row) {
    for (int column = 0; column < domain.quad_columns; ++column) {
      if (!domain.quad(column, row)) continue;
      const auto north_west = static_cast<std::int32_t>(grid.index(column, row));
      const auto north_east = static_cast<std::int32_t>(grid.index(column + 1, row));
      const auto south_west = static_cast<std::int32_t>(grid.index(column, row + 1));
      const auto south_east = static_cast<std::int32_t>(grid.index(column + 1, row + 1));
      // Counter-clockwise seen from above: row index grows southwards.
      triangles.push_back({south_west, south_east, north_east});
      triangles.push_back({south_west, north_east, north_west});
    }
  }
  return triangles;
}

}  // namespace detail

namespace {

using detail::CellTriangle;

struct VerticalError {
  std::int64_t measured_cell_count = 0;
  double max_error = 0.0;  // m
  double rms_error = 0.0;  // m
};

// Every valid cell centre inside or on a triangle is measured once (the first
// triangle that reaches it; along shared edges the mesh is continuous).
VerticalError measure_vertical_error(const dem::HeightGrid& grid, const std::vector<CellTriangle>& triangles) {
  std::vector<std::uint8_t> measured(grid.cell_count(), 0);
  VerticalError result;
  double sum_of_squares = 0.0;  // m²
  for (const CellTriangle& triangle : triangles) {
    detail::scan_triangle(grid, triangle, [&](std::int32_t cell, double interpolated) {
      const auto index = static_cast<std::size_t>(cell);
      if (measured[index] != 0 || std::isnan(grid.elevations[index])) return;
      measured[index] = 1;
      const double error = std::abs(grid.elevations[index] - interpolated);
      result.max_error = std::max(result.max_error, error);
      sum_of_squares += error * error;
      ++result.measured_cell_count;
    });
  }
  if (result.measured_cell_count > 0) {
    result.rms_error = std::sqrt(sum_of_squares / static_cast<double>(result.measured_cell_count));
  }
  return result;
}

// World-coordinate mesh with one vertex per used cell centre, numbered in
// cell order.
dem::TriangleMesh assemble_mesh(const dem::HeightGrid& grid, const std::vector<CellTriangle>& triangles) {
  std::vector<std::int32_t> vertex_of_cell(grid.cell_count(), -1);
  for (const CellTriangle& triangle : triangles) {
    for (const std::int32_t cell : triangle) vertex_of_cell[static_cast<std::size_t>(cell)] = 0;
  }
  dem::TriangleMesh mesh;
  for (std::size_t cell = 0; cell < grid.cell_count(); ++cell) {
    if (vertex_of_cell[cell] < 0) continue;
    vertex_of_cell[cell] = static_cast<std::int32_t>(mesh.vertices.size());
    const int column = static_cast<int>(cell % static_cast<std::size_t>(grid.width));
    const int row = static_cast<int>(cell / static_cast<std::size_t>(grid.width));
    mesh.vertices.push_back(grid.cell_point(column, row));
  }
  mesh.triangles.reserve(triangles.size());
  for (const CellTriangle& triangle : triangles) {
    mesh.triangles.push_back({vertex_of_cell[static_cast<std::size_t>(triangle[0])],
                              vertex_of_cell[static_cast<std::size_t>(triangle[1])],
                              vertex_of_cell[static_cast<std::size_t>(triangle[2])]});
  }
  return mesh;
}

void check_grid(const dem::HeightGrid& grid, const char* what) {
  if (grid.width < 0 || grid.height < 0 || grid.elevations.size() != grid.cell_count()) {
    throw TerrainMeshError(fmt::format("{}: the grid has {} elevations for {} x {} cells", what,
                                       grid.elevations.size(), grid.width, grid.height));
  }
  if (grid.cell_count() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    throw TerrainMeshError(fmt::format("{}: {} x {} cells is more than a mesh can index", what, grid.width,
                                       grid.height));
  }
}

void check_options(const dem::HeightGrid& grid, const MeshOptions& options) {
  if (!(options.vertical_tolerance >= 0.0) || !std::isfinite(options.vertical_tolerance)) {
    throw TerrainMeshError(fmt::format("mesh: the vertical tolerance must be finite and >= 0 m, not {}",
                                       options.vertical_tolerance));
  }
  if (!options.keep_full_resolution.empty() && options.keep_full_resolution.size() != grid.cell_count()) {
    throw TerrainMeshError(fmt::format("mesh: the full-resolution mask has {} entries for {} cells",
                                       options.keep_full_resolution.size(), grid.cell_count()));
  }
  if (options.max_triangle_count < 2) throw TerrainMeshError("mesh: max_triangle_count must be >= 2");
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

MeshResult mesh_height_grid(const dem::HeightGrid& grid, const MeshOptions& options) {
  check_grid(grid, "mesh");
  check_options(grid, options);
  const auto start = std::chrono::steady_clock::now();
  const detail::RasterDomain domain = detail::raster_domain(grid);
  if (domain.domain_quad_count == 0) {
    throw TerrainMeshError(fmt::format("mesh: the {} x {} grid has no quad of four valid neighbouring cells",
                                       grid.width, grid.height));
  }
  MeshReport report;
  report.vertical_tolerance = options.vertical_tolerance;
  std::vector<CellTriangle> triangles;
  if (options.vertical_tolerance == 0.0) {
    if (2 * domain.domain_quad_count > options.max_triangle_count) {
      throw TerrainMeshError(fmt::format("mesh: full resolution needs {} triangles, more than the limit of {}",
                                         2 * domain.domain_quad_count, options.max_triangle_count));
    }
    triangles = detail::full_resolution_triangles(grid, domain);
  } else {
    detail::GreedyTinSettings settings;
    settings.tolerance = options.vertical_tolerance;
    settings.keep_cells = options.keep_full_resolution.empty() ? nullptr : &options.keep_full_resolution;
    settings.max_triangle_count = options.max_triangle_count;
    detail::GreedyTin tin = detail::greedy_tin(grid, domain, settings);
    triangles = std::move(tin.triangles);
    report.tolerance_met = tin.tolerance_met;
  }
  MeshResult result;
  result.mesh = assemble_mesh(grid, triangles);
  report.meshing_seconds = seconds_since(start);

  const auto measure_start = std::chrono::steady_clock::now();
  const VerticalError error = measure_vertical_error(grid, triangles);
  report.measuring_seconds = seconds_since(measure_start);
  report.triangle_count = static_cast<std::int64_t>(result.mesh.triangles.size());
  report.vertex_count = static_cast<std::int64_t>(result.mesh.vertices.size());
  report.grid_cell_count = static_cast<std::int64_t>(grid.cell_count());
  report.measured_cell_count = error.measured_cell_count;
  report.uncovered_valid_cell_count = static_cast<std::int64_t>(grid.valid_cell_count()) - error.measured_cell_count;
  report.max_vertical_error = error.max_error;
  report.rms_vertical_error = error.rms_error;
  result.report = report;
  return result;
}

dem::TriangleMesh cap_mesh(const dem::HeightGrid& terrain, const std::vector<std::uint8_t>& release_mask) {
  check_grid(terrain, "cap");
  if (release_mask.size() != terrain.cell_count()) {
    throw TerrainMeshError(fmt::format("cap: the release mask has {} entries for {} cells", release_mask.size(),
                                       terrain.cell_count()));
  }
  detail::RasterDomain domain = detail::raster_domain(terrain);
  for (int row = 0; row < domain.quad_rows; ++row) {
    for (int column = 0; column < domain.quad_columns; ++column) {
      const bool touches_release = release_mask[terrain.index(column, row)] || release_mask[terrain.index(column + 1, row)] ||
                                   release_mask[terrain.index(column, row + 1)] ||
                                   release_mask[terrain.index(column + 1, row + 1)];
      if (!touches_release) {
        domain.quads[static_cast<std::size_t>(row) * static_cast<std::size_t>(domain.quad_columns) +
                     static_cast<std::size_t>(column)] = 0;
      }
    }
  }
  const std::vector<CellTriangle> triangles = detail::full_resolution_triangles(terrain, domain);
  if (triangles.empty()) throw TerrainMeshError("cap: the release mask touches no quad of four valid cells");
  return assemble_mesh(terrain, triangles);
}

std::string summary(const MeshReport& report) {
  const std::string kind = report.vertical_tolerance == 0.0
                               ? std::string("full resolution")
                               : fmt::format("TIN tol {:g} m", report.vertical_tolerance);
  return fmt::format("{}: {} triangles, {} vertices, max error {:.4g} m, RMS {:.4g} m over {} cells ({} uncovered){}, "
                     "{:.3f} s (+{:.3f} s measuring)",
                     kind, report.triangle_count, report.vertex_count, report.max_vertical_error,
                     report.rms_vertical_error, report.measured_cell_count, report.uncovered_valid_cell_count,
                     report.tolerance_met ? "" : ", STOPPED at the triangle limit", report.meshing_seconds,
                     report.measuring_seconds);
}

}  // namespace talus::mesh
