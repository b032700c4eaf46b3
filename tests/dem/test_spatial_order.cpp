// Spatial sorting of the balls (dem/spatial_order.hpp, SimulationSettings::
// sort_interval): the Morton key interleaves the cell bits (exact values);
// the order is a permutation that puts neighbours next to each other (mean
// distance between balls adjacent in memory against the lattice spacing);
// and a run whose balls are re-sorted at every rebuild is the same run: the
// contact histories, wall contacts, sleepers, bonds and removals follow their
// balls, so trajectories by id agree with the unsorted run to rounding, and
// the energy ledger with it. (Checkpoints of a sorted run:
// test_checkpoint_state.cpp.)
#include "dem/spatial_order.hpp"
#include "test_bonds_support.hpp"
#include "test_gate_scene.hpp"

#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

constexpr double radius = 0.1;  // m, the bonded block's balls

double mean_step(const Particles& p, const std::vector<std::int32_t>& order) {
  double sum = 0.0;
  for (std::size_t k = 1; k < order.size(); ++k)
    sum += (p.position[static_cast<std::size_t>(order[k])] - p.position[static_cast<std::size_t>(order[k - 1])]).norm();
  return sum / static_cast<double>(order.size() - 1);
}

std::map<std::int64_t, Vector3> positions_by_id(const Simulation& simulation) {
  std::map<std::int64_t, Vector3> positions;
  const Particles& p = simulation.particles();
  for (std::size_t i = 0; i < p.size(); ++i) positions[p.id[i]] = p.position[i];
  return positions;
}

std::size_t balls_moved_in_memory(const Simulation& simulation) {
  const Particles& p = simulation.particles();
  std::size_t moved = 0;
  for (std::size_t i = 0; i < p.size(); ++i) moved += p.id[i] != static_cast<std::int64_t>(i);
  return moved;
}

// Largest distance between the same ball's positions in two runs, m; both must hold the same balls.
double largest_difference(const Simulation& a, const Simulation& b) {
  const auto pa = positions_by_id(a), pb = positions_by_id(b);
  REQUIRE(pa.size() == pb.size());
  double largest = 0.0;
  for (const auto& [id, position] : pa) {
    REQUIRE(pb.count(id) == 1);
    largest = std::max(largest, (position - pb.at(id)).norm());
  }
  return largest;
}

}  // namespace

TEST_CASE("Morton keys interleave the bits of the cell coordinates, x lowest", "[fast][sort]") {
  CHECK(morton_key(0, 0, 0) == 0);
  CHECK(morton_key(1, 0, 0) == 1);
  CHECK(morton_key(0, 1, 0) == 2);
  CHECK(morton_key(0, 0, 1) == 4);
  CHECK(morton_key(3, 0, 0) == 0b1001);
  CHECK(morton_key(5, 3, 6) == 0b101'110'011);  // x = 101, y = 011, z = 110: bit k of x, y, z at 3k, 3k + 1, 3k + 2
  constexpr std::uint32_t largest = (1u << 21) - 1;
  CHECK(morton_key(largest, largest, largest) == (std::uint64_t{1} << 63) - 1);
  CHECK(morton_key(largest, 0, 0) == 0x1249249249249249ULL);
}

TEST_CASE("the spatial order is a permutation that puts neighbours next to each other in memory", "[fast][sort]") {
  // A 16^3 lattice of spacing 1 m, added in random order.
  std::vector<Vector3> sites;
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j < 16; ++j)
      for (int k = 0; k < 16; ++k) sites.emplace_back(i, j, k);
  std::mt19937_64 random(11);
  std::shuffle(sites.begin(), sites.end(), random);
  Particles particles;
  for (const Vector3& site : sites) particles.add(ball(site, 0.4));
  std::vector<std::int32_t> as_added(particles.size());
  std::iota(as_added.begin(), as_added.end(), 0);

  const std::vector<std::int32_t> order = spatial_order(particles, 1.0);
  std::vector<std::int32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  CHECK(sorted == as_added);  // each ball once
  const double before = mean_step(particles, as_added), after = mean_step(particles, order);
  INFO("mean distance between balls adjacent in memory: " << before << " m as added, " << after << " m sorted");
  // Random order: about the mean distance of two points in the 15 m cube (~10 m). The Morton curve
  // steps to a lattice neighbour most of the time and jumps across a block boundary now and then.
  CHECK(before > 8.0);
  CHECK(after < 1.6);
  // The order is a function of the positions only: the same balls in another order sort the same.
  Particles reversed;
  for (std::size_t i = particles.size(); i-- > 0;) reversed.add(ball(particles.position[i], 0.4));
  const std::vector<std::int32_t> reversed_order = spatial_order(reversed, 1.0);
  for (std::size_t k = 0; k < order.size(); ++k)
    CHECK(reversed.position[static_cast<std::size_t>(reversed_order[k])] == particles.position[static_cast<std::size_t>(order[k])]);
  CHECK_THROWS(spatial_order(particles, 0.0));
}

