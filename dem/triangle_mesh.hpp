// A triangle mesh as the engine sees it: shared vertices, triangles as index
// triples, and the adjacency the contact search needs to give a ball one
// contact per touching patch (not one per triangle) at shared edges and
// vertices. File formats live in mesh/ (CGAL IO); this type has no IO.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace talus::dem {

using Vector3 = Eigen::Vector3d;

struct TriangleMesh {
  std::vector<Vector3> vertices;                 // m
  std::vector<std::array<std::int32_t, 3>> triangles;  // indices into vertices, counter-clockwise seen from the front side

  std::size_t triangle_count() const { return triangles.size(); }
  Vector3 vertex(std::size_t triangle, int corner) const {
    return vertices[static_cast<std::size_t>(triangles[triangle][static_cast<std::size_t>(corner)])];
  }
  // Unit normal of a triangle, by the right-hand rule on its corner order.
  Vector3 face_normal(std::size_t triangle) const;
  // Twice the area; zero for a degenerate triangle.
  double doubled_area(std::size_t triangle) const;
};

}  // namespace talus::dem
