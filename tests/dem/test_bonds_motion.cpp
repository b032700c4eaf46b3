// Bonded clusters in motion: a bonded tetrahedron thrown spinning moves as
// one rigid body while its bonds hold (pair distances, spins, the parabola
// of its centre of mass) and, without damping, conserves kinetic +
// potential + elastic energy; a bonded block slides down a slope as a block
// and breaks up when it hits a barrier at the foot, its intact bond count
// never increasing.
#include "test_bonds_support.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

constexpr double radius = 0.1;

std::vector<double> pair_distances(const Particles& p) {
  std::vector<double> d;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) d.push_back((p.position[i] - p.position[j]).norm());
  return d;
}

Vector3 mass_centre(const Particles& p) {
  Vector3 sum = Vector3::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    sum += p.mass[i] * p.position[i];
    mass += p.mass[i];
  }
  return sum / mass;
}

}  // namespace

TEST_CASE("a bonded cluster thrown spinning moves rigidly and conserves energy without damping", "[fast][bonds]") {
  SerialScope serial;
  // A regular tetrahedron of touching balls (edge 2r): its inertia is isotropic, so it spins steadily about any axis.
  const double edge = 2.0 * radius;
  const std::vector<Vector3> corners = {{0, 0, 0}, {edge, 0, 0}, {0.5 * edge, std::sqrt(3.0) / 2 * edge, 0},
                                        {0.5 * edge, std::sqrt(3.0) / 6 * edge, std::sqrt(2.0 / 3.0) * edge}};
  const Vector3 centre = 0.25 * (corners[0] + corners[1] + corners[2] + corners[3]);
  const Vector3 velocity(3.0, -1.0, 4.0), spin(2.0, -3.0, 5.0), g(0, 0, -9.81);
  for (const BondSettings& settings : {contact_bonds(1e8, 1e9, 1e9), parallel_bonds(1e10, 1e12, 1e12)}) {
    Particles particles;
    for (const Vector3& corner : corners) particles.add(ball(corner + Vector3(0, 0, 10), radius, velocity + spin.cross(corner - centre), spin));
    Simulation sim(std::move(particles), {}, linear_setup(2e8), effect_list(gravity(g), make_bond_effect(settings)), SimulationSettings{});
    const BondEffect& bonds = bonds_of(sim);
    REQUIRE(bonds.bond_count() == 6);
    const std::vector<double> initial_distances = pair_distances(sim.particles());
    const Vector3 initial_centre = mass_centre(sim.particles());
    const double kinetic = sim.energy().kinetic_translation + sim.energy().kinetic_rotation, initial = sim.energy().total();
    double worst_distance = 0.0, worst_spin = 0.0, worst_energy = 0.0;
    const auto steps = static_cast<std::uint64_t>(1.0 / sim.time_step());
    for (std::uint64_t s = 0; s < steps; ++s) {
      sim.step(true);
      const std::vector<double> distances = pair_distances(sim.particles());
      for (std::size_t k = 0; k < distances.size(); ++k) worst_distance = std::max(worst_distance, std::abs(distances[k] - initial_distances[k]));
      for (const Vector3& w : sim.particles().spin) worst_spin = std::max(worst_spin, (w - spin).norm() / spin.norm());
      worst_energy = std::max(worst_energy, std::abs(sim.energy().total() - initial) / kinetic);
    }
    const double t = sim.time();
    const Vector3 expected_centre = initial_centre + velocity * t + 0.5 * g * t * t;
    INFO(settings.law << " bonds: worst distance change " << worst_distance << " m, spin " << worst_spin << ", energy " << worst_energy
                      << " of the kinetic energy");
    TALUS_REPORT("thrown spinning tetrahedron, " << settings.law << " bonds: pair distances within " << worst_distance
                                                 << " m, spins within " << worst_spin << ", energy within " << worst_energy << " KE0");
    CHECK(bonds.intact_count() == 6);
    CHECK(worst_distance < 1e-5 * edge);  // rigid: centripetal stretches are ~ m w^2 r / k ~ 1e-7 m
    // The bonds start unstretched: the centripetal load sets off a vibration of ~ m w^2 rho / k = 7e-7 m at
    // ~3000 rad/s, contact points moving at ~2e-3 m/s relative to each other: spins within that / r of w.
    CHECK(worst_spin < 5e-3);
    CHECK((mass_centre(sim.particles()) - expected_centre).norm() < 1e-9 * expected_centre.norm());  // bonds are internal forces
    CHECK(worst_energy < 1e-6);
    CHECK(sim.energy().dissipated.at("bond_breakage") == 0.0);
  }
}

