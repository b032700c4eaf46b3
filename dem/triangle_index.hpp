// Static spatial index of a mesh's triangles: a uniform grid of cells, each
// listing the triangles whose bounding box overlaps it. Built once per mesh
// (terrain meshes reach millions of triangles); queried at neighbour rebuilds
// with a ball's search sphere.
#pragma once

#include "dem/triangle_mesh.hpp"

#include <cstdint>
#include <vector>

namespace talus::dem {

class TriangleIndex {
 public:
  TriangleIndex() = default;
  explicit TriangleIndex(const TriangleMesh& mesh);

  // Appends to `out` each triangle whose bounding box overlaps the box
  // [low, high]; a triangle spanning several cells may appear more than once
  // (callers sort and deduplicate their short lists).
  void query(const Vector3& low, const Vector3& high, std::vector<std::int32_t>& out) const;

  std::size_t cell_count() const { return cell_offsets_.empty() ? 0 : cell_offsets_.size() - 1; }
  double cell_size() const { return cell_size_; }

 private:
  std::array<std::int64_t, 3> cell_of(const Vector3& point) const;

  Vector3 origin_ = Vector3::Zero();
  double cell_size_ = 1.0;
  std::array<std::int64_t, 3> dims_{1, 1, 1};
  std::vector<std::int32_t> cell_offsets_;
  std::vector<std::int32_t> cell_triangles_;
};

}  // namespace talus::dem
