// Bond strength: a bonded pair, one ball held, the other loaded by a force
// (or torque) growing slowly in time, breaks when the load reaches the
// analytic strength, within 1 %: the contact bond at its tensile and shear
// strengths (N); the parallel bond at sigma_c A in tension, tau_c A in shear
// and sigma_c I / R in bending (Potyondy & Cundall 2004, Eqs. 5-7). The
// break is recorded with its mode, and afterwards the pair is an ordinary
// contact that holds nothing in tension. A free pair that breaks keeps its
// energy ledger closed (1e-4): what the bond held is dissipated; a bond that
// leaves with a removed ball is counted apart and its energy booked as removed.
#include "test_bonds_support.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

constexpr double radius = 0.1, ramp_time = 0.5;  // s: the load reaches the strength after ramp_time

struct Pull {
  bool broke = false;
  BondBreak record{};
  double applied = 0;  // the load when the bond broke (N or N m)
  double impulse = 0, momentum_gain = 0;  // N s, over 200 steps after the break, along the force
};

// Ball 0 held at the origin, ball 1 touching it on +x and loaded with t x rate.
Pull pull(const BondSettings& settings, const Vector3& force_rate, const Vector3& torque_rate, bool hold_loaded_spin) {
  Particles particles;
  particles.add(ball({0, 0, 0}, radius));
  particles.add(ball({2.0 * radius, 0, 0}, radius));
  std::set<std::size_t> spin_fixed;
  if (hold_loaded_spin) spin_fixed.insert(1);
  Simulation sim(std::move(particles), {}, linear_setup(2e8),
                 effect_list(make_bond_effect(settings), std::make_unique<Ramp>(1, force_rate, torque_rate),
                             std::make_unique<Hold>(std::set<std::size_t>{0}, spin_fixed)),
                 SimulationSettings{});
  const BondEffect& bonds = bonds_of(sim);
  REQUIRE(bonds.bond_count() == 1);
  Pull result;
  const auto steps = static_cast<std::uint64_t>(2.0 * ramp_time / sim.time_step());
  for (std::uint64_t s = 0; s < steps && !result.broke; ++s) {
    sim.step();
    if (!bonds.breaks().empty()) {
      result.broke = true;
      result.record = bonds.breaks().front();
      result.applied = result.record.time * (force_rate.norm() + torque_rate.norm());
    }
  }
  if (result.broke && force_rate.norm() > 0.0) {  // afterwards nothing holds the pulled ball: it gains all the load's impulse
    const Vector3 direction = force_rate.normalized();
    const double mass = sim.particles().mass[1], before = mass * sim.particles().velocity[1].dot(direction), start = sim.time();
    for (int s = 0; s < 200; ++s) sim.step();
    result.momentum_gain = mass * sim.particles().velocity[1].dot(direction) - before;
    result.impulse = 0.5 * force_rate.norm() * (sim.time() * sim.time() - start * start);
  }
  return result;
}

void check_break(const char* what, const Pull& pull, double strength, BreakMode mode) {
  INFO(what << ": broke " << pull.broke << " at t = " << pull.record.time << " s under " << pull.applied << " (strength " << strength << ")");
  TALUS_REPORT("bond break, " << what << ": load at break / strength = " << pull.applied / strength);
  REQUIRE(pull.broke);
  CHECK(std::abs(pull.applied - strength) < 0.01 * strength);
  CHECK(pull.record.mode == mode);
  CHECK(pull.record.ball_a == 0);
  CHECK(pull.record.ball_b == 1);
  CHECK(std::abs(pull.record.position.x() - radius) < 0.01 * radius);  // at the contact point
  if (pull.impulse > 0.0) CHECK(std::abs(pull.momentum_gain - pull.impulse) < 0.01 * pull.impulse);
}

}  // namespace

TEST_CASE("a contact bond breaks at its tensile and its shear strength, within 1 %", "[fast][bonds]") {
  SerialScope serial;
  const double tensile = 1e4, shear = 2e4;  // N
  const BondSettings settings = contact_bonds(1e8, tensile, shear);
  check_break("contact bond, tension", pull(settings, {tensile / ramp_time, 0, 0}, Vector3::Zero(), false), tensile, BreakMode::tension);
  check_break("contact bond, shear", pull(settings, {0, shear / ramp_time, 0}, Vector3::Zero(), true), shear, BreakMode::shear);
}

TEST_CASE("a parallel bond breaks at sigma_c A in tension, tau_c A in shear, sigma_c I / R in bending, within 1 %", "[fast][bonds]") {
  SerialScope serial;
  const double tensile = 1e6, cohesion = 2e6, multiplier = 0.8;  // Pa
  const double disc = multiplier * radius, area = disc_area(disc), inertia = 0.25 * std::numbers::pi * std::pow(disc, 4);
  const BondSettings settings = parallel_bonds(1e10, tensile, cohesion, multiplier);
  check_break("parallel bond, tension", pull(settings, {tensile * area / ramp_time, 0, 0}, Vector3::Zero(), false), tensile * area,
              BreakMode::tension);
  check_break("parallel bond, shear", pull(settings, {0, cohesion * area / ramp_time, 0}, Vector3::Zero(), true), cohesion * area,
              BreakMode::shear);
  // A torque about z on the free ball: it rolls about the contact point, the disc bends (no axial force, no shear).
  const double moment = tensile * inertia / disc;
  check_break("parallel bond, bending", pull(settings, Vector3::Zero(), {0, 0, moment / ramp_time}, false), moment, BreakMode::bending);
}

