// Filling a release volume with balls (mesh/release_packing.hpp) on grids
// built in code: a box-shaped pit 20 × 20 × 6 m under a flat terrain and a
// wedge between two tilted planes, with r = 0.8–1.2 m. Checks, independently
// of the packer's own report: no ball-ball overlap above 1 % of the smaller
// radius after settling (brute force over all pairs), total mass = volume ×
// rock density to 1e-12, every centre over a release cell and between the
// surfaces, determinism for a seed, the target count, and clear errors for
// bad options.
#include "mesh/release_packing.hpp"
#include "synthetic_grids.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>

using namespace talus;
using Catch::Matchers::ContainsSubstring;

namespace {

struct Scene {
  dem::HeightGrid terrain, detachment;
  std::vector<std::uint8_t> mask;
  double volume = 0.0;                                // m³, exact for these grids
  std::function<double(double, double)> bottom, top;  // (east, south) -> m: below / above every wall
};

std::vector<std::uint8_t> release_mask(const Scene& scene) {
  std::vector<std::uint8_t> mask(scene.terrain.cell_count(), 0);
  for (std::size_t cell = 0; cell < mask.size(); ++cell)
    mask[cell] = scene.terrain.elevations[cell] - scene.detachment.elevations[cell] > 0.1 ? 1 : 0;
  return mask;
}

// 30 × 30 cells of 1 m; the detachment lies 6 m under the flat terrain on the 20 × 20 centre cells.
Scene pit_scene() {
  Scene scene;
  const auto inside = [](double east, double south) { return east >= 5 && east < 25 && south >= 5 && south < 25; };
  scene.terrain = test::synthetic_grid(30, 30, 1.0, [](double, double) { return 100.0; });
  scene.detachment = test::synthetic_grid(30, 30, 1.0, [&](double east, double south) { return inside(east, south) ? 94.0 : 100.0; });
  scene.mask = release_mask(scene);
  scene.volume = 20.0 * 20.0 * 6.0;
  scene.bottom = [](double, double) { return 94.0; };
  scene.top = [](double, double) { return 100.0; };
  return scene;
}

// Terrain z = 100 - 0.3 east, detachment z = 94 - 0.1 east (thickness 6 - 0.2 east, zero at
// east = 30), release on 24 columns × 16 rows of 1 m cells.
Scene wedge_scene() {
  Scene scene;
  const auto terrain = [](double east, double) { return 100.0 - 0.3 * east; };
  const auto detachment = [](double east, double) { return 94.0 - 0.1 * east; };
  const auto inside = [](double east, double south) { return east >= 2 && east < 26 && south >= 2 && south < 18; };
  scene.terrain = test::synthetic_grid(30, 20, 1.0, terrain);
  scene.detachment = test::synthetic_grid(30, 20, 1.0, [&](double east, double south) {
    return inside(east, south) ? detachment(east, south) : terrain(east, south);
  });
  scene.mask = release_mask(scene);
  scene.volume = 0.0;
  for (int column = 2; column < 26; ++column) scene.volume += 16.0 * (6.0 - 0.2 * column);
  scene.bottom = detachment;
  scene.top = terrain;
  return scene;
}

mesh::PackingOptions small_balls() {
  mesh::PackingOptions options;
  options.minimum_radius = 0.8;
  options.maximum_radius = 1.2;
  options.rock_density = 2650.0;
  options.seed = 7;
  return options;
}

double brute_force_max_overlap(const std::vector<dem::BallDefinition>& balls) {
  double worst = 0.0;
  for (std::size_t i = 0; i < balls.size(); ++i)
    for (std::size_t j = i + 1; j < balls.size(); ++j) {
      const double overlap = balls[i].radius + balls[j].radius - (balls[i].position - balls[j].position).norm();
      worst = std::max(worst, overlap / std::min(balls[i].radius, balls[j].radius));
    }
  return worst;
}

// Every centre over a release cell and at least 0.99 r (vertically) inside both surfaces.
void check_inside(const Scene& scene, const mesh::PackingResult& result) {
  const dem::HeightGrid& grid = scene.terrain;
  for (const auto& ball : result.balls) {
    const double east = ball.position.x() - grid.cell_centre_x(0), south = grid.cell_centre_y(0) - ball.position.y();
    const int column = static_cast<int>(std::floor((ball.position.x() - grid.origin_x) / grid.dx));
    const int row = static_cast<int>(std::floor((grid.origin_y - ball.position.y()) / grid.dy));
    INFO("ball at " << east << ", " << south << ", " << ball.position.z() << " r " << ball.radius);
    REQUIRE(grid.contains_cell(column, row));
    CHECK(scene.mask[grid.index(column, row)] == 1);
    CHECK(ball.position.z() - scene.bottom(east, south) >= 0.99 * ball.radius);
    CHECK(scene.top(east, south) - ball.position.z() >= 0.99 * ball.radius);
  }
}

void check_mass(const Scene& scene, const mesh::PackingOptions& options, const mesh::PackingResult& result) {
  double mass = 0.0, volume = 0.0;
  for (const auto& ball : result.balls) {
    mass += dem::sphere_mass(ball.radius, ball.density);
    volume += dem::sphere_mass(ball.radius, 1.0);
  }
  const double expected = scene.volume * options.rock_density;
  CHECK(std::abs(result.release_volume - scene.volume) <= 1e-12 * scene.volume);
  CHECK(std::abs(mass - expected) <= 1e-12 * expected);
  CHECK(std::abs(result.total_mass - expected) <= 1e-12 * expected);
  CHECK(std::abs(result.porosity - (1.0 - volume / scene.volume)) < 1e-12);
  CHECK(std::abs(result.density_scale - scene.volume / volume) <= 1e-12 * result.density_scale);
}

void check_packing(const Scene& scene, const mesh::PackingOptions& options, const mesh::PackingResult& result) {
  std::cout << result.summary << '\n';
  REQUIRE(result.ball_count == static_cast<std::int64_t>(result.balls.size()));
  CHECK(result.escaped_count == 0);
  CHECK(result.centres_outside_release == 0);
  const double overlap = brute_force_max_overlap(result.balls);
  CHECK(overlap < 0.01);
  CHECK(std::abs(overlap - result.max_relative_overlap) < 1e-12);
  CHECK(result.max_relative_wall_overlap < 0.01);
  check_mass(scene, options, result);
  check_inside(scene, result);
  for (const auto& ball : result.balls) CHECK((ball.radius >= options.minimum_radius && ball.radius <= options.maximum_radius));
}

}  // namespace

