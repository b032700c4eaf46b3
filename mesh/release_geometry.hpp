// Internal to talus_mesh (used by release_packing.cpp and its tests): the two
// surfaces that bound the release volume, interpolated exactly as the
// full-resolution wall meshes triangulate them (two triangles per quad of
// cell centres, split south-west to north-east), so "inside" during placement
// means the same as "clear of the walls" during settling; the distance from a
// ball centre to such a surface; and a hash grid of balls for the linear-cost
// overlap test; the side walls that hold an overfilled heap. No CGAL here.
#pragma once

#include "dem/height_grid.hpp"
#include "dem/particles.hpp"
#include "dem/triangle_mesh.hpp"

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace talus::mesh::detail {

// Elevation (m) of the triangulated surface through the cell centres at
// (x, y) (m); NaN outside the grid's quads or on a quad with a nodata corner.
double surface_height(const dem::HeightGrid& grid, double x, double y);

// Smallest distance (m) from `centre` to the triangles of the quads within
// `reach` (m) horizontally. -infinity when that square reaches a quad that is
// outside the grid or has a nodata corner (no wall there: the ball is not
// confined); +infinity when it reaches no quad at all.
double distance_to_surface(const dem::HeightGrid& grid, const dem::Vector3& centre, double reach);

// The cell whose square contains (x, y), or -1 outside the grid.
std::int64_t cell_at(const dem::GridGeometry& geometry, double x, double y);

// Balls binned into cubes of side 2 r_max: a ball can only overlap balls in
// its own and the 26 neighbouring cubes.
class BallHash {
 public:
  explicit BallHash(double maximum_radius) : cube_(2.0 * maximum_radius) {}
  void insert(std::int32_t ball, const dem::Vector3& centre);
  // Calls visit(ball) for every ball binned in the 27 cubes around `centre`.
  template <class Visit>
  void for_each_near(const dem::Vector3& centre, Visit&& visit) const {
    const auto [ix, iy, iz] = cube_of(centre);
    for (std::int64_t a = -1; a <= 1; ++a)
      for (std::int64_t b = -1; b <= 1; ++b)
        for (std::int64_t c = -1; c <= 1; ++c) {
          const auto found = cubes_.find(key(ix + a, iy + b, iz + c));
          if (found == cubes_.end()) continue;
          for (const std::int32_t ball : found->second) visit(ball);
        }
  }

 private:
  struct Cube {
    std::int64_t x, y, z;
  };
  Cube cube_of(const dem::Vector3& centre) const;
  static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z);

  double cube_;  // m
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> cubes_;
};

// Vertical walls standing on the boundary of a surface mesh (the edges that
// belong to one triangle only), `height` (m) tall: they keep balls heaped above
// the surface from spilling over its rim. Two triangles per boundary edge.
dem::TriangleMesh extruded_boundary(const dem::TriangleMesh& surface, double height);

// Largest overlap / min(r_i, r_j) over all pairs of balls (0 when none touch).
double max_relative_ball_overlap(const std::vector<dem::BallDefinition>& balls);

}  // namespace talus::mesh::detail
