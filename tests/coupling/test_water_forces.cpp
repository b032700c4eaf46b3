// Under-water continuation against analytic values: buoyancy alone gives the
// constant acceleration g (1 - rho_w / rho_s); buoyancy and quadratic drag
// give the terminal velocity sqrt(8 r g (rho_s - rho_w) / (3 rho_w C_d)); a
// ball settles on the bed carrying its apparent weight; without drag a
// floating ball bobs with its energy (buoyancy potential included) conserved.
#include "coupling_test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>

#include <cmath>
#include <numbers>

using namespace talus;
using namespace talus::coupling;
using namespace talus::coupling::testing;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {
constexpr double g = 9.81, rho_w = 1000.0;  // m/s², kg/m³
}

TEST_CASE("submerged fraction and its integral are those of a spherical cap", "[fast][water_forces]") {
  const double r = 0.8;
  CHECK(submerged_fraction(-0.1, r) == 0.0);
  CHECK_THAT(submerged_fraction(r, r), WithinAbs(0.5, 1e-15));
  CHECK_THAT(submerged_fraction(2.0 * r, r), WithinAbs(1.0, 1e-15));
  CHECK_THAT(submerged_fraction(5.0, r), WithinAbs(1.0, 1e-15));
  // The integral, by the midpoint rule on 10^5 slices (error ~1e-11), and its continuation h/r - 1.
  double sum = 0.0;
  const int slices = 100000;
  for (int i = 0; i < slices; ++i) sum += submerged_fraction((i + 0.5) * 1.2 / slices, r) * 1.2 / slices;
  CHECK_THAT(submerged_fraction_integral(1.2, r), WithinAbs(sum / r, 1e-9));
  CHECK_THAT(submerged_fraction_integral(2.0 * r, r), WithinAbs(1.0, 1e-15));
  CHECK_THAT(submerged_fraction_integral(3.0, r), WithinAbs(3.0 / r - 1.0, 1e-15));
}

TEST_CASE("buoyancy alone: a submerged ball sinks at g (1 - rho_w / rho_s)", "[fast][water_forces]") {
  SerialScope serial;
  const auto body = water_body(0.0, 1, 1, 1000.0, -500.0, 500.0);
  dem::Particles balls;
  balls.add(ball({0.0, 0.0, -10.0}, dem::Vector3::Zero(), 0.5));
  dem::SimulationSettings settings;
  settings.time_step = 1e-3;
  dem::Simulation sim(std::move(balls), {}, dem::ContactSetup{}, effects(gravity(), water_forces(body, 0.0)), settings);
  sim.run_steps(2000);
  const double a = g * (1.0 - rho_w / rock_density);
  CHECK_THAT(sim.particles().velocity[0].z(), WithinRel(-a * sim.time(), 1e-12));
  CHECK_THAT(sim.particles().position[0].z(), WithinRel(-10.0 - 0.5 * a * sim.time() * sim.time(), 1e-12));
}

TEST_CASE("buoyancy and quadratic drag: a sinking ball reaches the terminal velocity", "[fast][water_forces]") {
  SerialScope serial;
  const double r = 0.5, drag = 0.47;
  const auto body = water_body(0.0, 1, 1, 1000.0, -500.0, 500.0);
  dem::Particles balls;
  balls.add(ball({0.0, 0.0, -2.0}, {1.0, 0.0, 0.0}, r));
  dem::SimulationSettings settings;
  settings.time_step = 1e-3;
  dem::Simulation sim(std::move(balls), {}, dem::ContactSetup{}, effects(gravity(), water_forces(body, drag)), settings);
  const double start = sim.energy().total();
  sim.run_steps(15000);  // 15 s, some 14 time constants v_t / (g (1 - rho_w / rho_s))
  const double terminal = std::sqrt(8.0 * r * g * (rock_density - rho_w) / (3.0 * rho_w * drag));
  CHECK_THAT(-sim.particles().velocity[0].z(), WithinRel(terminal, 1e-6));
  CHECK(std::abs(sim.particles().velocity[0].x()) < 1e-3);  // the horizontal motion is damped out
  // The drag's tallied work equals the loss of mechanical energy (gravity,
  // buoyancy potential, kinetic): the ledger total stays put to 1e-4 of it.
  const double dissipated = sim.energy().dissipated.at("water_forces");
  CHECK(dissipated > 0.0);
  CHECK_THAT(sim.energy().total(), WithinAbs(start, 1e-4 * dissipated));
}

TEST_CASE("a ball under water settles on the bed carrying its apparent weight", "[fast][water_forces]") {
  SerialScope serial;
  const double r = 0.5, k = 1e8;  // m, N/m
  const auto body = water_body(0.0, 1, 1, 1000.0, -500.0, 500.0);
  dem::Particles balls;
  balls.add(ball({0.0, 0.0, -5.0}, dem::Vector3::Zero(), r));
  std::vector<dem::Wall> walls;
  walls.push_back(dem::make_plane_wall("bed", {0.0, 0.0, -20.0}, {0.0, 0.0, 1.0}));
  dem::ContactSetup contacts;
  contacts.viscous_damping = true;
  contacts.ball_wall.normal_stiffness = k;
  contacts.ball_wall.normal_damping_ratio = 0.5;
  dem::Simulation sim(std::move(balls), std::move(walls), contacts, effects(gravity(), water_forces(body, 0.47)), {});
  const double mass = sim.particles().mass[0];
  while (sim.time() < 6.0) sim.step();
  const double overlap = (mass - rho_w * mass / rock_density) * g / k;  // m: the spring holds m g - rho_w V g
  CHECK(sim.particles().velocity[0].norm() < 1e-6);
  CHECK_THAT(-20.0 + r - sim.particles().position[0].z(), WithinRel(overlap, 1e-6));
}

TEST_CASE("without drag a floating ball bobs with its energy conserved, buoyancy potential included", "[fast][water_forces]") {
  SerialScope serial;
  const double r = 0.5, density = 500.0;  // floats half under water
  const auto body = water_body(0.0, 1, 1, 1000.0, -500.0, 500.0);
  dem::Particles balls;
  balls.add(ball({0.0, 0.0, 2.0}, dem::Vector3::Zero(), r, density));
  dem::SimulationSettings settings;
  settings.time_step = 1e-3;
  dem::Simulation sim(std::move(balls), {}, dem::ContactSetup{}, effects(gravity(), water_forces(body, 0.0, {density})), settings);
  const double mass = sim.particles().mass[0], start = sim.energy().total();
  double lowest = 2.0, largest_error = 0.0;
  for (int s = 0; s < 6000; ++s) {
    sim.step();
    lowest = std::min(lowest, sim.particles().position[0].z());
    largest_error = std::max(largest_error, std::abs(sim.energy().total() - start));
  }
  CHECK(lowest < -r);                             // it dived fully under
  CHECK(sim.particles().position[0].z() < 3.0);   // and never flew off
  CHECK(largest_error < 1e-5 * mass * g * 4.0);   // J: 1e-5 of m g h over the 4 m bob (measured 2.3e-6: Verlet's O((omega dt)²))
}
