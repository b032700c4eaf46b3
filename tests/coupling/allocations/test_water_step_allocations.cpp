// "No allocation in the step" (issue 8) with the coupling's effects on: balls
// that have entered a lake and settle on its bed under buoyancy and drag
// (water_entry letting them continue, water_forces) step without allocating,
// with a spatial sort at every neighbour rebuild (which moves the water-entry
// flags with their balls). Counted with tests/support/allocation_counter.hpp,
// in an executable of its own.
#include "coupling_test_support.hpp"
#include "support/allocation_counter.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus;
using namespace talus::coupling;
using namespace talus::coupling::testing;

TEST_CASE("balls settling in a lake step without allocating, the water effects and spatial sorts included", "[fast][water]") {
  SerialScope serial;
  // 400 balls of r = 0.1 m from a loose lattice (0.05 m gaps) into a box of 2.2 m, under still
  // water 1.5 m deep over a grid of 0.5 m cells wet everywhere (the top two layers start above it).
  dem::Particles balls;
  for (int k = 0; k < 400; ++k)
    balls.add(ball({0.25 * (k % 8) + 0.06 * (k / 64), 0.25 * ((k / 8) % 8), 0.3 + 0.25 * (k / 64)}, dem::Vector3::Zero(), 0.1));
  std::vector<dem::Wall> walls{dem::make_plane_wall("bed", {0, 0, 0}, {0, 0, 1}), dem::make_plane_wall("west", {-0.2, 0, 0}, {1, 0, 0}),
                               dem::make_plane_wall("east", {2.0, 0, 0}, {-1, 0, 0}), dem::make_plane_wall("south", {0, -0.2, 0}, {0, 1, 0}),
                               dem::make_plane_wall("north", {0, 2.0, 0}, {0, -1, 0})};
  const auto lake = water_body(1.5, 6, 6, 0.5, -0.5, 2.5);
  auto record = std::make_shared<WaterEntryRecord>();
  dem::ContactSetup setup;
  setup.viscous_damping = true;
  for (auto* family : {&setup.ball_ball, &setup.ball_wall}) {
    family->normal_stiffness = family->shear_stiffness = 1e6;  // N/m
    family->friction = 0.5;
    family->normal_damping_ratio = family->shear_damping_ratio = 0.3;
  }
  dem::SimulationSettings settings;
  settings.skin = 0.02;  // m
  settings.sort_interval = 1;
  dem::Simulation sim(std::move(balls), std::move(walls), setup,
                      effects(gravity(), water_entry(lake, record, EntryRule::centre, false), water_forces(lake, 0.47)), settings);
  const auto step_to = [&](double end) {
    for (std::uint64_t s = 0; sim.time() < end; ++s) sim.step(s % 100 == 0);
  };
  step_to(1.5);  // every ball has entered the water (the top layer, 1.8 m up, falls past the level first)
  REQUIRE(record->events.size() == 400);
  const std::uint64_t rebuilds_before = sim.neighbour_search().rebuild_count();
  talus::test::start_counting_allocations();
  step_to(2.5);
  const std::size_t allocations = talus::test::stop_counting_allocations();
  const std::uint64_t rebuilds = sim.neighbour_search().rebuild_count() - rebuilds_before;
  INFO(rebuilds << " rebuilds, each with a spatial sort");
  CHECK(rebuilds >= 3);
  CHECK(allocations == 0);
  CHECK(record->events.size() == 400);  // no ball entered twice
}