TEST_CASE("the energy ledger closes across breakage: what the bond held is dissipated as bond_breakage", "[fast][bonds]") {
  SerialScope serial;
  // A free bonded pair, no damping, no external load: flung apart (tension) or sheared past each other (shear
  // and tension as the pair spins), it breaks, and kinetic + elastic + bond_breakage stays at its initial value.
  const double tensile = 2e4, shear = 1e4;  // N: the springs take 0.5 to 2 J of the 2.8 J before they break
  struct Case {
    const char* what;
    BondSettings settings;
    Vector3 velocity;  // of ball 1, ball 0 gets the opposite
  };
  for (const Case& c : {Case{"contact bond, flung apart", contact_bonds(1e8, tensile, shear), {0.5, 0, 0}},
                        Case{"contact bond, sheared", contact_bonds(1e8, tensile, shear), {0.01, 0.5, 0}},
                        Case{"parallel bond, flung apart", parallel_bonds(1e10, 2e5, 2e5), {0.5, 0, 0}},
                        Case{"parallel bond, sheared", parallel_bonds(1e10, 2e5, 2e5), {0.01, 0.5, 0.2}}}) {
    Particles particles;
    particles.add(ball({0, 0, 0}, radius, -c.velocity));
    particles.add(ball({2.0 * radius, 0, 0}, radius, c.velocity));
    // A tenth of the usual step: velocity Verlet's energy then wobbles by ~(omega dt)^2 / 8 ~ 1e-5 of the
    // springs' energy (the shear mode of a pair, omega ~ sqrt(7 k / m), is stiffer than PFC's estimate assumes).
    SimulationSettings settings;
    settings.safety_factor = 0.02;
    Simulation sim(std::move(particles), {}, linear_setup(2e8, 0.0), effect_list(make_bond_effect(c.settings)), settings);
    const double initial = sim.energy().total();
    const auto steps = static_cast<std::uint64_t>(0.05 / sim.time_step());
    for (std::uint64_t s = 0; s < steps; ++s) sim.step(true);
    const EnergyReport e = sim.energy();
    const BondEffect& bonds = bonds_of(sim);
    INFO(c.what << ": " << bonds.breaks().size() << " break(s), bond_breakage " << e.dissipated.at("bond_breakage") << " J, ledger error "
                << e.total() - initial << " J of " << initial << " J");
    TALUS_REPORT("ledger across breakage, " << c.what << ": error " << (e.total() - initial) / initial << " of the energy, "
                                            << e.dissipated.at("bond_breakage") / initial << " of it released by the break");
    REQUIRE(bonds.breaks().size() == 1);
    CHECK(e.dissipated.at("bond_breakage") > 0.0);
    CHECK(std::abs(e.total() - initial) < 1e-4 * initial);
  }
}

TEST_CASE("an intact bond removed with its ball is counted apart from the breaks and its energy booked as removed", "[fast][bonds]") {
  SerialScope serial;
  // A free chain of three bonded balls, no damping, the end balls moving apart: the bonds stretch and
  // hold energy. Ball 2 is then removed (as water entry removes balls): bond 1-2 leaves with it, unbroken.
  Particles particles;
  particles.add(ball({0, 0, 0}, radius, {-0.5, 0, 0}));
  particles.add(ball({2.0 * radius, 0, 0}, radius));
  particles.add(ball({4.0 * radius, 0, 0}, radius, {0.5, 0, 0}));
  SimulationSettings settings;
  settings.safety_factor = 0.02;  // as in the ledger test above: the energy wobbles by ~1e-5
  Simulation sim(std::move(particles), {}, linear_setup(2e8, 0.0), effect_list(make_bond_effect(contact_bonds(1e8, 1e9, 1e9))),
                 settings);
  const BondEffect& bonds = bonds_of(sim);
  REQUIRE(bonds.bond_count() == 2);
  const double initial = sim.energy().total();
  // Until the springs hold a third of the energy (a quarter period of the stretch: about 0.4 ms).
  for (int s = 0; s < 100000 && bonds.elastic_energy(sim.particles()) < initial / 3.0; ++s) sim.step(true);
  const double held = bonds.elastic_energy(sim.particles());
  REQUIRE(held >= initial / 3.0);
  sim.remove_balls({2}, "test");
  for (int s = 0; s < 50; ++s) sim.step(true);
  const EnergyReport e = sim.energy();
  INFO("held " << held << " J of " << initial << " J; removed " << e.removed << " J, bond_breakage " << e.dissipated.at("bond_breakage")
               << " J, ledger error " << e.total() - initial << " J");
  REQUIRE(sim.particles().size() == 2);
  CHECK(bonds.breaks().empty());
  CHECK(bonds.bond_count() == 1);
  CHECK(bonds.intact_count() == 1);
  CHECK(bonds.removed_with_balls() == 1);
  CHECK(bonds.initial_count() == bonds.intact_count() + bonds.breaks().size() + bonds.removed_with_balls());
  CHECK(e.dissipated.at("bond_breakage") == 0.0);
  // The removal, at the next step's rebuild, books what the bond held then (its stored forces, the
  // same as `held`) with ball 2's kinetic energy: at least `held` (booked as breakage, as before, the
  // removed energy would be the ball's kinetic energy alone, about half of it here).
  CHECK(e.removed >= held);
  // The ledger closes to the removal's half step: a ball leaves after the first half-step, with its
  // half-kicked velocity, and its neighbour keeps the first half-kick of the bond's force, about
  // F v dt / 2 = 0.02 J here (F ~ 1.4e4 N, v ~ 0.5 m/s, dt ~ 7e-6 s).
  CHECK(std::abs(e.total() - initial) < 0.01 * initial);
}