TEST_CASE("a bonded block slides down a slope as a block and breaks up at the foot", "[fast][bonds]") {
  SerialScope serial;
  // Slope of 30 degrees falling towards +x through the origin; a barrier 1.2 m downhill (along x).
  const double angle = std::numbers::pi / 6.0, barrier_x = 1.2;
  const Vector3 slope_normal(std::sin(angle), 0, std::cos(angle)), downhill(std::cos(angle), 0, -std::sin(angle));
  const Vector3 across = Vector3::UnitY();
  Particles particles;
  for (int layer = 0; layer < 2; ++layer)
    for (int row = 0; row < 2; ++row)
      for (int column = 0; column < 3; ++column)  // a 3 x 2 x 2 block of touching balls, resting on the slope
        particles.add(ball((radius + 2.0 * radius * layer) * slope_normal + (2.0 * radius * column) * downhill + (2.0 * radius * row) * across,
                           radius));
  std::vector<Wall> walls{make_plane_wall("slope", Vector3::Zero(), slope_normal),
                          make_plane_wall("barrier", Vector3(barrier_x, 0, 0), Vector3(-1, 0, 0))};
  ContactSetup setup = linear_setup(2e7, 0.2);  // tan 30 deg = 0.58 > 0.2: the block slides
  const double strength = 3e3;                  // N: holds the block on the slope, not the impact
  Simulation sim(std::move(particles), std::move(walls), setup, effect_list(gravity(), make_bond_effect(contact_bonds(1e7, strength, strength))),
                 SimulationSettings{});
  const BondEffect& bonds = bonds_of(sim);
  const std::size_t initial = bonds.bond_count();
  REQUIRE(initial == 20);  // 8 neighbours along x (2 per row, 2 rows, 2 layers), 6 across, 6 between the layers
  const std::vector<double> initial_distances = pair_distances(sim.particles());
  const Vector3 start = mass_centre(sim.particles());
  double worst_sliding = 0.0, travelled = 0.0;
  std::size_t previous = initial;
  bool increased = false, hit = false;
  const auto steps = static_cast<std::uint64_t>(2.0 / sim.time_step());
  for (std::uint64_t s = 0; s < steps; ++s) {
    sim.step();
    increased = increased || bonds.intact_count() > previous;
    previous = bonds.intact_count();
    double front = -1e9;
    for (const Vector3& x : sim.particles().position) front = std::max(front, x.x() + radius);
    hit = hit || front >= barrier_x;
    if (!hit) {  // on the slope: rigid
      const std::vector<double> distances = pair_distances(sim.particles());
      for (std::size_t k = 0; k < distances.size(); ++k) worst_sliding = std::max(worst_sliding, std::abs(distances[k] - initial_distances[k]));
      travelled = (mass_centre(sim.particles()) - start).dot(downhill);
    }
  }
  INFO("travelled " << travelled << " m as a block (pair distances within " << worst_sliding << " m), " << bonds.intact_count() << " of "
                    << initial << " bonds intact at the end, first break at t = " << (bonds.breaks().empty() ? -1.0 : bonds.breaks().front().time));
  TALUS_REPORT("bonded block: slid " << travelled << " m as a block (distances within " << worst_sliding << " m), " << bonds.intact_count()
                                     << "/" << initial << " bonds left after the barrier");
  REQUIRE(hit);
  CHECK(travelled > 0.5);
  CHECK(worst_sliding < 2e-3 * radius);  // elastic strains only: forces of a few hundred N on 1e7 N/m
  CHECK_FALSE(increased);
  CHECK(bonds.intact_count() < initial / 2);  // broken up by the impact
  REQUIRE_FALSE(bonds.breaks().empty());
  // The first break is where the block meets the barrier.
  CHECK(bonds.breaks().front().position.x() > barrier_x - 6.5 * radius);
  const auto& series = bonds.intact_series();
  for (std::size_t k = 1; k < series.size(); ++k) CHECK(series[k].intact <= series[k - 1].intact);
  CHECK(series.back().intact == bonds.intact_count());
}

TEST_CASE("a bonded block of 4000 balls is bitwise reproducible on 2 threads", "[fast][bonds]") {
  ThreadCountGuard guard;
  omp_set_num_threads(2);
  // 11200 bonds: their forces are evaluated in parallel and added in bond order.
  auto run = [] {
    Particles particles;
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 20; ++j)
        for (int k = 0; k < 10; ++k) particles.add(ball({0.2 * i, 0.2 * j, 0.1 + 0.2 * k}, radius, {0.01 * (i % 3), 0.0, -0.02 * (j % 2)}));
    std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})};
    SimulationSettings settings;
    settings.threads = 2;
    Simulation sim(std::move(particles), std::move(walls), linear_setup(2e7),
                   effect_list(gravity(), make_bond_effect(parallel_bonds(1e9, 2e5, 2e5))), settings);
    sim.run_steps(60);
    REQUIRE(bonds_of(sim).bond_count() == 11200);
    return std::pair(sim.particles().position, bonds_of(sim).intact_count());
  };
  const auto first = run(), second = run();
  std::size_t different = 0;
  for (std::size_t i = 0; i < first.first.size(); ++i) different += first.first[i] != second.first[i];
  CHECK(different == 0);
  CHECK(first.second == second.second);
}
