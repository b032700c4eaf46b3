// Static spatial index of a mesh's triangles: a uniform grid of cells, each
// listing the triangles whose bounding box overlaps it. Built once per mesh
// (terrain meshes reach millions of triangles); queried at neighbour rebuilds
// with a ball's search sphere.
//
// A terrain mesh is a sheet: in a grid of cubes most cells lie above or below
// it and stay empty, so that the cell budget (about two cells per triangle)
// leaves the occupied cells large. The index therefore also tries columns:
// cells across the two axes of largest extent only, one cell along the third.
// It keeps the layout whose cells hold fewer triangles (see the .cpp).
#pragma once

#include "dem/triangle_mesh.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace talus::dem {

class TriangleIndex {
 public:
  TriangleIndex() = default;
  explicit TriangleIndex(const TriangleMesh& mesh);

  // Appends to `out`, once each, the triangles listed in the cells that the
  // box [low, high] overlaps: every triangle whose bounding box overlaps the
  // box, and others near it. A triangle spanning several of those cells is
  // reported from the first of them only. The order is the cells', not the
  // triangles' (callers that need an order sort what they keep).
  void query(const Vector3& low, const Vector3& high, std::vector<std::int32_t>& out) const;

  std::size_t cell_count() const { return cell_offsets_.empty() ? 0 : cell_offsets_.size() - 1; }
  // The cells' edge lengths along x, y and z (m); a column's is the mesh's whole extent along its axis.
  const std::array<double, 3>& cell_size() const { return cell_size_; }
  // The axis along which the cells are columns (0, 1, 2), or -1 for cubes.
  int column_axis() const { return column_axis_; }

 private:
  struct Layout {
    std::array<double, 3> cell_size{1.0, 1.0, 1.0};  // m
    std::array<std::int64_t, 3> dims{1, 1, 1};
    int column_axis = -1;
  };
  std::array<std::int64_t, 3> cell_of(const Vector3& point) const;
  template <class Visit>
  void for_each_cell(const TriangleMesh& mesh, std::size_t triangle, Visit&& visit) const;
  std::vector<std::int32_t> count_per_cell(const TriangleMesh& mesh) const;
  void use(const Layout& layout);

  Vector3 origin_ = Vector3::Zero();
  std::array<double, 3> cell_size_{1.0, 1.0, 1.0};  // m
  std::array<std::int64_t, 3> dims_{1, 1, 1};
  int column_axis_ = -1;
  std::vector<std::int32_t> cell_offsets_;
  std::vector<std::int32_t> cell_triangles_;
  // Per entry of cell_triangles_: bit a set when the cell is the first of its triangle's cells along axis a.
  std::vector<std::uint8_t> cell_first_;
};

}  // namespace talus::dem
