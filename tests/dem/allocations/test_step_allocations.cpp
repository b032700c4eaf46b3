// "No allocation in the step" (issue 8): once a scene's lists have grown to
// their working size, stepping allocates no memory: neighbour rebuilds,
// spatial sorts, sleeping and waking and the energy measurement included.
// Counted with tests/support/allocation_counter.hpp (an executable of its own).
#include "dem/test_hard_support.hpp"
#include "support/allocation_counter.hpp"

#include "dem/bonds.hpp"
#include "dem/contact_model.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

// 400 balls of r = 0.1 m dropped from a loose lattice (0.05 m gaps, 64 a layer) into a box of
// four planes and a mesh floor, with viscous and local damping, on the linear law: they settle
// into a heap (and, with `sleeping`, fall asleep).
Simulation heap_scene(std::uint32_t sort_interval, bool sleeping) {
  Particles particles;
  for (int k = 0; k < 400; ++k)
    particles.add(ball({0.25 * (k % 8) + 0.06 * (k / 64), 0.25 * ((k / 8) % 8), 0.3 + 0.25 * (k / 64)}, 0.1));
  Placement under_the_box;
  under_the_box.translation = Vector3(-0.3, -0.3, 0.0);
  std::vector<Wall> walls;
  walls.push_back(make_mesh_wall("floor", mixed_diagonal_grid(8, 8, 0.3, 7, under_the_box)));
  walls.push_back(make_plane_wall("west", {-0.2, 0, 0}, {1, 0, 0}));
  walls.push_back(make_plane_wall("east", {2.0, 0, 0}, {-1, 0, 0}));
  walls.push_back(make_plane_wall("south", {0, -0.2, 0}, {0, 1, 0}));
  walls.push_back(make_plane_wall("north", {0, 2.0, 0}, {0, -1, 0}));
  ContactSetup setup = linear_setup(1e6, 0.5);
  setup.viscous_damping = true;
  for (auto* family : {&setup.ball_ball, &setup.ball_wall}) family->normal_damping_ratio = family->shear_damping_ratio = 0.3;
  SimulationSettings settings;
  settings.skin = 0.02;
  settings.sort_interval = sort_interval;
  if (sleeping) settings.sleep = SleepSettings{};
  return Simulation(std::move(particles), std::move(walls), setup, effects_of(gravity(), local_damping(0.1)), settings);
}

// A gas: per_side^3 balls of r = 0.1 m on a lattice of 0.35 m, thrown in random directions at
// 1 m/s (fixed seed) without gravity, in a closed box of five planes and a mesh floor. Its pair
// and contact counts fluctuate about steady values, so after a warm-up its lists have their
// working size. With `bonded_row`, a row of four touching balls between the lattice's layers
// (ids from per_side^3 on), which bonds hold together.
struct GasScene {
  Particles balls;
  std::vector<Wall> walls;
};

