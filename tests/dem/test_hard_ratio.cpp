// Size ratio 10:1 and mass ratio 1000:1 at the automatic time step: a small
// ball colliding with, dropped on, and squeezed under a big one. No NaN, no
// energy gain (1e-3 relative, undamped), the rebound the elastic collision
// gives.
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {
constexpr double big = 1.0, small = 0.1, density = 2650.0, stiffness = 1e8;
}

TEST_CASE("10:1 size, 1000:1 mass: head-on and glancing collisions are elastic", "[fast][hard]") {
  const double m_small = sphere_mass(small, density), m_big = sphere_mass(big, density);
  REQUIRE(m_big / m_small > 999.0);
  for (const double offset : {0.0, 0.6}) {  // impact parameter, in units of the sum of radii
    for (const double friction : {0.0, 0.5}) {
      const double speed = 5.0;
      Particles particles;
      particles.add(ball({0, 0, 0}, big, Vector3::Zero(), Vector3::Zero(), density));
      particles.add(ball({-(big + small) * 1.05, offset * (big + small), 0}, small, {speed, 0, 0}, Vector3::Zero(), density));
      Simulation sim(std::move(particles), {}, linear_setup(stiffness, friction), {}, SimulationSettings{});
      const double initial = sim.energy().total();
      // Gain: the energy whenever the balls are apart. Excursion: while in contact, where velocity
      // Verlet's measured energy oscillates by O((omega dt)^2) about the conserved shadow energy.
      double worst_gain = 0.0, worst_excursion = 0.0;
      const auto steps = static_cast<std::uint64_t>(0.4 / speed / sim.time_step());
      for (std::uint64_t s = 0; s < steps; ++s) {
        sim.step(true);
        const double error = sim.energy().total() / initial - 1.0;
        if (sim.last_step_tally().ball_ball_contacts == 0) worst_gain = std::max(worst_gain, error);
        else worst_excursion = std::max(worst_excursion, std::abs(error));
      }
      const Particles& p = sim.particles();
      REQUIRE(p.velocity[0].allFinite());
      REQUIRE(p.velocity[1].allFinite());
      REQUIRE((p.position[1] - p.position[0]).norm() > big + small);  // separated again
      const EnergyReport e = sim.energy();
      INFO("offset " << offset << ", friction " << friction << ", dt " << sim.time_step() << " s, steps " << steps
                     << ", worst energy gain " << worst_gain << ", in contact " << worst_excursion << ", final relative error "
                     << e.total() / initial - 1.0);
      TALUS_REPORT("collision offset " << offset << " friction " << friction << ": dt " << sim.time_step() << ", worst gain "
                                       << worst_gain << ", in contact " << worst_excursion << ", final relative energy error "
                                       << e.total() / initial - 1.0);
      CHECK(worst_gain < 1e-3);
      CHECK(worst_excursion < 5e-3);
      CHECK(std::abs(e.total() / initial - 1.0) < 1e-3);
      CHECK(e.elastic == 0.0);
      // Total momentum is conserved exactly by the pair forces.
      const Vector3 momentum = m_small * p.velocity[1] + m_big * p.velocity[0];
      CHECK((momentum - Vector3(m_small * speed, 0, 0)).norm() < 1e-9 * m_small * speed);
      if (offset == 0.0) {  // head-on: v' = (m1 - m2) / (m1 + m2) v for the small ball, 2 m1 / (m1 + m2) v for the big one
        const double expected_small = (m_small - m_big) / (m_small + m_big) * speed;
        const double expected_big = 2.0 * m_small / (m_small + m_big) * speed;
        CHECK(std::abs(p.velocity[1].x() - expected_small) < 1e-3 * speed);
        CHECK(std::abs(p.velocity[0].x() - expected_big) < 1e-3 * expected_big);
        CHECK(p.velocity[1].tail<2>().norm() < 1e-12);
      } else {
        CHECK(p.velocity[1].x() < 0.0);  // glancing, passing above the big ball's centre: deflected back and up (+y)
        CHECK(p.velocity[1].y() > 0.0);
      }
    }
  }
}

