// The real coastal DTM (tests/data/olinda_dem_utm25s.tif, 111 × 111 cells of
// 90 m, -1 to 88 m) ingested by the ingest stage, meshed at full resolution
// and at two tolerances (with and without the shoreline kept at full
// resolution), written as PLY and read back with the mesh IO.
#include "ingest/terrain_ingest.hpp"
#include "mesh/mesh_io.hpp"
#include "mesh/terrain_mesh.hpp"
#include "support/scratch_directory.hpp"
#include "synthetic_grids.hpp"

#include <catch2/catch_test_macros.hpp>

#include <iostream>
#include <set>
#include <string>

using talus::mesh::MeshOptions;
using talus::mesh::MeshResult;

namespace {

const talus::dem::HeightGrid& olinda_terrain() {
  static const talus::dem::HeightGrid terrain = [] {
    talus::ingest::IngestRequest request;
    request.terrain = std::string(TALUS_TEST_DATA_DIR) + "/olinda_dem_utm25s.tif";
    return talus::ingest::ingest_terrain(request).terrain;
  }();
  return terrain;
}

// Cells at or below 0 m with a neighbour above it (4-neighbourhood), and
// that neighbour: both sides of the shoreline.
std::vector<std::uint8_t> shoreline_mask(const talus::dem::HeightGrid& grid) {
  std::vector<std::uint8_t> mask(grid.cell_count(), 0);
  for (int row = 0; row < grid.height; ++row) {
    for (int column = 0; column < grid.width; ++column) {
      const int neighbours[2][2] = {{column + 1, row}, {column, row + 1}};
      for (const auto& [c, r] : neighbours) {
        if (!grid.contains_cell(c, r)) continue;
        if ((grid.elevation(column, row) <= 0.0) != (grid.elevation(c, r) <= 0.0)) {
          mask[grid.index(column, row)] = mask[grid.index(c, r)] = 1;
        }
      }
    }
  }
  return mask;
}

MeshResult mesh_olinda(double tolerance, std::vector<std::uint8_t> keep = {}) {
  MeshOptions options;
  options.vertical_tolerance = tolerance;
  options.keep_full_resolution = std::move(keep);
  MeshResult result = talus::mesh::mesh_height_grid(olinda_terrain(), options);
  std::cout << "Olinda " << talus::mesh::summary(result.report) << '\n';
  return result;
}

}  // namespace

TEST_CASE("the Olinda DTM meshes at full resolution and at 1 m and 5 m, each within its tolerance", "[fast]") {
  const auto& grid = olinda_terrain();
  REQUIRE(grid.width == 111);
  REQUIRE(grid.valid_cell_count() == 12321);
  const MeshResult full = mesh_olinda(0.0);
  CHECK(full.report.triangle_count == 2 * 110 * 110);
  CHECK(full.report.max_vertical_error < 1e-9);

  const MeshResult fine = mesh_olinda(1.0);
  const MeshResult coarse = mesh_olinda(5.0);
  for (const MeshResult* result : {&fine, &coarse}) {
    CHECK(result->report.tolerance_met);
    CHECK(result->report.max_vertical_error <= result->report.vertical_tolerance + 1e-9);
    CHECK(result->report.rms_vertical_error <= result->report.max_vertical_error);
    CHECK(result->report.measured_cell_count == 12321);
    CHECK(talus::test::all_normals_up(result->mesh));
    const auto independent = talus::test::independent_vertical_error(grid, result->mesh);
    CHECK(independent.missing == 0);
    CHECK(independent.max_error <= result->report.vertical_tolerance + 1e-9);
  }
  // Seen with CGAL 5.5.1: 15193 triangles at 1 m, 5814 at 5 m. The bands
  // allow another Delaunay tie-break between cocircular cell centres.
  CHECK(fine.report.triangle_count > 12000);
  CHECK(fine.report.triangle_count < 18000);
  CHECK(coarse.report.triangle_count > 4500);
  CHECK(coarse.report.triangle_count < 7000);
  CHECK(fine.report.max_vertical_error > 0.9);  // integer elevations: the budget is used
  CHECK(fine.report.triangle_count < full.report.triangle_count);
  CHECK(coarse.report.triangle_count < fine.report.triangle_count / 2);
  CHECK(coarse.report.max_vertical_error > 1.0);  // the budget is used, not wasted
}

TEST_CASE("the Olinda shoreline kept at full resolution is in the TIN's vertices", "[fast]") {
  const auto& grid = olinda_terrain();
  const std::vector<std::uint8_t> shoreline = shoreline_mask(grid);
  const MeshResult plain = mesh_olinda(5.0);
  const MeshResult kept = mesh_olinda(5.0, shoreline);
  CHECK(kept.report.triangle_count > plain.report.triangle_count);
  CHECK(kept.report.max_vertical_error <= 5.0 + 1e-9);
  std::int64_t shoreline_cells = 0, shoreline_vertices = 0;
  std::set<std::pair<double, double>> positions;
  for (const auto& vertex : kept.mesh.vertices) positions.insert({vertex.x(), vertex.y()});
  for (int row = 0; row < grid.height; ++row) {
    for (int column = 0; column < grid.width; ++column) {
      if (shoreline[grid.index(column, row)] == 0) continue;
      ++shoreline_cells;
      shoreline_vertices += positions.count({grid.cell_centre_x(column), grid.cell_centre_y(row)});
    }
  }
  CHECK(shoreline_cells > 20);
  CHECK(shoreline_vertices == shoreline_cells);
}

TEST_CASE("an Olinda TIN written as PLY reads back with the same triangles", "[fast]") {
  const talus::test::ScratchDirectory directory("terrain-mesh");
  const MeshResult tin = mesh_olinda(2.0);
  const std::string path = directory.file("olinda_tin.ply");
  talus::mesh::write_ply(tin.mesh, path);
  const talus::dem::TriangleMesh read_back = talus::mesh::read_triangle_mesh(path);
  REQUIRE(read_back.triangle_count() == tin.mesh.triangle_count());
  REQUIRE(read_back.vertices.size() == tin.mesh.vertices.size());
  for (std::size_t triangle = 0; triangle < tin.mesh.triangle_count(); ++triangle) {
    for (int corner = 0; corner < 3; ++corner) REQUIRE(read_back.vertex(triangle, corner) == tin.mesh.vertex(triangle, corner));
  }
  CHECK(talus::test::all_normals_up(read_back));
}
