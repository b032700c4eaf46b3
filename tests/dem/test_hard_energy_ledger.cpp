// The slip and rolling-slip tallies of the energy ledger are the work the
// Coulomb-limited springs do, not the stored energy of the over-stretched
// trial spring (which counts k |v_t dt|^2 / 2 of phantom dissipation every
// slipping step, all of the tally when mu = 0). Checked against the
// analytic energy a sliding sphere loses before it rolls.
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

constexpr double radius = 0.5, density = 2650.0;

struct Slide {
  double initial = 0, error = 0, slip = 0, rolling_slip = 0;
  Vector3 velocity, spin;
};

// A ball resting on the floor (at its static overlap), launched sideways at v0 with the given spin.
Slide slide(const ContactSetup& setup, double v0, const Vector3& spin, double seconds, double rest_overlap) {
  Particles particles;
  particles.add(ball({0, 0, radius - rest_overlap}, radius, {v0, 0, 0}, spin, density));
  std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})};
  Simulation sim(std::move(particles), std::move(walls), setup, effects_of(gravity()), SimulationSettings{});
  Slide result;
  result.initial = sim.energy().total();
  const auto steps = static_cast<std::uint64_t>(seconds / sim.time_step());
  for (std::uint64_t s = 0; s < steps; ++s) {
    sim.step(true);
    REQUIRE(sim.contact_model().wall_contacts().count[0] == 1);
  }
  const EnergyReport e = sim.energy();
  result.error = e.total() - result.initial;
  result.slip = e.dissipated.at("slip");
  result.rolling_slip = e.dissipated.at("rolling_slip");
  result.velocity = sim.particles().velocity[0];
  result.spin = sim.particles().spin[0];
  return result;
}

}  // namespace

TEST_CASE("frictionless sliding dissipates nothing through the shear spring", "[fast][hard]") {
  const double k = 1e7, mass = sphere_mass(radius, density), overlap = mass * 9.81 / k;
  const Slide s = slide(linear_setup(k, 0.0), 3.0, {0, -4.0, 0}, 5.0, overlap);
  INFO("slip " << s.slip << " J, ledger error " << s.error << " J");
  CHECK(std::abs(s.slip) < 1e-9);
  CHECK(std::abs(s.error) < 1e-9 * s.initial);
  CHECK(s.velocity.x() == 3.0);  // no tangential force at all
  CHECK(s.spin.y() == -4.0);
}

TEST_CASE("a sliding sphere loses 2/7 of its kinetic energy to slip before it rolls", "[fast][hard]") {
  const double mass = sphere_mass(radius, density), v0 = 3.0;
  const double kinetic = 0.5 * mass * v0 * v0;
  struct Law {
    const char* name;
    ContactSetup setup;
    double overlap;
  };
  ContactSetup linear = linear_setup(1e7, 0.3);
  ContactSetup hertz = linear;
  hertz.normal_law = "hertz";
  hertz.tangential_law = "mindlin";
  hertz.ball_ball.youngs_modulus = hertz.ball_wall.youngs_modulus = 5e9;
  hertz.ball_ball.poisson_ratio = hertz.ball_wall.poisson_ratio = 0.25;
  // Hertz static overlap: m g = 4/3 E* sqrt(R) d^1.5, E* = E / (2 (1 - nu^2)) for ball and wall alike.
  const double e_star = 5e9 / (2.0 * (1.0 - 0.25 * 0.25));
  const double hertz_overlap = std::pow(mass * 9.81 / (4.0 / 3.0 * e_star * std::sqrt(radius)), 2.0 / 3.0);
  for (const Law& law : {Law{"linear + coulomb spring", linear, mass * 9.81 / 1e7}, Law{"hertz + mindlin", hertz, hertz_overlap}}) {
    const Slide s = slide(law.setup, v0, Vector3::Zero(), 3.0, law.overlap);
    INFO(law.name << ": slip " << s.slip << " J (expected " << 2.0 / 7.0 * kinetic << "), ledger error " << s.error
                  << " J, final velocity " << s.velocity.transpose());
    TALUS_REPORT("slide to roll, " << law.name << ": slip tally / (2/7 KE0) = " << s.slip / (2.0 / 7.0 * kinetic)
                                   << ", ledger error " << s.error / kinetic << " KE0, v/v0 = " << s.velocity.x() / v0);
    // Rolling at 5/7 v0, rocking on the undamped shear spring by about 1 %, which also holds
    // (briefly) some of the energy; the old trial-spring tally gave several times 2/7 KE0 here.
    CHECK(std::abs(s.velocity.x() - 5.0 / 7.0 * v0) < 0.02 * v0);
    CHECK(std::abs(s.spin.y() * radius - 5.0 / 7.0 * v0) < 0.04 * v0);
    CHECK(std::abs(s.slip - 2.0 / 7.0 * kinetic) < 1e-2 * 2.0 / 7.0 * kinetic);  // the energy slip took
    CHECK(std::abs(s.error) < 1e-4 * kinetic);                                  // and the ledger closes
  }
}

TEST_CASE("the rolling spring's slip tally closes the ledger of a ball rolling to rest", "[fast][hard]") {
  const double k = 1e7, mass = sphere_mass(radius, density), v0 = 2.0;
  ContactSetup setup = linear_setup(k, 0.5);
  setup.rolling_spring = true;
  setup.ball_wall.rolling_friction = 0.05;
  const Slide s = slide(setup, v0, {0, v0 / radius, 0}, 8.0, mass * 9.81 / k);  // rolling from the start
  const double kinetic = 0.5 * mass * v0 * v0 * 1.4;                          // translation + rotation
  INFO("rolling slip " << s.rolling_slip << " J, slip " << s.slip << " J, ledger error " << s.error << " J of " << kinetic);
  TALUS_REPORT("rolling to rest: rolling slip " << s.rolling_slip / kinetic << " KE0, slip " << s.slip / kinetic
                                                << " KE0, ledger error " << s.error / kinetic << " KE0");
  CHECK(std::abs(s.velocity.x()) < 1e-2 * v0);  // stopped by the rolling resistance
  CHECK(s.rolling_slip > 0.9 * kinetic);         // most of the energy went there
  CHECK(s.rolling_slip + s.slip < 1.001 * kinetic);
  CHECK(std::abs(s.error) < 1e-3 * kinetic);
}
