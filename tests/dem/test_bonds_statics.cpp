// Bond statics: a bonded chain hanging under gravity carries in each bond the
// weight of the balls below it (within 1e-6 relative), for both bond laws; a
// bonded pair under its own weight is compressed by m g / k_bond with the
// contact bond (the contact is not counted twice) and by m g / (k_contact +
// k_parallel) with the parallel bond (in parallel with the contact). Also:
// bonds that are off are never built, and the bond-law registry.
#include "test_bonds_support.hpp"

#include <catch2/matchers/catch_matchers_string.hpp>

using namespace talus::dem;
using namespace talus::dem::test;
using Catch::Matchers::ContainsSubstring;

namespace {

constexpr double radius = 0.1, g = 9.81;

// N balls in a vertical chain below ball 0 (held), touching, settled by local damping.
Simulation hanging_chain(int balls, const BondSettings& settings, double contact_stiffness) {
  Particles particles;
  for (int i = 0; i < balls; ++i) particles.add(ball({0, 0, 10.0 - 2.0 * radius * i}, radius));
  return Simulation(std::move(particles), {}, linear_setup(contact_stiffness),
                    effect_list(gravity(), make_bond_effect(settings), local_damping(0.7), std::make_unique<Hold>(std::set<std::size_t>{0}, std::set<std::size_t>{})),
                    SimulationSettings{});
}

}  // namespace

TEST_CASE("a hanging bonded chain carries the weight below each bond, within 1e-6 relative", "[fast][bonds]") {
  SerialScope serial;
  const int balls = 5;
  const double mass = sphere_mass(radius, 2650.0);
  struct Case {
    const char* law;
    BondSettings settings;
    double stiffness;  // N/m of the bond's normal spring
  };
  const double kn_bar = 1e8;  // Pa/m
  for (const Case& c : {Case{"contact", contact_bonds(1e6, 1e12, 1e12), 1e6},
                        Case{"parallel", parallel_bonds(kn_bar, 1e12, 1e12), kn_bar * disc_area(radius)}}) {
    Simulation sim = hanging_chain(balls, c.settings, 2e6);
    sim.run_steps(static_cast<std::uint64_t>(6.0 / sim.time_step()));
    const BondEffect& bonds = bonds_of(sim);
    REQUIRE(bonds.bond_count() == static_cast<std::size_t>(balls - 1));
    double worst = 0.0;
    for (int j = 0; j + 1 < balls; ++j) {
      const std::size_t bond = bond_between(bonds, j, j + 1);
      const double expected = -(balls - 1 - j) * mass * g;  // tension: negative normal force
      worst = std::max(worst, std::abs(bonds.normal_force(bond) - expected) / std::abs(expected));
      // The stretch is the force over the bond's own stiffness.
      const double gap = (sim.particles().position[static_cast<std::size_t>(j)] - sim.particles().position[static_cast<std::size_t>(j + 1)]).norm() - 2.0 * radius;
      CHECK(std::abs(gap - (-expected) / c.stiffness) < 1e-6 * (-expected) / c.stiffness);
      CHECK(bonds.shear_force(bond).norm() < 1e-9 * mass * g);
    }
    INFO(c.law << ": worst relative error " << worst);
    TALUS_REPORT("hanging chain, " << c.law << " bonds: worst relative bond-force error " << worst);
    CHECK(worst < 1e-6);
    CHECK(bonds.intact_count() == static_cast<std::size_t>(balls - 1));
  }
}

TEST_CASE("a bonded pair under its weight: the contact bond replaces the contact, the parallel bond adds to it", "[fast][bonds]") {
  SerialScope serial;
  const double mass = sphere_mass(radius, 2650.0), contact_pair = 1e6;  // linear_setup(2e6): two balls of 2e6 N/m in series
  const double kn_bar = 1e8, parallel = kn_bar * disc_area(radius);
  struct Case {
    const char* law;
    BondSettings settings;
    double stiffness;  // N/m resisting the compression
  };
  for (const Case& c : {Case{"contact", contact_bonds(3e6, 1e12, 1e12), 3e6},
                        Case{"parallel", parallel_bonds(kn_bar, 1e12, 1e12), contact_pair + parallel}}) {
    Particles particles;
    particles.add(ball({0, 0, 0}, radius));
    particles.add(ball({0, 0, 2.0 * radius}, radius));
    Simulation sim(std::move(particles), {}, linear_setup(2e6),
                   effect_list(gravity(), make_bond_effect(c.settings), local_damping(0.7), std::make_unique<Hold>(std::set<std::size_t>{0}, std::set<std::size_t>{})),
                   SimulationSettings{});
    sim.run_steps(static_cast<std::uint64_t>(4.0 / sim.time_step()));
    const double overlap = 2.0 * radius - (sim.particles().position[1] - sim.particles().position[0]).norm();
    const double expected = mass * g / c.stiffness;
    INFO(c.law << ": overlap " << overlap << " m, expected " << expected << " m");
    CHECK(std::abs(overlap - expected) < 1e-6 * expected);
  }
}

