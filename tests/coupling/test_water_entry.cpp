// Water entry against analytic free fall and against conservation: a ball
// dropped at a known speed enters at the analytic time, in the right cell and
// interval, with the right momentum; many colliding balls give gridded sums
// equal to the event sums equal to what the engine removed.
#include "coupling/entry_source.hpp"
#include "coupling_test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>

using namespace talus;
using namespace talus::coupling;
using namespace talus::coupling::testing;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double g = 9.81;  // m/s²

// First time t > 0 with z0 + vz t - g t²/2 = level (vz may be negative).
double crossing_time(double z0, double vz, double level) { return (vz + std::sqrt(vz * vz + 2.0 * g * (z0 - level))) / g; }

}  // namespace

TEST_CASE("a ball dropped into water enters at the analytic time, in the right cell and interval, with the right momentum",
          "[fast][water_entry]") {
  SerialScope serial;
  const double level = 2.0, radius = 0.5, interval = 0.5;                           // m, m, s
  const auto body = water_body(level, 10, 10, 10.0, 1000.0, 2100.0, 2);               // columns 0, 1 dry
  const dem::Vector3 start(1042.0, 2057.0, 22.0), velocity(3.0, -2.0, -4.0);          // m, m/s
  const bool lowest = GENERATE(false, true);
  auto record = std::make_shared<WaterEntryRecord>();
  dem::Particles balls;
  balls.add(ball(start, velocity, radius));
  balls.add(ball({1005.0, 2050.0, 22.0}, velocity, radius));  // over a dry cell: never enters
  dem::SimulationSettings settings;
  settings.time_step = 1e-3;  // s
  dem::Simulation sim(std::move(balls), {}, dem::ContactSetup{},
                      effects(gravity(), water_entry(body, record, lowest ? EntryRule::lowest_point : EntryRule::centre)), settings);
  const double mass = sim.particles().mass[0], energy_start = sim.energy().total();
  while (sim.time() < 2.5) sim.step();

  // Velocity Verlet is exact for free fall at the step times, so the entry is
  // seen at the end of the first step at or after the analytic crossing.
  const double t_cross = crossing_time(start.z(), velocity.z(), lowest ? level + radius : level);
  REQUIRE(record->events.size() == 1);
  const WaterEntryEvent& event = record->events[0];
  CHECK(event.id == 0);
  CHECK(event.time >= t_cross - 1e-9);
  CHECK(event.time < t_cross + settings.time_step + 1e-9);
  const dem::Vector3 analytic = start + velocity * event.time + 0.5 * event.time * event.time * dem::Vector3(0, 0, -g);
  CHECK((event.position - analytic).norm() < 1e-9);
  CHECK_THAT(event.mass, WithinRel(rock_density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius, 1e-12));
  CHECK_THAT(event.volume, WithinRel(event.mass / rock_density, 1e-15));

  // The cell and interval of the analytic crossing point (its margins to cell
  // edges, > 3 m, and to interval ends, > 0.12 s, are far above one step of 1 ms).
  const double x = start.x() + velocity.x() * t_cross, y = start.y() + velocity.y() * t_cross;
  const int column = static_cast<int>(std::floor((x - 1000.0) / 10.0)), row = static_cast<int>(std::floor((2100.0 - y) / 10.0));
  const auto k = static_cast<std::size_t>(std::floor(t_cross / interval));
  const EntrySource source = grid_entries(record->events, source_grid(*body, 0.0), interval, sim.time());
  REQUIRE(source.grid.origin_x == 1020.0);  // the wet columns start at column 2
  const int source_column = column - 2;
  const std::size_t at = source.index(k, source_column, row);
  CHECK_THAT(source.mass[at], WithinRel(mass, 1e-15));
  double elsewhere = 0.0;
  for (std::size_t i = 0; i < source.mass.size(); ++i) elsewhere += i == at ? 0.0 : source.mass[i];
  CHECK(elsewhere == 0.0);
  // Momentum m v at entry: horizontal exactly m v0, vertical m (vz - g t) to within m g dt.
  CHECK_THAT(source.momentum_x[at], WithinRel(mass * velocity.x(), 1e-12));
  CHECK_THAT(source.momentum_y[at], WithinRel(mass * velocity.y(), 1e-12));
  CHECK_THAT(source.momentum_z[at], WithinAbs(mass * (velocity.z() - g * t_cross), mass * g * settings.time_step));

  // Removed at once by the engine, recorded with the event's state and the reason "water".
  REQUIRE(sim.removed_balls().size() == 1);
  const dem::RemovedBall& removed = sim.removed_balls()[0];
  CHECK(removed.reason == "water");
  CHECK(removed.time == event.time);
  CHECK(removed.position == event.position);
  CHECK(removed.velocity == event.velocity);
  CHECK(removed.mass == event.mass);
  REQUIRE(sim.particles().size() == 1);
  CHECK(sim.particles().id[0] == 1);
  CHECK(sim.particles().position[0].z() < level - 5.0);  // the dry-cell ball fell below the level unrecorded
  // Free fall is exact, so the ledger (kinetic + potential + what the removed ball carried away) holds to rounding.
  CHECK_THAT(sim.energy().total(), WithinRel(energy_start, 1e-12));
}

