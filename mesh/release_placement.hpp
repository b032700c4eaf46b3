// Random sequential placement of the release's balls, the first stage of
// pack_release_volume (release_packing.cpp): candidate centres drawn in
// proportion to the release cells' volumes, kept when clear of both surfaces and
// of every ball placed. Internal to talus_mesh; settling and the mass check stay
// in release_packing.cpp.
#pragma once

#include "dem/height_grid.hpp"
#include "dem/particles.hpp"
#include "mesh/release_packing.hpp"

#include <cstdint>
#include <random>
#include <vector>

namespace talus::mesh::detail {

// The release volume as placement and settling see it.
struct ReleaseVolume {
  const dem::HeightGrid* upper = nullptr;  // the terrain: the cap over the release area
  dem::HeightGrid lower;                   // detachment on release cells, terrain elsewhere (closes the rim)
  const std::vector<std::uint8_t>* mask = nullptr;
  std::vector<std::int64_t> cells;         // release cells
  std::vector<double> cumulative_volume;   // m³, running sum of cell volumes over `cells`
  double volume = 0.0;                     // m³
  double maximum_thickness = 0.0;          // m
};

// Where the balls are and what remains to be placed.
struct PackingState {
  std::vector<dem::BallDefinition> balls;
  std::vector<double> pending;  // radii still to place (target count or explicit radii), next at the back
  bool unlimited = false;       // no target: draw radii until the volume is full
  double minimum_radius = 0.0, maximum_radius = 0.0;
};

// Uniform in [0, 1) from the generator's top 53 bits: independent of the library's distributions.
double unit_random(std::mt19937_64& generator);

// One radius of the options' distribution (uniform in [r_min, r_max], or the quantile function).
double draw_radius(const PackingOptions& options, std::mt19937_64& generator);

// The radii to place (the target count drawn, or the explicit radii), in placement order.
PackingState initial_state(const PackingOptions& options, std::mt19937_64& generator);

// Random sequential placement until the pending radii are placed, or a radius
// fails max_consecutive_failures candidates in a row. Returns the balls placed.
std::int64_t place_round(const ReleaseVolume& release, const PackingOptions& options, PackingState& state,
                         std::mt19937_64& generator);

}  // namespace talus::mesh::detail
