// Surfaces of the release volume and the ball hash grid; see the header.
#include "mesh/release_geometry.hpp"

#include "dem/wall_contact_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace talus::mesh::detail {

namespace {
constexpr double infinity = std::numeric_limits<double>::infinity();

// Fractional (column, row) of (x, y) in cell-centre index space.
double centre_column(const dem::GridGeometry& grid, double x) { return (x - grid.origin_x) / grid.dx - 0.5; }
double centre_row(const dem::GridGeometry& grid, double y) { return (grid.origin_y - y) / grid.dy - 0.5; }

bool quad_valid(const dem::HeightGrid& grid, std::int64_t column, std::int64_t row) {
  if (column < 0 || row < 0 || column + 1 >= grid.width || row + 1 >= grid.height) return false;
  const int c = static_cast<int>(column), r = static_cast<int>(row);
  return grid.is_valid(c, r) && grid.is_valid(c + 1, r) && grid.is_valid(c, r + 1) && grid.is_valid(c + 1, r + 1);
}
}  // namespace

double surface_height(const dem::HeightGrid& grid, double x, double y) {
  const double fractional_column = centre_column(grid, x), fractional_row = centre_row(grid, y);
  auto column = static_cast<std::int64_t>(std::floor(fractional_column));
  auto row = static_cast<std::int64_t>(std::floor(fractional_row));
  // The last centre line belongs to the quad before it.
  if (column == grid.width - 1 && fractional_column == static_cast<double>(column)) --column;
  if (row == grid.height - 1 && fractional_row == static_cast<double>(row)) --row;
  if (!quad_valid(grid, column, row)) return std::numeric_limits<double>::quiet_NaN();
  const int c = static_cast<int>(column), r = static_cast<int>(row);
  const double east = fractional_column - static_cast<double>(column);        // 0 at the west centres, 1 at the east
  const double north = 1.0 - (fractional_row - static_cast<double>(row));     // 0 at the south centres, 1 at the north
  const double south_west = grid.elevation(c, r + 1), south_east = grid.elevation(c + 1, r + 1);
  const double north_east = grid.elevation(c + 1, r), north_west = grid.elevation(c, r);
  if (east >= north) return south_west + east * (south_east - south_west) + north * (north_east - south_east);
  return south_west + north * (north_west - south_west) + east * (north_east - north_west);
}

double distance_to_surface(const dem::HeightGrid& grid, const dem::Vector3& centre, double reach) {
  const auto column_begin = static_cast<std::int64_t>(std::floor(centre_column(grid, centre.x() - reach)));
  const auto column_end = static_cast<std::int64_t>(std::floor(centre_column(grid, centre.x() + reach)));
  const auto row_begin = static_cast<std::int64_t>(std::floor(centre_row(grid, centre.y() + reach)));
  const auto row_end = static_cast<std::int64_t>(std::floor(centre_row(grid, centre.y() - reach)));
  double nearest = infinity;
  for (std::int64_t row = row_begin; row <= row_end; ++row) {
    for (std::int64_t column = column_begin; column <= column_end; ++column) {
      if (!quad_valid(grid, column, row)) return -infinity;
      const int c = static_cast<int>(column), r = static_cast<int>(row);
      const dem::Vector3 south_west = grid.cell_point(c, r + 1), south_east = grid.cell_point(c + 1, r + 1);
      const dem::Vector3 north_east = grid.cell_point(c + 1, r), north_west = grid.cell_point(c, r);
      const auto first = dem::closest_point_on_triangle(centre, south_west, south_east, north_east);
      const auto second = dem::closest_point_on_triangle(centre, south_west, north_east, north_west);
      nearest = std::min({nearest, (centre - first.point).norm(), (centre - second.point).norm()});
    }
  }
  return nearest;
}

std::int64_t cell_at(const dem::GridGeometry& geometry, double x, double y) {
  const double column = std::floor((x - geometry.origin_x) / geometry.dx);
  const double row = std::floor((geometry.origin_y - y) / geometry.dy);
  if (!(column >= 0.0 && row >= 0.0 && column < geometry.width && row < geometry.height)) return -1;
  return static_cast<std::int64_t>(geometry.index(static_cast<int>(column), static_cast<int>(row)));
}

BallHash::Cube BallHash::cube_of(const dem::Vector3& centre) const {
  return {static_cast<std::int64_t>(std::floor(centre.x() / cube_)), static_cast<std::int64_t>(std::floor(centre.y() / cube_)),
          static_cast<std::int64_t>(std::floor(centre.z() / cube_))};
}

std::uint64_t BallHash::key(std::int64_t x, std::int64_t y, std::int64_t z) {
  // 21 bits per axis around an offset: ±1e6 cubes, far beyond any release area.
  constexpr std::int64_t offset = 1 << 20, mask = (1 << 21) - 1;
  return (static_cast<std::uint64_t>((x + offset) & mask) << 42) | (static_cast<std::uint64_t>((y + offset) & mask) << 21) |
         static_cast<std::uint64_t>((z + offset) & mask);
}

void BallHash::insert(std::int32_t ball, const dem::Vector3& centre) {
  const auto [x, y, z] = cube_of(centre);
  cubes_[key(x, y, z)].push_back(ball);
}

dem::TriangleMesh extruded_boundary(const dem::TriangleMesh& surface, double height) {
  std::map<std::pair<std::int32_t, std::int32_t>, int> edge_uses;
  for (const auto& triangle : surface.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t a = triangle[static_cast<std::size_t>(k)], b = triangle[static_cast<std::size_t>((k + 1) % 3)];
      ++edge_uses[{std::min(a, b), std::max(a, b)}];
    }
  dem::TriangleMesh walls;
  std::map<std::int32_t, std::int32_t> foot_of;  // surface vertex -> its foot in `walls`; the top follows it
  const auto foot = [&](std::int32_t vertex) {
    const auto [slot, inserted] = foot_of.try_emplace(vertex, static_cast<std::int32_t>(walls.vertices.size()));
    if (inserted) {
      walls.vertices.push_back(surface.vertices[static_cast<std::size_t>(vertex)]);
      walls.vertices.push_back(surface.vertices[static_cast<std::size_t>(vertex)] + dem::Vector3(0.0, 0.0, height));
    }
    return slot->second;
  };
  for (const auto& [edge, uses] : edge_uses) {
    if (uses != 1) continue;
    const std::int32_t a = foot(edge.first), b = foot(edge.second);
    walls.triangles.push_back({a, b, b + 1});
    walls.triangles.push_back({a, b + 1, a + 1});
  }
  return walls;
}

double max_relative_ball_overlap(const std::vector<dem::BallDefinition>& balls) {
  double maximum_radius = 0.0;
  for (const auto& ball : balls) maximum_radius = std::max(maximum_radius, ball.radius);
  BallHash hash(maximum_radius);
  for (std::size_t i = 0; i < balls.size(); ++i) hash.insert(static_cast<std::int32_t>(i), balls[i].position);
  double worst = 0.0;
  for (std::size_t i = 0; i < balls.size(); ++i) {
    hash.for_each_near(balls[i].position, [&](std::int32_t other) {
      const auto j = static_cast<std::size_t>(other);
      if (j <= i) return;
      const double overlap = balls[i].radius + balls[j].radius - (balls[i].position - balls[j].position).norm();
      if (overlap > 0.0) worst = std::max(worst, overlap / std::min(balls[i].radius, balls[j].radius));
    });
  }
  return worst;
}

}  // namespace talus::mesh::detail
