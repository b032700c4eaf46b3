// Terrain meshing on synthetic rasters: full resolution, the error-bounded
// TIN (fewer triangles as the tolerance grows, every cell centre within the
// tolerance, checked independently), nodata, kept full-resolution cells, the
// triangle limit, the cap wall and invalid input.
#include "mesh/terrain_mesh.hpp"
#include "synthetic_grids.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/generators/catch_generators_range.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>

#include <cmath>
#include <limits>
#include <set>
#include <utility>

using talus::mesh::MeshOptions;
using talus::mesh::MeshResult;
using talus::mesh::mesh_height_grid;
using talus::test::synthetic_grid;

namespace {

constexpr double nodata = std::numeric_limits<double>::quiet_NaN();
constexpr int grid_width = 101, grid_height = 81;
constexpr double cell_size = 2.0;  // m

MeshResult mesh_at(const talus::dem::HeightGrid& grid, double tolerance) {
  MeshOptions options;
  options.vertical_tolerance = tolerance;
  return mesh_height_grid(grid, options);
}

std::set<std::pair<double, double>> vertex_positions(const talus::dem::TriangleMesh& mesh) {
  std::set<std::pair<double, double>> positions;
  for (const auto& vertex : mesh.vertices) positions.insert({vertex.x(), vertex.y()});
  return positions;
}

}  // namespace

TEST_CASE("a plane becomes two exact triangles at any tolerance", "[fast]") {
  const auto grid = synthetic_grid(grid_width, grid_height, cell_size,
                                   [](double east, double south) { return 12.0 + 0.3 * east - 0.2 * south; });
  for (const double tolerance : {1e-6, 0.01, 1.0, 5.0}) {
    const MeshResult result = mesh_at(grid, tolerance);
    INFO(talus::mesh::summary(result.report));
    CHECK(result.report.triangle_count == 2);
    CHECK(result.report.vertex_count == 4);
    CHECK(result.report.max_vertical_error < 1e-9);
    CHECK(result.report.measured_cell_count == grid_width * grid_height);
    CHECK(talus::test::all_normals_up(result.mesh));
    CHECK_THAT(talus::test::projected_area(result.mesh),
               Catch::Matchers::WithinRel((grid_width - 1) * (grid_height - 1) * cell_size * cell_size, 1e-12));
  }
}

TEST_CASE("full resolution is two triangles per quad with zero error and normals up", "[fast]") {
  const auto named = GENERATE(from_range(talus::test::test_surfaces()));
  const auto grid = synthetic_grid(grid_width, grid_height, cell_size, named.surface);
  const MeshResult result = mesh_at(grid, 0.0);
  INFO(named.name << ": " << talus::mesh::summary(result.report));
  CHECK(result.report.triangle_count == 2 * (grid_width - 1) * (grid_height - 1));
  CHECK(result.report.vertex_count == grid_width * grid_height);
  CHECK(result.report.max_vertical_error < 1e-9);
  CHECK(result.report.rms_vertical_error < 1e-9);
  CHECK(talus::test::all_normals_up(result.mesh));
  CHECK(talus::test::independent_vertical_error(grid, result.mesh).missing == 0);
}

TEST_CASE("TIN triangle count falls as the tolerance grows and every cell centre stays within it", "[fast]") {
  const auto named = GENERATE(from_range(talus::test::test_surfaces()));
  const auto grid = synthetic_grid(grid_width, grid_height, cell_size, named.surface);
  const double extent_area = (grid_width - 1) * (grid_height - 1) * cell_size * cell_size;  // m²
  std::int64_t previous_count = std::numeric_limits<std::int64_t>::max();
  std::int64_t first_count = 0, last_count = 0;
  for (const double tolerance : {0.01, 0.1, 1.0, 5.0}) {
    const MeshResult result = mesh_at(grid, tolerance);
    INFO(named.name << ": " << talus::mesh::summary(result.report));
    CHECK(result.report.tolerance_met);
    CHECK(result.report.max_vertical_error <= tolerance + 1e-9);
    CHECK(result.report.measured_cell_count == grid_width * grid_height);
    CHECK(result.report.triangle_count <= previous_count);
    CHECK(talus::test::all_normals_up(result.mesh));
    CHECK_THAT(talus::test::projected_area(result.mesh), Catch::Matchers::WithinRel(extent_area, 1e-9));
    const auto independent = talus::test::independent_vertical_error(grid, result.mesh);
    CHECK(independent.missing == 0);
    CHECK(independent.max_error <= tolerance + 1e-9);
    previous_count = result.report.triangle_count;
    (first_count == 0 ? first_count : last_count) = result.report.triangle_count;
  }
  CHECK(last_count < first_count);
  CHECK(first_count < 2 * (grid_width - 1) * (grid_height - 1));
}

