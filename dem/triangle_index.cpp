// Uniform-grid triangle index. Two layouts are sized, each within the same
// budget of about two cells per triangle, and the one whose cells hold fewer
// triangles is kept:
// - cubes: the edge follows the mean triangle size, grown until the grid fits
//   the budget (a closed or steep mesh, spread through its bounding box);
// - columns across the two axes of largest extent: a terrain sheet spends the
//   whole budget where it is. The Åknes-scale TIN (7,418 triangles over
//   2 x 1.1 km and 800 m of relief) got cubes of 55 m; a ball's query box
//   (about 20 m) then drew 57 triangles, of which about 4 were within reach.
// The measure is the number of triangles in the cell of an average listing
// (the sum of the squared cell counts over their sum): what a query near the
// mesh reads per cell.
// A query reports a triangle from the first cell, along each axis, of those
// that both the box and the triangle's bounding box overlap: in cell x when
// x is the box's first cell or the triangle's (flags stored per entry), so
// that nothing is reported twice and no caller sorts to deduplicate.
#include "dem/triangle_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace talus::dem {

namespace {
std::int64_t clamp_cell(double coordinate, double origin, double size, std::int64_t dim) {
  const auto cell = static_cast<std::int64_t>(std::floor((coordinate - origin) / size));
  return std::clamp<std::int64_t>(cell, 0, dim - 1);
}

// Grows the edge `size` of square cells across `axes` by 1.25 until they number at most `budget`.
std::array<std::int64_t, 3> fit_cells(const Vector3& extent, const std::array<bool, 3>& axes, std::int64_t budget, double& size) {
  std::array<std::int64_t, 3> dims{1, 1, 1};
  for (;;) {
    std::int64_t cells = 1;
    for (std::size_t a = 0; a < 3; ++a) {
      dims[a] = axes[a] ? std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(extent[static_cast<int>(a)] / size))) : 1;
      cells *= dims[a];
    }
    if (cells <= budget) return dims;
    size *= 1.25;
  }
}

// All cells' entries together (a triangle is listed in every cell its bounding box overlaps).
std::int64_t entry_count(const std::vector<std::int32_t>& counts) {
  std::int64_t sum = 0;
  for (const std::int32_t count : counts) sum += count;
  return sum;
}

// The number of triangles in the cell of an average listing: sum of squared counts over their sum.
double listing_load(const std::vector<std::int32_t>& counts) {
  double squares = 0.0, sum = 0.0;
  for (const std::int32_t count : counts) {
    squares += static_cast<double>(count) * static_cast<double>(count);
    sum += static_cast<double>(count);
  }
  return sum > 0.0 ? squares / sum : 0.0;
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
  origin_ = low;
  double area_sum = 0.0;
  for (std::size_t t = 0; t < triangle_count; ++t) area_sum += 0.5 * mesh.doubled_area(t);
  const double mean_edge = std::sqrt(area_sum / static_cast<double>(triangle_count));  // m
  const Vector3 extent = high - low;
  const auto budget = static_cast<std::int64_t>(2 * triangle_count + 64);

  Layout cubes;
  double cube_edge = std::max({1.5 * mean_edge, extent.maxCoeff() / 4096.0, 1e-9});
  cubes.dims = fit_cells(extent, {true, true, true}, budget, cube_edge);
  cubes.cell_size = {cube_edge, cube_edge, cube_edge};

  Layout columns;
  columns.column_axis = 2;  // the axis of least extent, z on a tie
  for (int a = 1; a >= 0; --a)
    if (extent[a] < extent[columns.column_axis]) columns.column_axis = a;
  std::array<bool, 3> across{true, true, true};
  across[static_cast<std::size_t>(columns.column_axis)] = false;
  // Finer than the cubes to start with: the budget, not the mean triangle, decides the edge of a sheet's columns.
  double column_edge = std::max({0.5 * mean_edge, extent.maxCoeff() / 4096.0, 1e-9});
  columns.dims = fit_cells(extent, across, budget, column_edge);
  columns.cell_size = {column_edge, column_edge, column_edge};
  columns.cell_size[static_cast<std::size_t>(columns.column_axis)] = std::max(extent[columns.column_axis], 1e-9);

  use(cubes);
  std::vector<std::int32_t> counts = count_per_cell(mesh);
  const double cube_load = listing_load(counts);
  use(columns);
  std::vector<std::int32_t> column_counts = count_per_cell(mesh);
  const bool columns_fit = entry_count(column_counts) <= std::numeric_limits<std::int32_t>::max();
  if (columns_fit && listing_load(column_counts) < cube_load) counts.swap(column_counts);
  else use(cubes);
  if (entry_count(counts) > std::numeric_limits<std::int32_t>::max())
    throw std::length_error("triangle index: more than 2^31 cell entries (" + std::to_string(triangle_count) + " triangles)");

  // Compressed rows: the counts' prefix sums, then the triangles filled in.
  const std::size_t cells = counts.size();
  cell_offsets_.assign(cells + 1, 0);
  for (std::size_t c = 0; c < cells; ++c) cell_offsets_[c + 1] = cell_offsets_[c] + counts[c];
  std::vector<std::int32_t> cursor(cell_offsets_.begin(), cell_offsets_.end() - 1);
  cell_triangles_.assign(static_cast<std::size_t>(cell_offsets_[cells]), 0);
  cell_first_.assign(cell_triangles_.size(), 0);
  for (std::size_t t = 0; t < triangle_count; ++t)
    for_each_cell(mesh, t, [&](std::size_t cell, std::uint8_t first) {
      const auto entry = static_cast<std::size_t>(cursor[cell]++);
      cell_triangles_[entry] = static_cast<std::int32_t>(t);
      cell_first_[entry] = first;
    });
}

