// Uniform-grid triangle index. The cell size follows the mean triangle size
// and is grown until the grid has at most about two cells per triangle, so a
// flat terrain mesh of millions of triangles stays within memory.
#include "dem/triangle_index.hpp"

#include <algorithm>
#include <cmath>

namespace talus::dem {

namespace {
std::int64_t clamp_cell(double coordinate, double origin, double size, std::int64_t dim) {
  const auto cell = static_cast<std::int64_t>(std::floor((coordinate - origin) / size));
  return std::clamp<std::int64_t>(cell, 0, dim - 1);
}
}  // namespace

TriangleIndex::TriangleIndex(const TriangleMesh& mesh) {
  const std::size_t triangle_count = mesh.triangle_count();
  if (triangle_count == 0) return;
  Vector3 low = mesh.vertices.front(), high = mesh.vertices.front();
  for (const Vector3& v : mesh.vertices) {
    low = low.cwiseMin(v);
    high = high.cwiseMax(v);
  }
  double area_sum = 0.0;
  for (std::size_t t = 0; t < triangle_count; ++t) area_sum += 0.5 * mesh.doubled_area(t);
  const Vector3 extent = high - low;
  cell_size_ = std::max({1.5 * std::sqrt(area_sum / static_cast<double>(triangle_count)),
                         extent.maxCoeff() / 4096.0, 1e-9});
  const auto max_cells = static_cast<std::int64_t>(2 * triangle_count + 64);
  for (;;) {
    for (int a = 0; a < 3; ++a) dims_[static_cast<std::size_t>(a)] = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(extent[a] / cell_size_)));
    if (dims_[0] * dims_[1] * dims_[2] <= max_cells) break;
    cell_size_ *= 1.25;
  }
  origin_ = low;
  const std::size_t cells = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
  // Two passes (count, fill) into compressed rows.
  std::vector<std::int32_t> counts(cells + 1, 0);
  auto for_each_cell = [&](std::size_t t, auto&& visit) {
    Vector3 tl = mesh.vertex(t, 0), th = tl;
    for (int c = 1; c < 3; ++c) {
      tl = tl.cwiseMin(mesh.vertex(t, c));
      th = th.cwiseMax(mesh.vertex(t, c));
    }
    const auto a = cell_of(tl), b = cell_of(th);
    for (std::int64_t z = a[2]; z <= b[2]; ++z)
      for (std::int64_t y = a[1]; y <= b[1]; ++y)
        for (std::int64_t x = a[0]; x <= b[0]; ++x) visit(static_cast<std::size_t>((z * dims_[1] + y) * dims_[0] + x));
  };
  for (std::size_t t = 0; t < triangle_count; ++t) for_each_cell(t, [&](std::size_t cell) { ++counts[cell + 1]; });
  for (std::size_t c = 0; c < cells; ++c) counts[c + 1] += counts[c];
  cell_offsets_ = counts;
  cell_triangles_.assign(static_cast<std::size_t>(counts[cells]), 0);
  for (std::size_t t = 0; t < triangle_count; ++t)
    for_each_cell(t, [&](std::size_t cell) { cell_triangles_[static_cast<std::size_t>(counts[cell]++)] = static_cast<std::int32_t>(t); });
}

std::array<std::int64_t, 3> TriangleIndex::cell_of(const Vector3& point) const {
  return {clamp_cell(point.x(), origin_.x(), cell_size_, dims_[0]),
          clamp_cell(point.y(), origin_.y(), cell_size_, dims_[1]),
          clamp_cell(point.z(), origin_.z(), cell_size_, dims_[2])};
}

void TriangleIndex::query(const Vector3& low, const Vector3& high, std::vector<std::int32_t>& out) const {
  if (cell_offsets_.empty()) return;
  const Vector3 grid_high = origin_ + cell_size_ * Vector3(static_cast<double>(dims_[0]), static_cast<double>(dims_[1]), static_cast<double>(dims_[2]));
  if ((high.array() < origin_.array()).any() || (low.array() > grid_high.array()).any()) return;
  const auto a = cell_of(low), b = cell_of(high);
  for (std::int64_t z = a[2]; z <= b[2]; ++z)
    for (std::int64_t y = a[1]; y <= b[1]; ++y)
      for (std::int64_t x = a[0]; x <= b[0]; ++x) {
        const auto cell = static_cast<std::size_t>((z * dims_[1] + y) * dims_[0] + x);
        out.insert(out.end(), cell_triangles_.begin() + cell_offsets_[cell], cell_triangles_.begin() + cell_offsets_[cell + 1]);
      }
}

}  // namespace talus::dem