TEST_CASE("nodata cells are left out: no triangle covers them, the TIN covers exactly the valid quads", "[fast]") {
  auto grid = synthetic_grid(grid_width, grid_height, cell_size, talus::test::test_surfaces()[0].surface);
  for (int row = 30; row < 45; ++row) {
    for (int column = 20; column < 32; ++column) grid.elevation(column, row) = nodata;  // a hole
  }
  for (int row = 0; row < 20; ++row) {
    for (int column = grid_width - 25 + row; column < grid_width; ++column) grid.elevation(column, row) = nodata;
  }
  // An isolated valid cell: every quad around it has a nodata corner.
  grid.elevation(60, 70) = 1.0;
  for (const auto& [c, r] : {std::pair{59, 69}, {60, 69}, {61, 69}, {59, 70}, {61, 70}, {59, 71}, {60, 71}, {61, 71}}) {
    grid.elevation(c, r) = nodata;
  }
  std::int64_t valid_quads = 0;
  for (int row = 0; row + 1 < grid_height; ++row) {
    for (int column = 0; column + 1 < grid_width; ++column) {
      valid_quads += grid.is_valid(column, row) && grid.is_valid(column + 1, row) && grid.is_valid(column, row + 1) &&
                     grid.is_valid(column + 1, row + 1);
    }
  }
  const MeshResult full = mesh_at(grid, 0.0);
  CHECK(full.report.triangle_count == 2 * valid_quads);
  CHECK(full.report.uncovered_valid_cell_count == 1);
  for (const double tolerance : {0.05, 1.0}) {
    const MeshResult tin = mesh_at(grid, tolerance);
    INFO(talus::mesh::summary(tin.report));
    CHECK(tin.report.uncovered_valid_cell_count == 1);
    CHECK(tin.report.measured_cell_count == static_cast<std::int64_t>(grid.valid_cell_count()) - 1);
    CHECK(tin.report.max_vertical_error <= tolerance + 1e-9);
    CHECK(tin.report.triangle_count < full.report.triangle_count);
    CHECK(talus::test::all_normals_up(tin.mesh));
    CHECK_THAT(talus::test::projected_area(tin.mesh),
               Catch::Matchers::WithinRel(valid_quads * cell_size * cell_size, 1e-9));
    const auto independent = talus::test::independent_vertical_error(grid, tin.mesh);
    CHECK(independent.max_error <= tolerance + 1e-9);
    CHECK(independent.missing == 1);
  }
}

TEST_CASE("cells marked for full resolution become TIN vertices", "[fast]") {
  const auto grid = synthetic_grid(grid_width, grid_height, cell_size, talus::test::test_surfaces()[1].surface);
  MeshOptions options;
  options.vertical_tolerance = 5.0;
  options.keep_full_resolution.assign(grid.cell_count(), 0);
  for (int row = 10; row < 25; ++row) {
    for (int column = 40; column < 60; ++column) options.keep_full_resolution[grid.index(column, row)] = 1;
  }
  const MeshResult coarse = mesh_at(grid, 5.0);
  const MeshResult kept = mesh_height_grid(grid, options);
  INFO(talus::mesh::summary(kept.report));
  CHECK(kept.report.triangle_count > coarse.report.triangle_count);
  CHECK(kept.report.max_vertical_error <= 5.0 + 1e-9);
  const auto positions = vertex_positions(kept.mesh);
  for (int row = 10; row < 25; ++row) {
    for (int column = 40; column < 60; ++column) {
      CHECK(positions.count({grid.cell_centre_x(column), grid.cell_centre_y(row)}) == 1);
    }
  }
}