GasScene gas_scene(int per_side, bool bonded_row) {
  constexpr double spacing = 0.35, radius = 0.1;  // m
  const double side = spacing * per_side;         // m
  GasScene scene;
  std::mt19937 random(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  const auto random_velocity = [&] { return Vector3(normal(random), normal(random), normal(random)).normalized(); };  // m/s
  for (int k = 0; k < per_side * per_side * per_side; ++k) {
    const Vector3 site(k % per_side, (k / per_side) % per_side, k / (per_side * per_side));
    scene.balls.add(ball(spacing * (site.array() + 0.5).matrix(), radius, random_velocity()));
  }
  for (int k = 0; bonded_row && k < 4; ++k)  // 0.25 m from the nearest lattice balls
    scene.balls.add(ball({0.2 + 2.0 * radius * k, spacing, spacing}, radius, Vector3(0.5, 0.3, 0.2)));
  scene.walls.push_back(make_mesh_wall("floor", mixed_diagonal_grid(per_side, per_side, spacing, 7)));
  scene.walls.push_back(make_plane_wall("west", {0, 0, 0}, {1, 0, 0}));
  scene.walls.push_back(make_plane_wall("east", {side, 0, 0}, {-1, 0, 0}));
  scene.walls.push_back(make_plane_wall("south", {0, 0, 0}, {0, 1, 0}));
  scene.walls.push_back(make_plane_wall("north", {0, side, 0}, {0, -1, 0}));
  scene.walls.push_back(make_plane_wall("ceiling", {0, 0, side}, {0, 0, -1}));
  return scene;
}

// The gas of 7^3 balls and the bonded row on a registered contact law, with local damping,
// rolling resistance, and the balls sorted at every rebuild.
Simulation bonded_gas_on_law(const ContactModelEntry& entry) {
  ContactSetup setup = linear_setup(1e6, 0.5);
  setup.normal_law = entry.normal_law;
  setup.tangential_law = entry.tangential_law;
  setup.viscous_damping = entry.viscous_damping;
  setup.rolling_spring = entry.rolling_spring;
  for (auto* family : {&setup.ball_ball, &setup.ball_wall}) {
    family->normal_damping_ratio = family->shear_damping_ratio = 0.3;
    family->youngs_modulus = 2e8;  // Pa (Hertz laws)
    family->rolling_friction = 0.1;
  }
  BondSettings bonds;
  bonds.law = "parallel";
  bonds.normal_stiffness = bonds.shear_stiffness = 2e7;  // Pa/m: 6e5 N/m over the bond's disc
  bonds.tensile_strength = bonds.shear_strength = 1e9;   // Pa: never breaks here
  EffectParameters rolling;
  rolling.numbers["sag"] = 0.002;  // m
  std::vector<std::unique_ptr<Effect>> effects = effects_of(local_damping(0.05));
  effects.push_back(make_effect("rolling_resistance", rolling));
  effects.push_back(make_bond_effect(bonds));
  SimulationSettings settings;
  settings.skin = 0.02;
  settings.sort_interval = 1;
  GasScene scene = gas_scene(7, true);
  return Simulation(std::move(scene.balls), std::move(scene.walls), setup, std::move(effects), settings);
}

std::size_t intact_bonds(const Simulation& sim) {
  const auto* bonds = dynamic_cast<const BondEffect*>(sim.find_effect("bonds"));
  return bonds ? bonds->intact_count() : 0;
}

// Steps to `end` s of simulated time, measuring the energy at every 100th step.
void step_to(Simulation& sim, double end) {
  for (std::uint64_t s = 0; sim.time() < end; ++s) sim.step(s % 100 == 0);
}

// The allocations of the steps to `end` s; `rebuilds`: the neighbour rebuilds among them.
std::size_t count_allocations(Simulation& sim, double end, std::uint64_t& rebuilds) {
  const std::uint64_t rebuilds_before = sim.neighbour_search().rebuild_count();
  talus::test::start_counting_allocations();
  step_to(sim, end);
  const std::size_t allocations = talus::test::stop_counting_allocations();
  rebuilds = sim.neighbour_search().rebuild_count() - rebuilds_before;
  return allocations;
}

}  // namespace

TEST_CASE("a settling heap's steps allocate nothing once its lists have grown, rebuilds, sorts and sleep included",
          "[fast][hard]") {
  ThreadCountGuard guard;
  omp_set_num_threads(1);
  // Never sorted and awake; sorted at every rebuild and sleeping (the gases below sort without sleep).
  for (const auto& [sort_interval, sleeping] : {std::pair{0u, false}, std::pair{1u, true}}) {
    Simulation sim = heap_scene(sort_interval, sleeping);
    step_to(sim, 1.25);  // the fall and the first impacts: the lists grow
    std::uint64_t rebuilds = 0;
    const std::size_t allocations = count_allocations(sim, 2.1, rebuilds);  // the heap settles (and sleeps)
    INFO("sort interval " << sort_interval << (sleeping ? ", sleeping" : "") << ": " << rebuilds << " rebuilds");
    CHECK(rebuilds >= 3);
    CHECK(allocations == 0);
  }
}

TEST_CASE("every registered contact law's steps allocate nothing, with bonds, rolling resistance and sorting",
          "[fast][hard]") {
  ThreadCountGuard guard;
  omp_set_num_threads(1);
  for (const ContactModelEntry& entry : contact_model_registry()) {
    Simulation sim = bonded_gas_on_law(entry);
    step_to(sim, 1.0);  // the lattice mixes: the lists grow to their working size
    std::uint64_t rebuilds = 0;
    const std::size_t allocations = count_allocations(sim, 1.5, rebuilds);
    INFO(sim.contact_model().name() << ": " << rebuilds << " rebuilds");
    CHECK(rebuilds >= 3);
    CHECK(allocations == 0);
    CHECK(intact_bonds(sim) == 3);  // the bonded row's three bonds held throughout
  }
}

TEST_CASE("a gas of 4,096 balls allocates nothing on two threads, sorted at every rebuild", "[fast][hard]") {
  ThreadCountGuard guard;
  omp_set_num_threads(2);  // 4,096 balls and more pairs: the loops run on both threads (dem/parallel.hpp)
  GasScene scene = gas_scene(16, false);
  SimulationSettings settings;
  settings.skin = 0.02;
  settings.sort_interval = 1;
  Simulation sim(std::move(scene.balls), std::move(scene.walls), linear_setup(1e6, 0.5), effects_of(local_damping(0.05)), settings);
  step_to(sim, 0.5);
  std::uint64_t rebuilds = 0;
  const std::size_t allocations = count_allocations(sim, 0.8, rebuilds);
  INFO(rebuilds << " rebuilds");
  CHECK(rebuilds >= 3);
  CHECK(allocations == 0);
}