void TriangleIndex::use(const Layout& layout) {
  cell_size_ = layout.cell_size;
  dims_ = layout.dims;
  column_axis_ = layout.column_axis;
}

// Calls visit(cell, first) for each cell the triangle's bounding box overlaps; bit a of first is
// set when the cell is the bounding box's first along axis a.
template <class Visit>
void TriangleIndex::for_each_cell(const TriangleMesh& mesh, std::size_t triangle, Visit&& visit) const {
  Vector3 low = mesh.vertex(triangle, 0), high = low;
  for (int c = 1; c < 3; ++c) {
    low = low.cwiseMin(mesh.vertex(triangle, c));
    high = high.cwiseMax(mesh.vertex(triangle, c));
  }
  const auto a = cell_of(low), b = cell_of(high);
  for (std::int64_t z = a[2]; z <= b[2]; ++z)
    for (std::int64_t y = a[1]; y <= b[1]; ++y)
      for (std::int64_t x = a[0]; x <= b[0]; ++x)
        visit(static_cast<std::size_t>((z * dims_[1] + y) * dims_[0] + x),
              static_cast<std::uint8_t>((x == a[0] ? 1 : 0) | (y == a[1] ? 2 : 0) | (z == a[2] ? 4 : 0)));
}

std::vector<std::int32_t> TriangleIndex::count_per_cell(const TriangleMesh& mesh) const {
  std::vector<std::int32_t> counts(static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]), 0);
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) for_each_cell(mesh, t, [&](std::size_t cell, std::uint8_t) { ++counts[cell]; });
  return counts;
}

std::array<std::int64_t, 3> TriangleIndex::cell_of(const Vector3& point) const {
  return {clamp_cell(point.x(), origin_.x(), cell_size_[0], dims_[0]),
          clamp_cell(point.y(), origin_.y(), cell_size_[1], dims_[1]),
          clamp_cell(point.z(), origin_.z(), cell_size_[2], dims_[2])};
}

void TriangleIndex::query(const Vector3& low, const Vector3& high, std::vector<std::int32_t>& out) const {
  if (cell_offsets_.empty()) return;
  for (int a = 0; a < 3; ++a) {
    const double grid_high = origin_[a] + cell_size_[static_cast<std::size_t>(a)] * static_cast<double>(dims_[static_cast<std::size_t>(a)]);
    if (high[a] < origin_[a] || low[a] > grid_high) return;
  }
  const auto a = cell_of(low), b = cell_of(high);
  for (std::int64_t z = a[2]; z <= b[2]; ++z)
    for (std::int64_t y = a[1]; y <= b[1]; ++y)
      for (std::int64_t x = a[0]; x <= b[0]; ++x) {
        const auto cell = static_cast<std::size_t>((z * dims_[1] + y) * dims_[0] + x);
        // Bits of the axes along which this cell is the box's first: there every listed triangle is reported.
        const auto box_first = static_cast<std::uint8_t>((x == a[0] ? 1 : 0) | (y == a[1] ? 2 : 0) | (z == a[2] ? 4 : 0));
        for (std::int32_t e = cell_offsets_[cell]; e < cell_offsets_[cell + 1]; ++e)
          if ((box_first | cell_first_[static_cast<std::size_t>(e)]) == 7) out.push_back(cell_triangles_[static_cast<std::size_t>(e)]);
      }
}

}  // namespace talus::dem