TEST_CASE("the triangle limit stops refinement and says so", "[fast]") {
  const auto grid = synthetic_grid(grid_width, grid_height, cell_size, talus::test::test_surfaces()[0].surface);
  MeshOptions options;
  options.vertical_tolerance = 0.001;
  options.max_triangle_count = 60;
  const MeshResult result = mesh_height_grid(grid, options);
  CHECK_FALSE(result.report.tolerance_met);
  CHECK(result.report.triangle_count <= 60);
  CHECK(result.report.max_vertical_error > 0.001);
  options.vertical_tolerance = 0.0;
  CHECK_THROWS_AS(mesh_height_grid(grid, options), talus::mesh::TerrainMeshError);
}

TEST_CASE("the cap covers the release cells up to the neighbouring cell centres, on the terrain", "[fast]") {
  const auto grid = synthetic_grid(grid_width, grid_height, cell_size, talus::test::test_surfaces()[2].surface);
  std::vector<std::uint8_t> release(grid.cell_count(), 0);
  for (int row = 20; row < 30; ++row) {
    for (int column = 10; column < 25; ++column) release[grid.index(column, row)] = 1;  // 15 × 10 cells
  }
  const talus::dem::TriangleMesh cap = talus::mesh::cap_mesh(grid, release);
  CHECK(cap.triangle_count() == 2 * 16 * 11);  // quads from the cell before to the cell after
  CHECK(cap.vertices.size() == 17 * 12);
  CHECK(talus::test::all_normals_up(cap));
  for (const auto& vertex : cap.vertices) {
    const int column = static_cast<int>(std::lround((vertex.x() - grid.origin_x) / cell_size - 0.5));
    const int row = static_cast<int>(std::lround((grid.origin_y - vertex.y()) / cell_size - 0.5));
    CHECK(column >= 9);
    CHECK(column <= 25);
    CHECK(row >= 19);
    CHECK(row <= 30);
    CHECK(vertex.z() == grid.elevation(column, row));
  }
  CHECK_THROWS_AS(talus::mesh::cap_mesh(grid, std::vector<std::uint8_t>(grid.cell_count(), 0)),
                  talus::mesh::TerrainMeshError);
  CHECK_THROWS_AS(talus::mesh::cap_mesh(grid, std::vector<std::uint8_t>(3, 1)), talus::mesh::TerrainMeshError);
}

TEST_CASE("invalid grids and options are refused", "[fast]") {
  const auto grid = synthetic_grid(5, 4, cell_size, [](double, double) { return 1.0; });
  MeshOptions options;
  options.vertical_tolerance = -1.0;
  CHECK_THROWS_AS(mesh_height_grid(grid, options), talus::mesh::TerrainMeshError);
  options.vertical_tolerance = 1.0;
  options.keep_full_resolution.assign(7, 1);
  CHECK_THROWS_AS(mesh_height_grid(grid, options), talus::mesh::TerrainMeshError);
  auto empty = grid;
  empty.elevations.assign(empty.cell_count(), nodata);
  CHECK_THROWS_AS(mesh_at(empty, 1.0), talus::mesh::TerrainMeshError);
  const auto single_row = synthetic_grid(5, 1, cell_size, [](double, double) { return 1.0; });
  CHECK_THROWS_AS(mesh_at(single_row, 0.0), talus::mesh::TerrainMeshError);
}

TEST_CASE("a 1000 x 1000 raster meshes within its tolerance in seconds", "[slow]") {
  const auto grid = synthetic_grid(1000, 1000, 5.0, [](double east, double south) {
    return 80.0 * std::sin(east / 700.0) * std::cos(south / 900.0) + 20.0 * std::sin(east / 170.0 + south / 230.0);
  });
  const MeshResult result = mesh_at(grid, 0.1);
  INFO(talus::mesh::summary(result.report));
  CHECK(result.report.tolerance_met);
  CHECK(result.report.max_vertical_error <= 0.1 + 1e-9);
  CHECK(result.report.measured_cell_count == 1000 * 1000);
  CHECK(result.report.triangle_count < 2 * 999 * 999 / 4);
  CHECK(result.report.meshing_seconds < 60.0);  // about 1 s on one core of a shared AMD EPYC
  CHECK(talus::test::all_normals_up(result.mesh));
}
