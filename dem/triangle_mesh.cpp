// Geometry of single triangles of a TriangleMesh: the unit normal and twice
// the area. Kept out of the header so dem/triangle_mesh.hpp stays light; uses
// Eigen only (no CGAL), because the run-out engine calls these in its contact
// search and must not depend on the mesh stage.
#include "dem/triangle_mesh.hpp"

#include <Eigen/Geometry>

namespace talus::dem {

namespace {

// Cross product of the two edges leaving corner 0; its length is twice the
// area (m^2) and its direction the front-side normal by the right-hand rule.
Vector3 edge_cross_product(const TriangleMesh& mesh, std::size_t triangle) {
  const Vector3 corner0 = mesh.vertex(triangle, 0);
  const Vector3 corner1 = mesh.vertex(triangle, 1);
  const Vector3 corner2 = mesh.vertex(triangle, 2);
  return (corner1 - corner0).cross(corner2 - corner0);
}

}  // namespace

Vector3 TriangleMesh::face_normal(std::size_t triangle) const {
  // Eigen's normalized() returns the input unchanged (zero) for a zero vector,
  // so a degenerate triangle yields (0, 0, 0) rather than NaN; the mesh reader
  // refuses degenerate triangles, so the engine never sees one.
  return edge_cross_product(*this, triangle).normalized();
}

double TriangleMesh::doubled_area(std::size_t triangle) const {
  return edge_cross_product(*this, triangle).norm();
}

}  // namespace talus::dem