TEST_CASE("gridded entered mass and momentum equal the event sums equal the mass the engine removed", "[fast][water_entry]") {
  // 150 balls over a water body whose two western columns are dry, thrown
  // with random velocities so that they collide; a floor catches the rest.
  const auto body = water_body(0.0, 6, 5, 4.0, 0.0, 20.0, 2);
  auto record = std::make_shared<WaterEntryRecord>();
  std::mt19937 random(7);
  std::uniform_real_distribution<double> speed(-3.0, 3.0);
  dem::Particles balls;
  for (int i = 0; i < 150; ++i) {
    const dem::Vector3 position(1.0 + (i % 10) * 2.2, 1.0 + ((i / 10) % 5) * 3.6, 3.0 + (i / 50) * 1.3);
    balls.add(ball(position, {speed(random), speed(random), speed(random)}, 0.4 + 0.05 * (i % 3)));
  }
  std::vector<dem::Wall> walls;
  walls.push_back(dem::make_plane_wall("floor", {0.0, 0.0, -3.0}, {0.0, 0.0, 1.0}));
  dem::SimulationSettings settings;
  settings.domain = dem::Box{{-20.0, -20.0, -10.0}, {50.0, 50.0, 50.0}};
  dem::Simulation sim(std::move(balls), std::move(walls), dem::ContactSetup{}, effects(gravity(), water_entry(body, record)), settings);
  sim.step(true);
  const double energy_start = sim.energy().total();
  while (sim.time() < 2.5) sim.step();
  sim.step(true);

  double event_mass = 0.0, removed_mass = 0.0;
  dem::Vector3 event_momentum = dem::Vector3::Zero();
  std::set<std::int64_t> event_ids, removed_ids;
  for (const auto& e : record->events) {
    event_mass += e.mass;
    event_momentum += e.mass * e.velocity;
    event_ids.insert(e.id);
    CHECK(body->covers(e.position.x(), e.position.y()));
    CHECK(e.position.z() <= 0.0);
  }
  for (const auto& r : sim.removed_balls())
    if (r.reason == "water") {
      removed_mass += r.mass;
      removed_ids.insert(r.id);
    }
  REQUIRE(record->events.size() > 50);  // most balls are thrown over the wet columns
  CHECK(event_ids.size() == record->events.size());  // each ball enters once
  CHECK(event_ids == removed_ids);
  CHECK_THAT(removed_mass, WithinRel(event_mass, 1e-14));

  for (const double cell_size : {0.0, 3.0, 7.5}) {
    const EntrySource source = grid_entries(record->events, source_grid(*body, cell_size), 0.25, sim.time());
    double grid_mass = 0.0, interval_mass = 0.0;
    dem::Vector3 grid_momentum = dem::Vector3::Zero();
    for (std::size_t i = 0; i < source.mass.size(); ++i) {
      grid_mass += source.mass[i];
      grid_momentum += dem::Vector3(source.momentum_x[i], source.momentum_y[i], source.momentum_z[i]);
    }
    for (const double m : source.interval_mass) interval_mass += m;
    CHECK_THAT(grid_mass, WithinRel(event_mass, 1e-12));
    CHECK_THAT(interval_mass, WithinRel(event_mass, 1e-12));
    CHECK((grid_momentum - event_momentum).norm() <= 1e-12 * event_mass * 10.0);
  }
  // The energy ledger counts what the removed balls carried away: the total
  // stays to the contacts' integration error at dt = 0.2 of the critical step
  // (measured 4.2e-4 of the start; 1e-3 allowed).
  CHECK_THAT(sim.energy().total(), WithinAbs(energy_start, 1e-3 * std::abs(energy_start)));
}

TEST_CASE("water_entry and water_forces are registry entries, constructed only when asked for", "[fast][water_entry]") {
  register_coupling_effects();
  const auto names = dem::effect_names();
  CHECK(std::count(names.begin(), names.end(), "water_entry") == 1);
  CHECK(std::count(names.begin(), names.end(), "water_forces") == 1);
  const long entries = dem::effect_construction_count("water_entry"), forces = dem::effect_construction_count("water_forces");
  const auto body = water_body(0.0, 2, 2, 1.0, 0.0, 2.0);
  auto effect = water_entry(body, std::make_shared<WaterEntryRecord>());
  CHECK(effect->hooks() == dem::hook_after_step);
  CHECK(dem::effect_construction_count("water_entry") == entries + 1);
  CHECK(dem::effect_construction_count("water_forces") == forces);
  CHECK_THROWS_WITH(dem::make_effect("water_entry", dem::EffectParameters{}), Catch::Matchers::ContainsSubstring("settings"));
  CHECK_THROWS_WITH(dem::register_effect({"water_entry", "", nullptr}), Catch::Matchers::ContainsSubstring("already registered"));
}

TEST_CASE("a source grid too large to hold is refused naming the keys that shrink it", "[fast][water_entry]") {
  const auto body = water_body(0.0, 4000, 2000, 1.0, 0.0, 2000.0);  // 8e6 wet cells of 1 m
  const auto grid = source_grid(*body, 0.0);
  CHECK(grid.cell_count() == 8000000);
  CHECK_NOTHROW(check_source_size(grid, 10.0, 10.0));  // 1 interval (+1 for the run's last step): 1.6e7 values
  CHECK_THROWS_WITH(check_source_size(grid, 1.0, 60.0), Catch::Matchers::ContainsSubstring("raise effects.water.cell_size"));
  CHECK_NOTHROW(check_source_size(source_grid(*body, 10.0), 1.0, 60.0));  // 80000 cells x 61
}
