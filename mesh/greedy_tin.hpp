// Internal to talus_mesh: the error-bounded TIN by greedy insertion (Garland
// and Heckbert 1995), declared without CGAL so that terrain_mesh.cpp can call
// it; the CGAL triangulation lives only in greedy_tin.cpp.
#pragma once

#include "mesh/grid_triangles.hpp"

#include <cstdint>
#include <vector>

namespace talus::mesh::detail {

struct GreedyTinSettings {
  double tolerance = 1.0;                      // m, > 0
  const std::vector<std::uint8_t>* keep_cells = nullptr;  // per cell, 1 = must be a vertex; may be null
  std::int64_t max_triangle_count = 0;         // stop inserting at this many triangles
};

struct GreedyTin {
  std::vector<CellTriangle> triangles;  // domain triangles, counter-clockwise seen from above
  std::int64_t inserted_point_count = 0;  // greedy insertions (after the boundary and kept cells)
  bool tolerance_met = true;            // false when stopped by max_triangle_count
};

// Triangulates the domain: its boundary (axis-aligned runs between cell
// centres, as constraints), the kept cells, then the worst cell centre again
// and again until every domain cell centre lies within the tolerance.
GreedyTin greedy_tin(const dem::HeightGrid& grid, const RasterDomain& domain, const GreedyTinSettings& settings);

}  // namespace talus::mesh::detail