TEST_CASE("packing a box-shaped pit: dense, no overlap, mass conserved", "[fast]") {
  const Scene scene = pit_scene();
  const mesh::PackingOptions options = small_balls();
  const mesh::PackingResult result = mesh::pack_release_volume(scene.terrain, scene.detachment, scene.mask, options);
  check_packing(scene, options, result);
  CHECK(result.settled);
  CHECK(result.heap_placed > result.heap_kept);  // the overfilled heap was trimmed to the terrain
  CHECK(result.heap_kept > 0);
  CHECK(result.rounds >= 1);                     // and settled under the cap
  CHECK(result.porosity < 0.6);

  mesh::PackingOptions under_cap_only = options;  // placement under the cap alone is looser
  under_cap_only.overfill_ratio = 0.0;
  under_cap_only.fill_rounds = 2;
  const auto looser = mesh::pack_release_volume(scene.terrain, scene.detachment, scene.mask, under_cap_only);
  check_packing(scene, under_cap_only, looser);
  CHECK(looser.heap_placed == 0);
  CHECK(looser.porosity > result.porosity);
}

TEST_CASE("packing a wedge between two tilted planes", "[fast]") {
  const Scene scene = wedge_scene();
  mesh::PackingOptions options = small_balls();
  options.fill_rounds = 2;
  const mesh::PackingResult result = mesh::pack_release_volume(scene.terrain, scene.detachment, scene.mask, options);
  check_packing(scene, options, result);
}