TEST_CASE("bonds that are off are never built; bond laws come from a registry", "[fast][bonds][effects]") {
  SerialScope serial;
  const long before = effect_construction_count("bonds");
  {
    Particles particles;
    particles.add(ball({0, 0, 0}, radius));
    particles.add(ball({0, 0, 2.0 * radius}, radius));
    Simulation sim(std::move(particles), {}, linear_setup(2e6), effects_of(gravity()), SimulationSettings{});
    sim.run_steps(10);
    CHECK(effect_construction_count("bonds") == before);
    CHECK(sim.find_effect("bonds") == nullptr);
    CHECK_FALSE(sim.contact_model().excludes_pairs());  // the contact loop without any bond check
    CHECK(sim.energy().dissipated.count("bond_breakage") == 0);
  }
  for (const char* law : {"contact", "parallel"}) {
    Particles particles;
    particles.add(ball({0, 0, 0}, radius));
    particles.add(ball({0, 0, 2.0 * radius}, radius));
    BondSettings settings = std::string(law) == "contact" ? contact_bonds(1e6, 1e3, 1e3) : parallel_bonds(1e8, 1e6, 1e6);
    Simulation sim(std::move(particles), {}, linear_setup(2e6), effect_list(make_bond_effect(settings)), SimulationSettings{});
    CHECK(bonds_of(sim).bond_count() == 1);
    // Only the contact bond carries the whole pair, so only it makes the contacts skip pairs.
    CHECK(sim.contact_model().excludes_pairs() == (std::string(law) == "contact"));
    CHECK(sim.energy().dissipated.count("bond_breakage") == 1);
  }
  CHECK(effect_construction_count("bonds") == before + 2);
  CHECK(bond_law_names() == std::vector<std::string>{"contact", "parallel"});
  BondSettings unknown = contact_bonds(1e6, 1e3, 1e3);
  unknown.law = "glue";
  try {
    make_bond_effect(unknown);
    FAIL("unknown bond law accepted");
  } catch (const std::invalid_argument& error) {
    CHECK_THAT(error.what(), ContainsSubstring("'glue'") && ContainsSubstring("contact, parallel"));
  }
  CHECK(effect_construction_count("bonds") == before + 2);
  BondSettings weak = contact_bonds(1e6, -1.0, 1e3);
  CHECK_THROWS_WITH(make_bond_effect(weak), ContainsSubstring("tensile_strength") && ContainsSubstring("> 0"));
}

TEST_CASE("bonds are made within the gap tolerance, inside polygons, never across joints, at the release time", "[fast][bonds]") {
  SerialScope serial;
  // A row of 6 balls along x with gaps 0, 0.001, 0.003, 0, 0 m between neighbours.
  Particles particles;
  double x = 0.0;
  for (const double gap : {0.0, 0.001, 0.003, 0.0, 0.0, 0.0}) {
    particles.add(ball({x, 0, 0}, radius));
    x += 2.0 * radius + gap;
  }
  BondSettings settings = contact_bonds(1e6, 1e3, 1e3);
  settings.gap_tolerance = 0.002;
  settings.release_time = 0.01;
  settings.joints.push_back({Vector3(0.7, 0, 0), Vector3(3.0, 0, 0)});  // between balls 3 and 4
  BondPolygon polygon;
  polygon.vertices = {{-0.2, -0.2}, {1.3, -0.2}, {1.3, 0.2}, {-0.2, 0.2}};  // ball 5 (x = 1.004) inside, all of them
  settings.polygons.push_back(polygon);
  Simulation sim(std::move(particles), {}, linear_setup(2e6), effect_list(make_bond_effect(settings)), SimulationSettings{});
  const BondEffect& bonds = bonds_of(sim);
  CHECK_FALSE(bonds.created());
  while (sim.time() < 0.0095) sim.step();
  CHECK_FALSE(bonds.created());
  while (sim.time() < 0.0105) sim.step();
  REQUIRE(bonds.created());
  // Pairs: 0-1 (gap 0), 1-2 (0.001), 4-5 (0); not 2-3 (0.003 > tolerance), not 3-4 (across the joint).
  CHECK(bonds.bond_count() == 3);
  CHECK(bonds.entry_of(0, 1) >= 0);
  CHECK(bonds.entry_of(2, 1) >= 0);
  CHECK(bonds.entry_of(4, 5) >= 0);
  CHECK(bonds.entry_of(2, 3) < 0);
  CHECK(bonds.entry_of(3, 4) < 0);
  CHECK(bonds.intact_series().front().intact == 3);
  // A polygon that leaves ball 5 (x = 1.004 m) outside drops its bond; polygons test x and y only.
  BondPolygon smaller;
  smaller.vertices = {{-0.2, -0.2}, {0.95, -0.2}, {0.95, 0.2}, {-0.2, 0.2}};
  CHECK(smaller.contains(Vector3(0.9, 0.1, 7.0)));
  CHECK_FALSE(smaller.contains(Vector3(1.0, 0.0, 0.0)));
  settings.polygons = {smaller};
  settings.release_time = 0.0;
  Particles again = sim.particles();
  Simulation inside(std::move(again), {}, linear_setup(2e6), effect_list(make_bond_effect(settings)), SimulationSettings{});
  CHECK(bonds_of(inside).bond_count() == 2);
  CHECK(bonds_of(inside).entry_of(4, 5) < 0);
}
