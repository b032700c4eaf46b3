// Whole-step effects: an effect that is off is never built (and the
// contact law carries no damping part when damping is off); Cundall's local
// damping (paper Eq. 3) acts per degree of freedom, settles a ball and its
// dissipation closes the energy ledger; runs are bitwise reproducible.
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

using namespace talus::dem;
using namespace talus::dem::test;
using Catch::Matchers::ContainsSubstring;

TEST_CASE("only the scene's effects are constructed; no damping part when damping is off", "[fast][effects]") {
  const long damping_before = effect_construction_count("local_damping");
  const long rolling_before = effect_construction_count("rolling_resistance");
  const long gravity_before = effect_construction_count("gravity");
  Particles particles;
  particles.add(ball({0, 0, 0.6}, 0.5, {0, 0, -1}));
  std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})};
  ContactSetup setup = linear_setup(1e7);
  Simulation sim(std::move(particles), std::move(walls), setup, effects_of(gravity()), SimulationSettings{});
  sim.run_steps(100);
  CHECK(effect_construction_count("gravity") == gravity_before + 1);
  CHECK(effect_construction_count("local_damping") == damping_before);
  CHECK(effect_construction_count("rolling_resistance") == rolling_before);
  CHECK(sim.effect_names() == std::vector<std::string>{"gravity"});
  const std::string name = sim.contact_model().name();
  CHECK_THAT(name, !ContainsSubstring("viscous_damping"));
  CHECK_THAT(name, !ContainsSubstring("rolling_spring"));
  CHECK(name == "linear+coulomb_spring");
  // Nothing dissipates without damping: only the mechanisms of the law appear, at zero.
  const EnergyReport e = sim.energy();
  CHECK(e.dissipated.count("local_damping") == 0);
  CHECK(e.dissipated.at("normal_damping") == 0.0);
  CHECK(e.dissipated.at("shear_damping") == 0.0);

  // With damping on, the law names its part; with two effects, both are listed in order.
  ContactSetup damped = linear_setup(1e7);
  damped.viscous_damping = true;
  damped.ball_wall.normal_damping_ratio = 0.2;
  Particles more;
  more.add(ball({0, 0, 0.6}, 0.5));
  Simulation with_damping(std::move(more), {}, damped, effects_of(gravity(), local_damping(0.1)), SimulationSettings{});
  CHECK_THAT(with_damping.contact_model().name(), ContainsSubstring("viscous_damping"));
  CHECK(with_damping.effect_names() == std::vector<std::string>{"gravity", "local_damping"});
  CHECK(effect_construction_count("local_damping") == damping_before + 1);
  CHECK(effect_construction_count("rolling_resistance") == rolling_before);

  // An unknown effect is refused with the valid names.
  try {
    make_effect("water_drag", EffectParameters{});
    FAIL("unknown effect accepted");
  } catch (const std::invalid_argument& error) {
    CHECK_THAT(error.what(), ContainsSubstring("local_damping"));
    CHECK_THAT(error.what(), ContainsSubstring("rolling_resistance"));
  }
}

TEST_CASE("local damping is paper Eq. 3: -alpha |F| sign(v) per degree of freedom", "[fast][effects]") {
  const double alpha = 0.3;
  const Vector3 g(1.5, 2.0, -9.81);
  Particles particles;
  particles.add(ball({0, 0, 10}, 0.5, {1.0, -1.0, 0.0}, {0, 0, 0}));
  Simulation sim(std::move(particles), {}, linear_setup(1e7), effects_of(gravity(g), local_damping(alpha)), SimulationSettings{});
  const double m = sim.particles().mass[0];
  sim.step();  // the force left in the state is the damped one of this step, at the half-step velocity
  const Vector3 v_half = sim.particles().velocity[0] - 0.5 * sim.time_step() * sim.particles().force[0] / m;
  Vector3 expected = m * g;
  for (int a = 0; a < 3; ++a) {
    const double sign = v_half[a] > 0 ? 1.0 : v_half[a] < 0 ? -1.0 : 0.0;
    expected[a] += -alpha * std::abs(m * g[a]) * sign;
  }
  INFO("force " << sim.particles().force[0].transpose() << ", expected " << expected.transpose());
  CHECK((sim.particles().force[0] - expected).norm() < 1e-12 * expected.norm());
  // x: v > 0 and F > 0: reduced; y: v < 0 and F > 0: increased; z: v < 0 (falling after one step) and F < 0: reduced.
  CHECK(sim.particles().force[0].x() < m * g.x());
  CHECK(sim.particles().force[0].y() > m * g.y());
  CHECK(sim.particles().force[0].z() > m * g.z());
}