TEST_CASE("a run re-sorted at every rebuild follows the unsorted run (trajectories by id within 1e-9 m)", "[fast][sort]") {
  // Contacts with the mesh floor and between balls (shear springs carry history), rolling resistance,
  // a wall removed at 0.3 s and balls leaving the domain: all of it must follow the balls through the
  // permutations. 0.5 s, before the granular flow's chaos amplifies rounding (measured: 1.5e-14 m).
  ThreadCountGuard guard;
  omp_set_num_threads(1);
  Simulation unsorted = gate_scene(true, 0);
  Simulation sorted = gate_scene(true, 1);
  const auto steps = static_cast<std::uint64_t>(std::llround(0.5 / unsorted.time_step()));
  double worst = 0.0;
  for (std::uint64_t s = 0; s < steps; s += 100) {
    unsorted.run_steps(100);
    sorted.run_steps(100);
    worst = std::max(worst, largest_difference(unsorted, sorted));
  }
  INFO("largest position difference " << worst << " m over " << steps << " steps, "
                                      << sorted.neighbour_search().rebuild_count() << " rebuilds");
  REQUIRE(balls_moved_in_memory(sorted) > sorted.particles().size() / 2);  // the sort did reorder them
  REQUIRE(sorted.neighbour_search().rebuild_count() > 20);
  REQUIRE_FALSE(sorted.removed_balls().empty());
  CHECK(sorted.removed_balls().size() == unsorted.removed_balls().size());
  CHECK(worst < 1e-9);
  const EnergyReport a = unsorted.energy(), b = sorted.energy();
  CHECK(std::abs(a.total() - b.total()) < 1e-9 * std::abs(a.total()));
  CHECK(std::abs(a.dissipated.at("slip") - b.dissipated.at("slip")) < 1e-9 * std::abs(a.total()));
}

TEST_CASE("sleepers and bonds follow their balls through the spatial sort", "[fast][sort]") {
  ThreadCountGuard guard;
  omp_set_num_threads(1);
  SECTION("sleeping") {
    // 64 balls dropped on a floor from three heights fall asleep; the same balls sleep in the sorted
    // run, and their positions agree to rounding (a sleeper's flag left behind by the sort would not).
    Particles particles;
    for (int i = 0; i < 8; ++i)
      for (int j = 0; j < 8; ++j) particles.add(ball(Vector3(0.25 * i + 0.01 * j, 0.25 * j, 0.1 + 0.3 * ((i + j) % 3)), 0.1));
    ContactSetup setup = linear_setup(1e5, 0.5);
    setup.viscous_damping = true;
    for (auto* family : {&setup.ball_ball, &setup.ball_wall}) family->normal_damping_ratio = family->shear_damping_ratio = 0.3;
    const auto run = [&](std::uint32_t sort_interval) {
      SimulationSettings settings;
      settings.time_step = 2e-4;
      settings.skin = 0.02;
      settings.sleep = SleepSettings{0.01, 0.2, 0.02};
      settings.sort_interval = sort_interval;
      auto simulation = std::make_unique<Simulation>(particles, std::vector<Wall>{make_plane_wall("floor", Vector3::Zero(), Vector3::UnitZ())},
                                                     setup, effects_of(gravity()), settings);
      simulation->run_steps(10000);  // 2 s: the balls drop, bounce and rest
      return simulation;
    };
    const auto unsorted = run(0), sorted = run(1);
    const auto asleep_ids = [](const Simulation& simulation) {
      std::vector<std::int64_t> ids;
      for (std::size_t i = 0; i < simulation.particles().size(); ++i)
        if (simulation.sleep_control()->asleep()[i]) ids.push_back(simulation.particles().id[i]);
      std::sort(ids.begin(), ids.end());
      return ids;
    };
    REQUIRE(balls_moved_in_memory(*sorted) > 0);
    REQUIRE(asleep_ids(*unsorted).size() > 32);
    CHECK(asleep_ids(*sorted) == asleep_ids(*unsorted));
    CHECK(sorted->sleep_control()->sleep_count() == unsorted->sleep_control()->sleep_count());
    CHECK(largest_difference(*unsorted, *sorted) < 1e-9);
  }
  SECTION("bonds") {
    // A bonded 4 x 4 x 4 block dropped onto a floor: it lands, the bonds near the floor break. The
    // same bonds break in the sorted run (bonds name their balls by index, remapped by the sort).
    Particles particles;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 4; ++k) particles.add(ball(Vector3(2.0 * radius * i, 2.0 * radius * j, 3.0 + 2.0 * radius * k), radius));
    const auto run = [&](std::uint32_t sort_interval) {
      SimulationSettings settings;
      settings.skin = 0.1 * radius;
      settings.sort_interval = sort_interval;
      auto simulation = std::make_unique<Simulation>(particles, std::vector<Wall>{make_plane_wall("floor", Vector3::Zero(), Vector3::UnitZ())},
                                                     linear_setup(2e8), effect_list(gravity(), make_bond_effect(contact_bonds(1e8, 2e3, 2e3))), settings);
      simulation->run_steps(static_cast<std::uint64_t>(1.0 / simulation->time_step()));
      return simulation;
    };
    const auto unsorted = run(0), sorted = run(1);
    const BondEffect& a = bonds_of(*unsorted);
    const BondEffect& b = bonds_of(*sorted);
    REQUIRE(balls_moved_in_memory(*sorted) > 0);
    REQUIRE(a.intact_count() < a.bond_count());  // the landing broke some
    REQUIRE(a.intact_count() > 0);
    CHECK(b.intact_count() == a.intact_count());
    CHECK(largest_difference(*unsorted, *sorted) < 1e-6 * radius);
  }
}
