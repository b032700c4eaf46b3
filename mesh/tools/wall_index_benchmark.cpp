// Wall-triangle index benchmark: the engine's uniform grid (dem::TriangleIndex)
// against a bounding-volume hierarchy (CGAL's AABB tree) on a terrain TIN, so
// that the choice of the static index (DEM engine issue, item 9) rests on a
// measurement. Both answer the question the neighbour search asks at every
// rebuild: which triangles are within reach (radius + skin) of a ball. Each
// index first proposes triangles for the sphere's bounding box, the grid the
// triangles listed in the cells the box overlaps, the tree those passing
// CGAL's exact box-triangle test (fewer); then, as the engine's neighbour
// search does, the proposals (the grid reports each triangle once) are kept when the exact
// point-triangle distance is within reach. Both rows count the same kept
// candidates; the time is that of the whole question.
// Usage: talus_wall_index_benchmark [N=1000] [tolerance m=0] [queries=200000]
// Prints one Markdown table row per index (bench/RESULTS.md, "Wall index").
#include "dem/triangle_index.hpp"
#include "dem/wall_contact_geometry.hpp"
#include "mesh/terrain_mesh.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <random>
#include <vector>

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangle = Kernel::Triangle_3;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The same synthetic 10 km terrain as talus_mesh_benchmark (hills, waves, a crease).
talus::dem::HeightGrid synthetic_terrain(int size) {
  talus::dem::GridGeometry geometry;
  geometry.dx = geometry.dy = 10000.0 / size;  // m
  geometry.width = geometry.height = size;
  talus::dem::HeightGrid grid = talus::dem::HeightGrid::filled(geometry, 0.0);
  for (int row = 0; row < size; ++row)
    for (int column = 0; column < size; ++column) {
      const double x = (column + 0.5) * geometry.dx, y = (row + 0.5) * geometry.dy;  // m
      const double hill = 300.0 * std::exp(-(std::pow(x - 4000.0, 2) + std::pow(y - 6000.0, 2)) / (2 * 1500.0 * 1500.0));
      const double waves = 80.0 * std::sin(x / 700.0) * std::cos(y / 900.0) + 20.0 * std::sin(x / 170.0 + y / 230.0);
      grid.elevation(column, row) = hill + waves - 0.05 * std::abs(x - 0.6 * y - 2000.0) + 0.01 * x;
    }
  return grid;
}

// Query boxes: balls of radius 0.4–6 m plus a 0.1 m skin, centred a radius
// above a random vertex of the mesh (where balls are during a run-out).
struct QueryBox {
  talus::dem::Vector3 low, high, centre;
  double reach;  // m
};

std::vector<QueryBox> query_boxes(const talus::dem::TriangleMesh& mesh, std::size_t count) {
  std::mt19937_64 random(42);
  std::uniform_int_distribution<std::size_t> vertex(0, mesh.vertices.size() - 1);
  std::uniform_real_distribution<double> radius(0.4, 6.0);
  std::vector<QueryBox> boxes(count);
  for (auto& box : boxes) {
    const double r = radius(random), reach = r + 0.1;  // m
    const talus::dem::Vector3 centre = mesh.vertices[vertex(random)] + talus::dem::Vector3(0, 0, r);
    box.low = centre.array() - reach;
    box.high = centre.array() + reach;
    box.centre = centre;
    box.reach = reach;
  }
  return boxes;
}

struct Row {
  const char* index;
  double build_seconds = 0, query_seconds = 0;
  std::size_t proposed = 0, kept = 0;
};

// The triangles of `proposed` within reach of the ball: the exact test of the engine's neighbour search.
std::size_t kept_candidates(const talus::dem::TriangleMesh& mesh, const QueryBox& box, const std::vector<std::int32_t>& proposed) {
  std::size_t kept = 0;
  for (const std::int32_t t : proposed) {
    const auto triangle = static_cast<std::size_t>(t);
    const auto closest = talus::dem::closest_point_on_triangle(box.centre, mesh.vertex(triangle, 0), mesh.vertex(triangle, 1),
                                                               mesh.vertex(triangle, 2));
    if ((closest.point - box.centre).norm() < box.reach) ++kept;
  }
  return kept;
}