TEST_CASE("local damping settles a ball on a spring-like contact; the ledger closes", "[fast][effects]") {
  const double radius = 0.5, stiffness = 1e7;
  const double mass = sphere_mass(radius, 2650.0), rest = radius - mass * 9.81 / stiffness;
  for (const double alpha : {0.05, 0.1, 0.2, 0.3, 0.7}) {
    for (const double back_spin : {0.0, 2.0}) {
      Particles particles;
      // At the rest height, moving down at 0.1 m/s (amplitude 1.2 mm < the 1.4 mm static overlap): oscillates on the contact spring, never leaves it.
      // With back-spin the contact also slips until the ball rolls.
      particles.add(ball({0, 0, rest}, radius, {0, 0, -0.1}, {0, back_spin, 0.5}));
      std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})};
      Simulation sim(std::move(particles), std::move(walls), linear_setup(stiffness), effects_of(gravity(), local_damping(alpha)),
                     SimulationSettings{});
      // Mid-run, velocity Verlet's measured total differs from its conserved value by the shadow
      // term dt^2 |F|^2 / 8m and by half a step of damping work, (dt / 2) f.v, with |f| <= alpha /
      // (1 - alpha) |F| per component (F, T: the damped totals): the ledger must close to that bound.
      // (The trapezoid-rule tally of local damping closes it exactly at rest.)
      auto bound = [&sim, alpha] {
        const Particles& p = sim.particles();
        const double dt = sim.time_step(), ratio = alpha / (1.0 - alpha);
        double work = 0.0;
        for (int a = 0; a < 3; ++a)
          work += std::abs(p.force[0][a]) * (std::abs(p.velocity[0][a]) + dt * std::abs(p.force[0][a]) * p.inverse_mass[0]) +
                  std::abs(p.torque[0][a]) * (std::abs(p.spin[0][a]) + dt * std::abs(p.torque[0][a]) * p.inverse_inertia[0]);
        return dt * dt / 8.0 * (p.force[0].squaredNorm() * p.inverse_mass[0] + p.torque[0].squaredNorm() * p.inverse_inertia[0]) +
               0.5 * dt * ratio * work;
      };
      const double initial = sim.energy().total(), initial_bound = bound();
      double worst = 0.0;  // error / bound
      const auto steps = static_cast<std::uint64_t>(10.0 / sim.time_step());
      for (std::uint64_t s = 0; s < steps; ++s) {
        sim.step(true);
        const EnergyReport e = sim.energy();  // slip's own tally is good to about 1e-4 of itself
        worst = std::max(worst, std::abs(e.total() - initial) / (initial_bound + bound() + 1e-4 * e.dissipated.at("slip") + 1e-12 * initial));
        REQUIRE(sim.contact_model().wall_contacts().count[0] == 1);
      }
      const EnergyReport e = sim.energy();
      const double dissipated = e.dissipated.at("local_damping");
      const double error = std::abs(e.total() - initial);
      INFO("alpha " << alpha << ", back-spin " << back_spin << ": dissipated " << dissipated << " J (slip " << e.dissipated.at("slip")
                    << " J), final ledger error " << error << " J, worst " << worst << " of the bound, total " << initial << " J");
      TALUS_REPORT("local damping alpha " << alpha << " back-spin " << back_spin << ": dissipated " << dissipated
                                          << " J, final ledger error " << error / dissipated << " of it (" << error / initial
                                          << " of the total), worst during the run " << worst << " of the discretisation bound");
      CHECK(dissipated > 0.0);
      // The total (kinetic + potential + elastic + dissipated) is conserved to 1e-3 of itself, and,
      // at settling strengths (alpha >= 0.2), to 1e-3 of what local damping dissipated.
      CHECK(error < 1e-3 * initial);
      if (alpha >= 0.2) CHECK(error < 1e-3 * dissipated);
      CHECK(worst < 1.05);  // the bound is tight: the pure oscillation reaches 0.999 of it
      // Settled: at rest on the spring, vertically.
      CHECK(std::abs(sim.particles().position[0].z() - rest) < 1e-6);
      CHECK(std::abs(sim.particles().velocity[0].z()) < 1e-5);
    }
  }
}

namespace {
std::vector<Vector3> pile_run(std::size_t balls, std::uint64_t steps) {
  std::mt19937 random(77);
  std::uniform_real_distribution<double> radius(0.3, 0.5), jitter(-0.1, 0.1);
  Particles particles;
  const int per_side = 10;
  for (std::size_t i = 0; i < balls; ++i) {
    const auto layer = static_cast<double>(i / (per_side * per_side));
    const auto a = static_cast<double>((i / per_side) % per_side), b = static_cast<double>(i % per_side);
    particles.add(ball({0.5 + 1.05 * a + jitter(random), 0.5 + 1.05 * b + jitter(random), 0.6 + 1.05 * layer}, radius(random),
                       {jitter(random), jitter(random), 0}));
  }
  const double side = 1.05 * per_side;
  std::vector<Wall> walls{make_mesh_wall("floor", mixed_diagonal_grid(8, 8, side / 8, 3)),
                          make_plane_wall("x0", {0, 0, 0}, {1, 0, 0}), make_plane_wall("x1", {side, 0, 0}, {-1, 0, 0}),
                          make_plane_wall("y0", {0, 0, 0}, {0, 1, 0}), make_plane_wall("y1", {0, side, 0}, {0, -1, 0})};
  SimulationSettings settings;
  settings.threads = 2;
  ContactSetup setup = linear_setup(1e7);
  setup.viscous_damping = true;
  setup.ball_ball.normal_damping_ratio = 0.1;
  setup.ball_wall.normal_damping_ratio = 0.1;
  Simulation sim(std::move(particles), std::move(walls), setup, effects_of(gravity(), local_damping(0.2)), settings);
  sim.run_steps(steps);
  REQUIRE(sim.last_step_tally().ball_ball_contacts > 0);
  return sim.particles().position;
}
}  // namespace

TEST_CASE("a 500-ball run is bitwise identical run to run on 2 threads", "[fast][effects]") {
  ThreadCountGuard guard;
  for (const auto& [balls, steps] : {std::pair<std::size_t, std::uint64_t>{500, 1500}, {2500, 200}}) {
    const auto first = pile_run(balls, steps), second = pile_run(balls, steps);
    REQUIRE(first.size() == balls);
    std::size_t different = 0;
    for (std::size_t i = 0; i < balls; ++i) different += first[i] != second[i];
    INFO(balls << " balls, " << steps << " steps");
    CHECK(different == 0);
  }
}