TEST_CASE("10:1 size, 1000:1 mass: a small ball dropped on a big one resting on the floor", "[fast][hard]") {
  const double m_big = sphere_mass(big, density);
  const double rest_big = big - m_big * 9.81 / stiffness;  // floor contact at equilibrium
  for (const double x_offset : {0.0, 0.3}) {
    const double drop = 0.5;  // m of free fall before the impact
    Particles particles;
    particles.add(ball({0, 0, rest_big}, big, Vector3::Zero(), Vector3::Zero(), density));
    particles.add(ball({x_offset, 0, rest_big + std::sqrt((big + small) * (big + small) - x_offset * x_offset) + drop}, small,
                       Vector3::Zero(), Vector3::Zero(), density));
    std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})};
    Simulation sim(std::move(particles), std::move(walls), linear_setup(stiffness, 0.5), effects_of(gravity()), SimulationSettings{});
    const double initial = sim.energy().total();
    const double scale = sphere_mass(small, density) * 9.81 * drop;  // energy of the drop
    const double start_height = sim.particles().position[1].z();
    double worst_gain = 0.0, worst_excursion = 0.0, max_after_bounce = -1e9;
    bool bounced = false;
    const auto steps = static_cast<std::uint64_t>(0.9 / sim.time_step());
    for (std::uint64_t s = 0; s < steps; ++s) {
      sim.step(true);
      const double error = (sim.energy().total() - initial) / scale;
      if (sim.last_step_tally().ball_ball_contacts == 0) worst_gain = std::max(worst_gain, error);
      else worst_excursion = std::max(worst_excursion, std::abs(error));
      const Vector3 v = sim.particles().velocity[1];
      if (v.z() > 0.0) bounced = true;
      if (bounced) max_after_bounce = std::max(max_after_bounce, sim.particles().position[1].z());
    }
    const EnergyReport e = sim.energy();
    INFO("x offset " << x_offset << ", worst gain " << worst_gain << " of the drop energy, rebound height "
                     << max_after_bounce - start_height);
    TALUS_REPORT("drop x offset " << x_offset << ": worst energy gain " << worst_gain << " x drop energy, in contact "
                                  << worst_excursion << ", final error "
                                  << (e.total() - initial) / scale << ", rebound to " << max_after_bounce - start_height
                                  << " m of the start height");
    REQUIRE(sim.particles().velocity[1].allFinite());
    CHECK(worst_gain < 1e-3);
    CHECK(worst_excursion < 5e-3);
    CHECK(std::abs(e.total() - initial) < 1e-3 * scale);
    CHECK(bounced);
    if (x_offset == 0.0) CHECK(std::abs(max_after_bounce - start_height) < 0.02 * drop);  // nearly back to the start
    CHECK(std::abs(sim.particles().position[0].z() - rest_big) < 1e-3);                   // the big ball hardly moves
  }
}

TEST_CASE("10:1 size, 1000:1 mass: a big ball resting on a small one on the floor", "[fast][hard]") {
  const double m_big = sphere_mass(big, density), m_small = sphere_mass(small, density);
  Particles particles;
  particles.add(ball({0, 0, small}, small, Vector3::Zero(), Vector3::Zero(), density));
  particles.add(ball({0, 0, 2 * small + big}, big, Vector3::Zero(), Vector3::Zero(), density));
  std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})};
  Simulation sim(std::move(particles), std::move(walls), linear_setup(stiffness, 0.5), effects_of(gravity()), SimulationSettings{});
  const double initial = sim.energy().total();
  // Static deflection of the stack (floor contact k, ball pair k/2 in series): the scale of the oscillation.
  const double deflection = (m_big + m_small) * 9.81 / stiffness + m_big * 9.81 / (0.5 * stiffness);
  const double scale = m_big * 9.81 * deflection;
  double worst = 0.0, lowest_small = 1e9;
  const auto steps = static_cast<std::uint64_t>(0.5 / sim.time_step());
  for (std::uint64_t s = 0; s < steps; ++s) {
    sim.step(true);
    worst = std::max(worst, std::abs(sim.energy().total() - initial) / scale);
    lowest_small = std::min(lowest_small, sim.particles().position[0].z());
  }
  const Particles& p = sim.particles();
  INFO("dt " << sim.time_step() << " s, steps " << steps << ", worst energy error " << worst << " x m g deflection");
  TALUS_REPORT("big on small: dt " << sim.time_step() << ", steps " << steps << ", worst energy error " << worst
                                   << " x (m g static deflection), lowest small-ball centre " << lowest_small);
  REQUIRE(p.position[0].allFinite());
  REQUIRE(p.position[1].allFinite());
  CHECK(worst < 1e-3);
  // Oscillates about the static state at most twice the static deflection, stays stacked.
  CHECK(lowest_small > small - 2.0 * (m_big + m_small) * 9.81 / stiffness - 1e-6);
  CHECK(p.position[1].head<2>().norm() < 1e-9);
  CHECK(p.position[1].z() > 2 * small + big - 2.0 * deflection - 1e-6);
}
