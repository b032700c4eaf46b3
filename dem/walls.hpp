// Walls: the rigid bedrock of the Ball Wall model. A wall is a half-space
// plane or a triangle mesh (terrain, detachment surface, STL files). Meshes
// carry the adjacency (edges, their triangles, vertex neighbours) that lets a
// ball touching a shared edge or vertex get one contact, and a static spatial
// index of the triangles built once.
#pragma once

#include "dem/triangle_index.hpp"
#include "dem/triangle_mesh.hpp"

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace talus::dem {

// Half-space: balls are kept on the side the unit normal points to.
struct PlaneWall {
  Vector3 point = Vector3::Zero();   // m
  Vector3 normal = Vector3::UnitZ(); // unit
};

// A triangle mesh with everything the contact search needs, computed once.
class MeshGeometry {
 public:
  explicit MeshGeometry(TriangleMesh mesh);

  const TriangleMesh& mesh() const { return mesh_; }
  Eigen::Map<const Vector3> normal(std::size_t triangle) const { return Eigen::Map<const Vector3>(bounds_[triangle].normal.data()); }
  // Sphere around a triangle (centre at the centroid, radius to the farthest
  // corner): a point farther than radius + r from the centre is farther than
  // r from the triangle, the contact search's cheap first rejection.
  Eigen::Map<const Vector3> bound_centre(std::size_t triangle) const { return Eigen::Map<const Vector3>(bounds_[triangle].centre.data()); }
  double bound_radius(std::size_t triangle) const { return bounds_[triangle].radius; }
  // Corner k (0, 1, 2) of a triangle: mesh().vertex(triangle, k), from the same two cache lines.
  Eigen::Map<const Vector3> corner(std::size_t triangle, int k) const {
    return Eigen::Map<const Vector3>(bounds_[triangle].corners.data() + 3 * k);
  }
  // Edge k of a triangle joins its corners k and (k+1)%3.
  std::int32_t edge_of(std::size_t triangle, int k) const { return triangle_edges_[triangle][static_cast<std::size_t>(k)]; }
  // Unit vector in the triangle's plane, perpendicular to its edge k, pointing into the triangle.
  const Vector3& inward(std::size_t triangle, int k) const { return inward_[triangle][static_cast<std::size_t>(k)]; }
  // Triangles sharing an edge: a range into edge_triangles().
  std::pair<std::int32_t, std::int32_t> edge_triangle_range(std::int32_t edge) const {
    return {edge_triangle_offsets_[static_cast<std::size_t>(edge)], edge_triangle_offsets_[static_cast<std::size_t>(edge) + 1]};
  }
  const std::vector<std::int32_t>& edge_triangles() const { return edge_triangles_; }
  // Position of the (triangle, k) pair for edge k of triangle within its edge's list.
  std::pair<std::int32_t, std::int32_t> vertex_neighbour_range(std::int32_t vertex) const {
    return {vertex_neighbour_offsets_[static_cast<std::size_t>(vertex)], vertex_neighbour_offsets_[static_cast<std::size_t>(vertex) + 1]};
  }
  const std::vector<std::int32_t>& vertex_neighbours() const { return vertex_neighbours_; }
  std::pair<std::int32_t, std::int32_t> vertex_triangle_range(std::int32_t vertex) const {
    return {vertex_triangle_offsets_[static_cast<std::size_t>(vertex)], vertex_triangle_offsets_[static_cast<std::size_t>(vertex) + 1]};
  }
  const std::vector<std::int32_t>& vertex_triangles() const { return vertex_triangles_; }
  const TriangleIndex& index() const { return index_; }

 private:
  void build_adjacency();

  // What the per-step contact search reads of each candidate triangle, in two cache lines of its
  // own: the bounding sphere and the normal (the cheap rejections), then the corners (the exact
  // closest point). In separate columns, with the corners behind the vertex indices, a candidate
  // cost up to six lines.
  struct alignas(64) TriangleBound {
    std::array<double, 3> centre;   // m
    double radius;                  // m
    std::array<double, 3> normal;   // unit
    std::array<double, 9> corners;  // m, corner k at 3 k
  };
  TriangleMesh mesh_;
  std::vector<TriangleBound> bounds_;
  std::vector<std::array<std::int32_t, 3>> triangle_edges_;
  std::vector<std::array<Vector3, 3>> inward_;
  std::vector<std::int32_t> edge_triangle_offsets_, edge_triangles_;
  std::vector<std::int32_t> vertex_neighbour_offsets_, vertex_neighbours_;
  std::vector<std::int32_t> vertex_triangle_offsets_, vertex_triangles_;
  TriangleIndex index_;
};

struct Wall {
  enum class Kind { plane, mesh };
  Kind kind = Kind::plane;
  std::string name;
  PlaneWall plane;                            // when kind == plane
  std::shared_ptr<const MeshGeometry> mesh;   // when kind == mesh
  double removal_time = std::numeric_limits<double>::infinity();  // s: deleted at this time (the release)
  bool active = true;
};

Wall make_plane_wall(std::string name, const Vector3& point, const Vector3& normal);
Wall make_mesh_wall(std::string name, TriangleMesh mesh);

// A wall a ball may touch before the next neighbour rebuild (the search lists them per ball).
struct WallCandidate {
  std::int32_t wall = -1;
  std::int32_t triangle = -1;  // -1 for a plane
};

}  // namespace talus::dem
