// Unit tests of the static triangle index (dem/triangle_index.hpp): a query
// reports each triangle at most once and never misses one whose bounding box
// overlaps the box, checked against a brute-force scan on a terrain sheet
// (columns), a vertical sheet (columns along y) and a closed box (cubes),
// with query boxes inside, across and outside the meshes' bounds.
#include "dem/triangle_index.hpp"

#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace talus::dem;

namespace {

// A height field over an uneven grid (columns 2 to 40 m wide, as a TIN's fine
// and coarse patches), 300 m of relief: the sheet the columns are for.
TriangleMesh terrain_sheet() {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> width(2.0, 40.0), relief(-150.0, 150.0);
  std::vector<double> xs{0.0}, ys{0.0};
  while (xs.size() < 40) xs.push_back(xs.back() + width(random));
  while (ys.size() < 30) ys.push_back(ys.back() + width(random));
  TriangleMesh mesh;
  for (const double y : ys)
    for (const double x : xs) mesh.vertices.emplace_back(x, y, relief(random) + 0.2 * x);
  const auto at = [&](std::size_t column, std::size_t row) { return static_cast<std::int32_t>(row * xs.size() + column); };
  for (std::size_t row = 0; row + 1 < ys.size(); ++row)
    for (std::size_t column = 0; column + 1 < xs.size(); ++column) {
      mesh.triangles.push_back({at(column, row), at(column + 1, row), at(column + 1, row + 1)});
      mesh.triangles.push_back({at(column, row), at(column + 1, row + 1), at(column, row + 1)});
    }
  return mesh;
}

// The terrain turned upright: a cliff in the x-z plane, thin along y.
TriangleMesh vertical_sheet() {
  TriangleMesh mesh = terrain_sheet();
  for (Vector3& v : mesh.vertices) v = Vector3(v.x(), 0.01 * v.z(), v.y());
  return mesh;
}

// The six faces of a 100 m cube, each split into 8 x 8 squares of two triangles.
TriangleMesh closed_box() {
  TriangleMesh mesh;
  constexpr int k = 8;
  for (int axis = 0; axis < 3; ++axis)
    for (const double side : {0.0, 100.0}) {
      const auto first = static_cast<std::int32_t>(mesh.vertices.size());
      for (int v = 0; v <= k; ++v)
        for (int u = 0; u <= k; ++u) {
          Vector3 point;
          point[axis] = side;
          point[(axis + 1) % 3] = 100.0 * u / k;
          point[(axis + 2) % 3] = 100.0 * v / k;
          mesh.vertices.push_back(point);
        }
      for (int v = 0; v < k; ++v)
        for (int u = 0; u < k; ++u) {
          const std::int32_t a = first + v * (k + 1) + u;
          mesh.triangles.push_back({a, a + 1, a + k + 2});
          mesh.triangles.push_back({a, a + k + 2, a + k + 1});
        }
    }
  return mesh;
}

bool boxes_overlap(const TriangleMesh& mesh, std::size_t t, const Vector3& low, const Vector3& high) {
  for (int a = 0; a < 3; ++a) {
    const double lo = std::min({mesh.vertex(t, 0)[a], mesh.vertex(t, 1)[a], mesh.vertex(t, 2)[a]});
    const double hi = std::max({mesh.vertex(t, 0)[a], mesh.vertex(t, 1)[a], mesh.vertex(t, 2)[a]});
    if (hi < low[a] || lo > high[a]) return false;
  }
  return true;
}

// Random boxes of 1 to 60 m around points in and beyond the mesh's bounds: each answer without
// repeats and holding every triangle whose bounding box overlaps the box.
void check_queries(const TriangleMesh& mesh, const TriangleIndex& index) {
  Vector3 low = mesh.vertices.front(), high = low;
  for (const Vector3& v : mesh.vertices) {
    low = low.cwiseMin(v);
    high = high.cwiseMax(v);
  }
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0), half_edge(0.5, 30.0);
  std::vector<std::int32_t> found;
  std::size_t reported = 0, overlapping = 0;
  for (int q = 0; q < 2000; ++q) {
    Vector3 centre;
    for (int a = 0; a < 3; ++a) centre[a] = low[a] - 20.0 + (high[a] - low[a] + 40.0) * unit(random);
    const Vector3 box_low = centre.array() - half_edge(random), box_high = centre.array() + half_edge(random);
    found.clear();
    index.query(box_low, box_high, found);
    std::vector<std::int32_t> sorted = found;
    std::sort(sorted.begin(), sorted.end());
    REQUIRE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());  // once each
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
      if (boxes_overlap(mesh, t, box_low, box_high)) {
        ++overlapping;
        REQUIRE(std::binary_search(sorted.begin(), sorted.end(), static_cast<std::int32_t>(t)));
      }
    reported += found.size();
  }
  REQUIRE(overlapping > 1000);  // the boxes do meet the mesh
  // Not everything either: the index narrows the search (an answer of all triangles would pass the checks above).
  REQUIRE(reported < 2000 * mesh.triangle_count() / 10);
}

}  // namespace

TEST_CASE("triangle index: a terrain sheet gets columns, and queries report each overlapping triangle once", "[fast][mesh]") {
  const TriangleMesh mesh = terrain_sheet();
  const TriangleIndex index(mesh);
  CHECK(index.column_axis() == 2);
  CHECK(index.cell_count() <= 2 * mesh.triangle_count() + 64);  // the memory budget
  check_queries(mesh, index);
}

TEST_CASE("triangle index: a vertical sheet gets columns along its thin axis", "[fast][mesh]") {
  const TriangleMesh mesh = vertical_sheet();
  const TriangleIndex index(mesh);
  CHECK(index.column_axis() == 1);
  check_queries(mesh, index);
}

TEST_CASE("triangle index: a closed box keeps cubes, and queries report each overlapping triangle once", "[fast][mesh]") {
  const TriangleMesh mesh = closed_box();
  const TriangleIndex index(mesh);
  CHECK(index.column_axis() == -1);
  CHECK(index.cell_count() <= 2 * mesh.triangle_count() + 64);
  check_queries(mesh, index);
}

TEST_CASE("triangle index: an empty mesh answers nothing", "[fast][mesh]") {
  const TriangleIndex index{TriangleMesh{}};
  std::vector<std::int32_t> found;
  index.query(Vector3::Zero(), Vector3::Ones(), found);
  CHECK(found.empty());
  CHECK(index.cell_count() == 0);
}
