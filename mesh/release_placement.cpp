// Random sequential placement of the release's balls (see release_placement.hpp).
#include "mesh/release_placement.hpp"

#include "mesh/release_geometry.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

namespace talus::mesh::detail {

using dem::Vector3;

double unit_random(std::mt19937_64& generator) { return static_cast<double>(generator() >> 11) * 0x1.0p-53; }

double draw_radius(const PackingOptions& options, std::mt19937_64& generator) {
  const double u = unit_random(generator);
  if (!options.radius_quantile) return options.minimum_radius + u * (options.maximum_radius - options.minimum_radius);
  const double radius = options.radius_quantile(u);
  if (!(radius >= options.minimum_radius && radius <= options.maximum_radius))
    throw std::invalid_argument(fmt::format("pack_release_volume: radius_quantile gave {} m, outside [r_min, r_max] = [{}, {}] m",
                                            radius, options.minimum_radius, options.maximum_radius));
  return radius;
}

PackingState initial_state(const PackingOptions& options, std::mt19937_64& generator) {
  PackingState state;
  state.pending = options.radii;
  if (state.pending.empty()) {
    for (std::int64_t k = 0; k < options.target_count; ++k) state.pending.push_back(draw_radius(options, generator));
    state.unlimited = options.target_count == 0;
    state.minimum_radius = options.minimum_radius;
    state.maximum_radius = options.maximum_radius;
  } else {
    state.minimum_radius = *std::min_element(state.pending.begin(), state.pending.end());
    state.maximum_radius = *std::max_element(state.pending.begin(), state.pending.end());
  }
  // Placed from the back: largest first means ascending order here.
  if (options.largest_first) std::stable_sort(state.pending.begin(), state.pending.end());
  else std::reverse(state.pending.begin(), state.pending.end());
  return state;
}

namespace {

// A candidate centre: a release cell drawn with probability proportional to its volume,
// then a point uniform in its square and uniform between the surfaces there.
Vector3 draw_candidate(const ReleaseVolume& release, std::mt19937_64& generator) {
  const double target = unit_random(generator) * release.volume;
  const auto found = std::upper_bound(release.cumulative_volume.begin(), release.cumulative_volume.end(), target);
  const auto slot = std::min<std::size_t>(static_cast<std::size_t>(found - release.cumulative_volume.begin()),
                                          release.cells.size() - 1);
  const auto cell = static_cast<std::size_t>(release.cells[slot]);
  const dem::HeightGrid& grid = *release.upper;
  const int column = static_cast<int>(cell % static_cast<std::size_t>(grid.width));
  const int row = static_cast<int>(cell / static_cast<std::size_t>(grid.width));
  const double x = grid.origin_x + (column + unit_random(generator)) * grid.dx;
  const double y = grid.origin_y - (row + unit_random(generator)) * grid.dy;
  const double bottom = surface_height(release.lower, x, y), top = surface_height(grid, x, y);
  return {x, y, bottom + unit_random(generator) * (top - bottom)};  // NaN off the quads: rejected
}

// The ball lies over a release cell, between the surfaces, clear of both.
bool fits_between_surfaces(const ReleaseVolume& release, const Vector3& centre, double radius) {
  const std::int64_t cell = cell_at(*release.upper, centre.x(), centre.y());
  if (cell < 0 || !(*release.mask)[static_cast<std::size_t>(cell)]) return false;
  const double bottom = surface_height(release.lower, centre.x(), centre.y());
  const double top = surface_height(*release.upper, centre.x(), centre.y());
  if (!(centre.z() - radius >= bottom && centre.z() + radius <= top)) return false;  // also rejects NaN
  return distance_to_surface(release.lower, centre, radius) >= radius &&
         distance_to_surface(*release.upper, centre, radius) >= radius;
}

bool overlaps_a_ball(const BallHash& hash, const std::vector<dem::BallDefinition>& balls, const Vector3& centre,
                     double radius) {
  bool overlap = false;
  hash.for_each_near(centre, [&](std::int32_t other) {
    const auto& ball = balls[static_cast<std::size_t>(other)];
    const double reach = radius + ball.radius;
    overlap = overlap || (ball.position - centre).squaredNorm() < reach * reach;
  });
  return overlap;
}

}  // namespace

std::int64_t place_round(const ReleaseVolume& release, const PackingOptions& options, PackingState& state,
                         std::mt19937_64& generator) {
  BallHash hash(state.maximum_radius);
  for (std::size_t i = 0; i < state.balls.size(); ++i) hash.insert(static_cast<std::int32_t>(i), state.balls[i].position);
  std::int64_t placed = 0;
  while (state.unlimited || !state.pending.empty()) {
    const double radius = state.unlimited ? draw_radius(options, generator) : state.pending.back();
    bool accepted = false;
    for (std::int64_t attempt = 0; attempt < options.max_consecutive_failures && !accepted; ++attempt) {
      const Vector3 centre = draw_candidate(release, generator);
      if (!fits_between_surfaces(release, centre, radius) || overlaps_a_ball(hash, state.balls, centre, radius)) continue;
      dem::BallDefinition ball;
      ball.position = centre;
      ball.radius = radius;
      hash.insert(static_cast<std::int32_t>(state.balls.size()), centre);
      state.balls.push_back(ball);
      accepted = true;
    }
    if (!accepted) break;
    if (!state.unlimited) state.pending.pop_back();
    ++placed;
  }
  return placed;
}

}  // namespace talus::mesh::detail
