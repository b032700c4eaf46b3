// On one thread the ball-ball loop takes the pair list through its two passes
// (which pairs touch, then their contact law) a block of pairs at a time
// (one_thread_pair_block in dem/composed_contact_model_loops.hpp), so that
// the second pass finds the touching balls' columns still in the cache. The
// touching pairs are evaluated in the same order as by one pass over the whole
// list, so every sum is the same and the state must be the same bit for bit:
// checked here for an odd block of 7 pairs (every boundary case many times)
// and the default block, against one pass (block 0), on a polydisperse heap
// (pairs whose second ball comes first in the columns) with the energy
// ledger measured, and on a block held by contact bonds that break (the pairs
// an intact bond carries are left out of the contacts).
#include "test_bonds_support.hpp"

#include "dem/composed_contact_model.hpp"

#include <catch2/catch_test_macros.hpp>

#include <random>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

struct PairBlockScope {  // restores the engine's block size
  std::size_t saved = one_thread_pair_block;
  ~PairBlockScope() { one_thread_pair_block = saved; }
};

// A dense polydisperse heap of 12 x 12 columns, 25 balls high, falling into a box with a triangulated floor.
Simulation polydisperse_heap() {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> radius(0.40, 0.47), jitter(-0.02, 0.02);
  Particles particles;
  for (std::size_t i = 0; i < 3600; ++i) {
    const auto layer = static_cast<double>(i / 144), a = static_cast<double>((i / 12) % 12), b = static_cast<double>(i % 12);
    particles.add(ball({0.5 + a + jitter(random), 0.5 + b + jitter(random), 0.6 + layer}, radius(random)));
  }
  std::vector<Wall> walls{make_mesh_wall("floor", mixed_diagonal_grid(8, 8, 1.5, 3)), make_plane_wall("x0", {0, 0, 0}, {1, 0, 0}),
                          make_plane_wall("x1", {12, 0, 0}, {-1, 0, 0}), make_plane_wall("y0", {0, 0, 0}, {0, 1, 0}),
                          make_plane_wall("y1", {0, 12, 0}, {0, -1, 0})};
  SimulationSettings settings;
  settings.threads = 1;
  settings.skin = 0.2;
  ContactSetup setup = linear_setup(1e7);
  setup.viscous_damping = true;
  setup.ball_ball.normal_damping_ratio = 0.2;
  return Simulation(std::move(particles), std::move(walls), setup, effects_of(gravity()), settings);
}

// 24 x 24 x 8 balls of 0.1 m on a lattice of 0.199 m (each bonded pair overlapping by 1 mm, so
// that a pair whose bond breaks is a contact at once), dropped at 2 m/s onto a floor: the bonds of
// the lowest layers break at the impact.
Simulation bonded_block() {
  Particles particles;
  for (int i = 0; i < 24; ++i)
    for (int j = 0; j < 24; ++j)
      for (int k = 0; k < 8; ++k) particles.add(ball({0.199 * i, 0.199 * j, 0.11 + 0.199 * k}, 0.1, {0.0, 0.0, -2.0}));
  std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})};
  SimulationSettings settings;
  settings.threads = 1;
  settings.skin = 0.05;
  BondSettings bonds = contact_bonds(2e7, 2e3, 2e3);
  bonds.gap_tolerance = 1e-3;
  return Simulation(std::move(particles), std::move(walls), linear_setup(2e7), effect_list(gravity(), make_bond_effect(bonds)), settings);
}

struct EndState {
  std::vector<Vector3> position, velocity, spin;
  EnergyReport energy;
  std::size_t pairs = 0, contacts = 0, bonds = 0, intact_bonds = 0;  // contacts: touching pairs summed over the steps
};

EndState run(Simulation simulation, std::size_t block, bool bonded) {
  one_thread_pair_block = block;
  for (int step = 0; step < 400; ++step) simulation.step(step % 10 == 0);  // every tenth step measures the springs' energy
  EndState end{simulation.particles().position, simulation.particles().velocity, simulation.particles().spin, simulation.energy(),
               simulation.neighbour_search().pair_count(), static_cast<std::size_t>(simulation.step_totals().ball_ball_contacts)};
  if (bonded) {
    end.bonds = bonds_of(simulation).bond_count();
    end.intact_bonds = bonds_of(simulation).intact_count();
  }
  return end;
}

}  // namespace

TEST_CASE("one thread's ball-ball pairs taken a block at a time give one pass's state bit for bit", "[fast][effects]") {
  ThreadCountGuard guard;
  PairBlockScope scope;
  for (const bool bonded : {false, true}) {
    const auto make = [bonded] { return bonded ? bonded_block() : polydisperse_heap(); };
    const EndState one_pass = run(make(), 0, bonded);
    INFO((bonded ? "bonded block" : "polydisperse heap") << ": " << one_pass.pairs << " listed pairs, " << one_pass.contacts
                                                         << " touching over the steps, " << one_pass.intact_bonds << " of " << one_pass.bonds
                                                         << " bonds intact");
    REQUIRE(one_pass.pairs > 2 * scope.saved);  // the default block splits the list
    CHECK(one_pass.contacts > 10000);
    if (bonded) {
      CHECK(one_pass.intact_bonds > 0);  // some bonds hold, some broke: both kinds of pair in the list
      CHECK(one_pass.intact_bonds < one_pass.bonds);
    }
    for (const std::size_t block : {std::size_t{7}, scope.saved}) {
      const EndState blocks = run(make(), block, bonded);
      INFO("block of " << block << " pairs");
      CHECK(blocks.position == one_pass.position);
      CHECK(blocks.velocity == one_pass.velocity);
      CHECK(blocks.spin == one_pass.spin);
      CHECK(blocks.energy.elastic == one_pass.energy.elastic);
      CHECK(blocks.energy.dissipated == one_pass.energy.dissipated);
      CHECK(blocks.contacts == one_pass.contacts);
      CHECK(blocks.intact_bonds == one_pass.intact_bonds);
    }
  }
}