void print_row(const Row& row, std::size_t triangles, std::size_t queries) {
  const auto per_query = [&](std::size_t count) { return static_cast<double>(count) / static_cast<double>(queries); };
  std::printf("| %s | %zu | %.3f | %.3f | %.2f | %.2f | %.2f |\n", row.index, triangles, row.build_seconds, row.query_seconds,
              1e6 * row.query_seconds / static_cast<double>(queries), per_query(row.proposed), per_query(row.kept));
}

Row measure_grid(const talus::dem::TriangleMesh& mesh, const std::vector<QueryBox>& boxes) {
  Row row{"uniform grid (dem::TriangleIndex), box overlap"};
  auto start = std::chrono::steady_clock::now();
  const talus::dem::TriangleIndex index(mesh);
  row.build_seconds = seconds_since(start);
  std::vector<std::int32_t> found;
  start = std::chrono::steady_clock::now();
  for (const auto& box : boxes) {
    found.clear();
    index.query(box.low, box.high, found);  // each triangle once
    row.proposed += found.size();
    row.kept += kept_candidates(mesh, box, found);
  }
  row.query_seconds = seconds_since(start);
  return row;
}

// The tree, queried with the box: its traversal tests node boxes, then CGAL's exact box-triangle test.
Row measure_tree(const talus::dem::TriangleMesh& mesh, const std::vector<Triangle>& triangles, const std::vector<QueryBox>& boxes) {
  Row row{"AABB tree (CGAL 5), exact box-triangle test"};
  auto start = std::chrono::steady_clock::now();
  Tree tree(triangles.begin(), triangles.end());
  tree.build();
  row.build_seconds = seconds_since(start);
  std::vector<Tree::Primitive_id> found;
  std::vector<std::int32_t> proposed;
  start = std::chrono::steady_clock::now();
  for (const auto& box : boxes) {
    const CGAL::Bbox_3 query(box.low.x(), box.low.y(), box.low.z(), box.high.x(), box.high.y(), box.high.z());
    found.clear();
    tree.all_intersected_primitives(query, std::back_inserter(found));
    proposed.clear();
    for (const auto& id : found) proposed.push_back(static_cast<std::int32_t>(id - triangles.begin()));
    row.proposed += proposed.size();
    row.kept += kept_candidates(mesh, box, proposed);
  }
  row.query_seconds = seconds_since(start);
  return row;
}

}  // namespace

int main(int argument_count, char** arguments) {
  const int size = argument_count > 1 ? std::atoi(arguments[1]) : 1000;
  const double tolerance = argument_count > 2 ? std::atof(arguments[2]) : 0.0;
  const auto queries = static_cast<std::size_t>(argument_count > 3 ? std::atol(arguments[3]) : 200000);
  talus::mesh::MeshOptions options;
  options.vertical_tolerance = tolerance;
  const talus::dem::TriangleMesh mesh = talus::mesh::mesh_height_grid(synthetic_terrain(size), options).mesh;
  std::vector<Triangle> triangles;
  triangles.reserve(mesh.triangle_count());
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const auto a = mesh.vertex(t, 0), b = mesh.vertex(t, 1), c = mesh.vertex(t, 2);
    triangles.emplace_back(Kernel::Point_3(a.x(), a.y(), a.z()), Kernel::Point_3(b.x(), b.y(), b.z()),
                           Kernel::Point_3(c.x(), c.y(), c.z()));
  }
  const std::vector<QueryBox> boxes = query_boxes(mesh, queries);
  std::printf("raster %d x %d (cells %.1f m), tolerance %g m, %zu queries\n", size, size, 10000.0 / size, tolerance, queries);
  std::printf("| index | triangles | build (s) | queries (s) | µs per query | proposed per query | within reach per query |\n|---|---|---|---|---|---|---|\n");
  print_row(measure_grid(mesh, boxes), mesh.triangle_count(), queries);
  print_row(measure_tree(mesh, triangles, boxes), mesh.triangle_count(), queries);
  return 0;
}