TEST_CASE("packing is deterministic for a seed and honours the target count", "[fast]") {
  const Scene scene = pit_scene();
  mesh::PackingOptions options = small_balls();
  options.target_count = 40;
  const auto first = mesh::pack_release_volume(scene.terrain, scene.detachment, scene.mask, options);
  const auto second = mesh::pack_release_volume(scene.terrain, scene.detachment, scene.mask, options);
  std::cout << first.summary << '\n';
  REQUIRE(first.ball_count == 40);
  CHECK(first.target_met);
  CHECK(first.rounds == 1);
  CHECK(first.settled);
  REQUIRE(second.ball_count == 40);
  for (std::size_t i = 0; i < first.balls.size(); ++i) {
    CHECK(first.balls[i].position == second.balls[i].position);
    CHECK(first.balls[i].radius == second.balls[i].radius);
  }
  CHECK(first.settling_steps == second.settling_steps);
  check_packing(scene, options, first);

  options.seed = 8;
  const auto other = mesh::pack_release_volume(scene.terrain, scene.detachment, scene.mask, options);
  CHECK(other.balls.front().position != first.balls.front().position);
}

TEST_CASE("packing explicit radii and a radius distribution", "[fast]") {
  const Scene scene = pit_scene();
  mesh::PackingOptions options = small_balls();
  options.radii = {1.0, 1.2, 0.9, 1.1, 1.0, 0.95};
  auto result = mesh::pack_release_volume(scene.terrain, scene.detachment, scene.mask, options);
  REQUIRE(result.ball_count == 6);
  std::vector<double> radii;
  for (const auto& ball : result.balls) radii.push_back(ball.radius);
  CHECK(radii == std::vector<double>{1.2, 1.1, 1.0, 1.0, 0.95, 0.9});  // largest first
  check_mass(scene, options, result);

  options.radii.clear();
  options.target_count = 30;
  options.radius_quantile = [](double u) { return 0.8 + 0.4 * u * u; };  // skewed to small balls
  result = mesh::pack_release_volume(scene.terrain, scene.detachment, scene.mask, options);
  REQUIRE(result.ball_count == 30);
  check_packing(scene, options, result);
}

TEST_CASE("packing rejects bad options with a clear message", "[fast]") {
  const Scene scene = pit_scene();
  const auto pack = [&](const mesh::PackingOptions& options, const std::vector<std::uint8_t>& mask) {
    return mesh::pack_release_volume(scene.terrain, scene.detachment, mask, options);
  };
  mesh::PackingOptions options = small_balls();
  options.minimum_radius = 1.5;
  REQUIRE_THROWS_AS(pack(options, scene.mask), std::invalid_argument);
  REQUIRE_THROWS_WITH(pack(options, scene.mask), ContainsSubstring("must not exceed r_max"));
  options = small_balls();
  options.minimum_radius = 0.0;
  REQUIRE_THROWS_WITH(pack(options, scene.mask), ContainsSubstring("r_min = 0 m must be > 0"));
  options = small_balls();
  options.radii = {1.0, -0.5};
  REQUIRE_THROWS_WITH(pack(options, scene.mask), ContainsSubstring("must be > 0"));
  REQUIRE_THROWS_WITH(pack(small_balls(), std::vector<std::uint8_t>(scene.mask.size(), 0)),
                      ContainsSubstring("release mask selects no cell"));
  REQUIRE_THROWS_WITH(pack(small_balls(), std::vector<std::uint8_t>(3, 1)), ContainsSubstring("release mask has 3 entries"));
  options = small_balls();
  options.minimum_radius = 3.5;
  options.maximum_radius = 4.0;
  REQUIRE_THROWS_AS(pack(options, scene.mask), std::invalid_argument);
  REQUIRE_THROWS_WITH(pack(options, scene.mask), ContainsSubstring("release too thin for r_min"));
  options = small_balls();
  options.local_damping = 1.0;
  REQUIRE_THROWS_WITH(pack(options, scene.mask), ContainsSubstring("local_damping must be in [0, 1)"));
  options = small_balls();
  options.rock_density = 0.0;
  REQUIRE_THROWS_WITH(pack(options, scene.mask), ContainsSubstring("rock_density"));
}

