// Helpers of the coupling tests: a water body on a small regular grid (no
// GDAL), balls, gravity, and a Simulation with the water-entry effects.
#pragma once

#include "coupling/water_body.hpp"
#include "coupling/water_entry.hpp"
#include "dem/simulation.hpp"
#include "dem/walls.hpp"

#include <omp.h>

#include <memory>
#include <vector>

namespace talus::coupling::testing {

inline constexpr double rock_density = 2650.0;  // kg/m³
inline const dem::Vector3 earth_gravity{0.0, 0.0, -9.81};  // m/s²

// Still water at `level` over a grid of `columns` x `rows` cells of `cell` m,
// north-west corner at (west, north); columns below `first_wet_column` are dry.
inline std::shared_ptr<WaterBody> water_body(double level, int columns, int rows, double cell, double west, double north,
                                             int first_wet_column = 0) {
  auto body = std::make_shared<WaterBody>();
  body->level = level;
  body->grid.origin_x = west;
  body->grid.origin_y = north;
  body->grid.dx = body->grid.dy = cell;
  body->grid.width = columns;
  body->grid.height = rows;
  body->wet.assign(body->grid.cell_count(), 0);
  for (int row = 0; row < rows; ++row)
    for (int column = first_wet_column; column < columns; ++column) body->wet[body->grid.index(column, row)] = 1;
  return body;
}

inline dem::BallDefinition ball(const dem::Vector3& position, const dem::Vector3& velocity, double radius,
                                double density = rock_density) {
  dem::BallDefinition b;
  b.position = position;
  b.velocity = velocity;
  b.radius = radius;
  b.density = density;
  return b;
}

inline std::unique_ptr<dem::Effect> gravity() {
  dem::EffectParameters g;
  g.vectors["acceleration"] = earth_gravity;
  return dem::make_effect("gravity", g);
}

// Through the registry, as the pipeline builds them (counted).
inline std::unique_ptr<dem::Effect> water_entry(std::shared_ptr<const WaterBody> body, std::shared_ptr<WaterEntryRecord> record,
                                                EntryRule rule = EntryRule::centre, bool remove = true,
                                                std::vector<double> densities = {rock_density}) {
  register_coupling_effects();
  dem::EffectParameters parameters;
  parameters.objects["settings"] = WaterEntrySettings{std::move(body), rule, remove, std::move(densities), std::move(record)};
  return dem::make_effect("water_entry", parameters);
}

inline std::unique_ptr<dem::Effect> water_forces(std::shared_ptr<const WaterBody> body, double drag_coefficient,
                                                 std::vector<double> densities = {rock_density}, double water_density = 1000.0) {
  register_coupling_effects();
  dem::EffectParameters parameters;
  parameters.objects["settings"] = WaterForcesSettings{std::move(body), std::move(densities), water_density, drag_coefficient, earth_gravity};
  return dem::make_effect("water_forces", parameters);
}

template <class... Effects>
std::vector<std::unique_ptr<dem::Effect>> effects(Effects... list) {
  std::vector<std::unique_ptr<dem::Effect>> out;
  (out.push_back(std::move(list)), ...);
  return out;
}

// One thread for one-ball scenes (see tests/dem/test_verification_common.hpp); restores the count.
class SerialScope {
 public:
  SerialScope() : saved_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~SerialScope() { omp_set_num_threads(saved_); }
  SerialScope(const SerialScope&) = delete;
  SerialScope& operator=(const SerialScope&) = delete;

 private:
  int saved_;
};

}  // namespace talus::coupling::testing
