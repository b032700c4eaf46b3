// Mesh adjacency for the contact search: edges shared by triangles, the
// in-plane inward directions used by the normal-cone test, and vertex
// neighbourhoods. Computed once when a mesh wall is made.
#include "dem/walls.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace talus::dem {

namespace {
// Compressed rows from (key, value) pairs with keys in [0, key_count).
void build_rows(std::size_t key_count, const std::vector<std::pair<std::int32_t, std::int32_t>>& pairs,
                std::vector<std::int32_t>& offsets, std::vector<std::int32_t>& values) {
  offsets.assign(key_count + 1, 0);
  for (const auto& [key, value] : pairs) ++offsets[static_cast<std::size_t>(key) + 1];
  for (std::size_t k = 0; k < key_count; ++k) offsets[k + 1] += offsets[k];
  values.assign(pairs.size(), 0);
  std::vector<std::int32_t> cursor(offsets.begin(), offsets.end() - 1);
  for (const auto& [key, value] : pairs) values[static_cast<std::size_t>(cursor[static_cast<std::size_t>(key)]++)] = value;
}
}  // namespace

MeshGeometry::MeshGeometry(TriangleMesh mesh) : mesh_(std::move(mesh)) {
  const std::size_t triangle_count = mesh_.triangle_count();
  for (std::size_t t = 0; t < triangle_count; ++t) {
    for (int c = 0; c < 3; ++c) {
      const auto v = mesh_.triangles[t][static_cast<std::size_t>(c)];
      if (v < 0 || static_cast<std::size_t>(v) >= mesh_.vertices.size())
        throw std::invalid_argument("mesh triangle " + std::to_string(t) + " has a vertex index out of range");
    }
    if (!(mesh_.doubled_area(t) > 0.0))
      throw std::invalid_argument("mesh triangle " + std::to_string(t) + " is degenerate (zero area)");
  }
  inward_.resize(triangle_count);
  bounds_.resize(triangle_count);
  for (std::size_t t = 0; t < triangle_count; ++t) {
    const Vector3 normal = mesh_.face_normal(t);
    const Vector3 centre = (mesh_.vertex(t, 0) + mesh_.vertex(t, 1) + mesh_.vertex(t, 2)) / 3.0;
    double radius = 0.0;
    for (int k = 0; k < 3; ++k) radius = std::max(radius, (mesh_.vertex(t, k) - centre).norm());
    TriangleBound& bound = bounds_[t];
    bound.radius = radius;
    for (int a = 0; a < 3; ++a) {
      bound.centre[static_cast<std::size_t>(a)] = centre[a];
      bound.normal[static_cast<std::size_t>(a)] = normal[a];
      for (int k = 0; k < 3; ++k) bound.corners[static_cast<std::size_t>(3 * k + a)] = mesh_.vertex(t, k)[a];
    }
    for (int k = 0; k < 3; ++k) {
      const Vector3 a = mesh_.vertex(t, k), b = mesh_.vertex(t, (k + 1) % 3), opposite = mesh_.vertex(t, (k + 2) % 3);
      Vector3 u = normal.cross(b - a).normalized();
      if (u.dot(opposite - a) < 0.0) u = -u;
      inward_[t][static_cast<std::size_t>(k)] = u;
    }
  }
  build_adjacency();
  index_ = TriangleIndex(mesh_);
}

void MeshGeometry::build_adjacency() {
  const std::size_t triangle_count = mesh_.triangle_count();
  // Edges: sort the (low vertex, high vertex) keys of all triangle sides.
  std::vector<std::pair<std::uint64_t, std::int32_t>> sides;  // key, triangle*3+k
  sides.reserve(3 * triangle_count);
  for (std::size_t t = 0; t < triangle_count; ++t)
    for (int k = 0; k < 3; ++k) {
      auto a = static_cast<std::uint64_t>(mesh_.triangles[t][static_cast<std::size_t>(k)]);
      auto b = static_cast<std::uint64_t>(mesh_.triangles[t][static_cast<std::size_t>((k + 1) % 3)]);
      if (a > b) std::swap(a, b);
      sides.emplace_back((a << 32) | b, static_cast<std::int32_t>(3 * t + static_cast<std::size_t>(k)));
    }
  std::sort(sides.begin(), sides.end());
  triangle_edges_.assign(triangle_count, {0, 0, 0});
  std::vector<std::pair<std::int32_t, std::int32_t>> edge_triangle_pairs;
  std::int32_t edge = -1;
  for (std::size_t s = 0; s < sides.size(); ++s) {
    if (s == 0 || sides[s].first != sides[s - 1].first) ++edge;
    const std::int32_t side = sides[s].second;
    triangle_edges_[static_cast<std::size_t>(side / 3)][static_cast<std::size_t>(side % 3)] = edge;
    edge_triangle_pairs.emplace_back(edge, side / 3);
  }
  build_rows(static_cast<std::size_t>(edge + 1), edge_triangle_pairs, edge_triangle_offsets_, edge_triangles_);

  std::vector<std::pair<std::int32_t, std::int32_t>> neighbour_pairs, triangle_pairs;
  for (std::size_t s = 0; s < sides.size(); ++s) {
    if (s > 0 && sides[s].first == sides[s - 1].first) continue;
    const auto a = static_cast<std::int32_t>(sides[s].first >> 32);
    const auto b = static_cast<std::int32_t>(sides[s].first & 0xffffffffu);
    neighbour_pairs.emplace_back(a, b);
    neighbour_pairs.emplace_back(b, a);
  }
  for (std::size_t t = 0; t < triangle_count; ++t)
    for (int c = 0; c < 3; ++c) triangle_pairs.emplace_back(mesh_.triangles[t][static_cast<std::size_t>(c)], static_cast<std::int32_t>(t));
  build_rows(mesh_.vertices.size(), neighbour_pairs, vertex_neighbour_offsets_, vertex_neighbours_);
  build_rows(mesh_.vertices.size(), triangle_pairs, vertex_triangle_offsets_, vertex_triangles_);
}

Wall make_plane_wall(std::string name, const Vector3& point, const Vector3& normal) {
  if (!(normal.norm() > 0.0)) throw std::invalid_argument("plane wall '" + name + "' has a zero normal");
  Wall wall;
  wall.kind = Wall::Kind::plane;
  wall.name = std::move(name);
  wall.plane.point = point;
  wall.plane.normal = normal.normalized();
  return wall;
}

Wall make_mesh_wall(std::string name, TriangleMesh mesh) {
  Wall wall;
  wall.kind = Wall::Kind::mesh;
  wall.name = std::move(name);
  wall.mesh = std::make_shared<const MeshGeometry>(std::move(mesh));
  return wall;
}

}  // namespace talus::dem
