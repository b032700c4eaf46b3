// Terrain and detachment rasters as triangle wall meshes for the engine:
// either at full raster resolution (two triangles per quad of cell centres) or
// as an error-bounded TIN, few triangles such that every valid cell centre
// lies within a vertical tolerance of the mesh (greedy insertion into a CGAL
// constrained Delaunay triangulation, in mesh/greedy_tin.cpp). Also the cap:
// the terrain surface over the release area as a separate, temporary wall.
// Every mesh comes with a report (triangle count, maximum and RMS vertical
// error measured at every valid cell centre, time). CGAL stays in the .cpp
// files; this header needs only dem types and the standard library.
#pragma once

#include "dem/height_grid.hpp"
#include "dem/triangle_mesh.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus::mesh {

// A grid that cannot be meshed (fewer than one quad of four valid cells,
// a mask of the wrong size, too many triangles at full resolution) or invalid
// options. The message says which.
class TerrainMeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MeshOptions {
  // m. 0: full resolution, two triangles per quad of neighbouring cell
  // centres (quads with a nodata corner are left out). > 0: greedy TIN with
  // every valid cell centre within this distance (vertically) of the mesh.
  double vertical_tolerance = 0.0;
  // Optional, empty or one entry per cell (grid order): cells with a nonzero
  // entry (release area, shoreline, ...) become TIN vertices, so the mesh
  // keeps full resolution there. Ignored at full resolution.
  std::vector<std::uint8_t> keep_full_resolution;
  // Safeguard: the TIN stops refining before it exceeds this many triangles
  // (the report then says tolerance_met = false); full resolution above it
  // throws TerrainMeshError.
  std::int64_t max_triangle_count = 50'000'000;
};

struct MeshReport {
  double vertical_tolerance = 0.0;      // m, as requested (0 = full resolution)
  std::int64_t triangle_count = 0;
  std::int64_t vertex_count = 0;
  std::int64_t grid_cell_count = 0;     // width × height
  std::int64_t measured_cell_count = 0; // valid cell centres covered by the mesh (where errors are measured)
  std::int64_t uncovered_valid_cell_count = 0;  // valid cells outside every four-valid-cell quad
  double max_vertical_error = 0.0;      // m, max |z_cell − z_mesh| over the measured cells
  double rms_vertical_error = 0.0;      // m, root mean square of the same
  bool tolerance_met = true;            // false: stopped by max_triangle_count
  double meshing_seconds = 0.0;         // s, triangulation and mesh assembly
  double measuring_seconds = 0.0;       // s, the error measurement
};

struct MeshResult {
  dem::TriangleMesh mesh;  // m, world coordinates; triangles counter-clockwise seen from above (normals up)
  MeshReport report;
};

// Meshes the valid part of `grid`. Vertices are cell centres (x, y of the
// centre, z = the cell's elevation). Errors are measured by locating every
// valid cell centre in the mesh (exact integer test in grid index space) and
// interpolating linearly in its triangle. Throws TerrainMeshError.
MeshResult mesh_height_grid(const dem::HeightGrid& grid, const MeshOptions& options);

// The cap wall: the terrain surface over the release area at full
// resolution, as a mesh of its own (removed at release time). A quad of four
// valid neighbouring cell centres belongs to it when at least one of its
// corners is a release cell, so the cap reaches the centres of the first
// cells outside the release area, where the detachment meets the terrain.
// `release_mask` has one entry per cell (nonzero = release). Normals up.
// Throws TerrainMeshError when the mask has the wrong size or selects no quad.
dem::TriangleMesh cap_mesh(const dem::HeightGrid& terrain, const std::vector<std::uint8_t>& release_mask);

// One line, e.g. "TIN tol 1 m: 1234 triangles, 640 vertices, max error
// 0.998 m, RMS 0.31 m over 12321 cells (0 uncovered), 0.012 s".
std::string summary(const MeshReport& report);

}  // namespace talus::mesh
