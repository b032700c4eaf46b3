// Verification 1 (paper 2.1): free fall follows the parabola
//   x(t) = x0 + v0 t + g t^2 / 2,  v(t) = v0 + g t
// to 1e-9 relative: velocity Verlet is exact for a constant force, and no
// damping acts in free flight (viscous contact damping is on but there is no
// contact; local damping is not in the effect list).
#include "test_verification_common.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::verification;

TEST_CASE("verification: free fall matches the parabola to 1e-9 relative, no damping in flight", "[verification][fast]") {
  const SerialScope serial;
  const Vector3 g(0.0, 0.0, -9.81);
  const Vector3 x0(3.0, -2.0, 150.0), v0(2.5, -1.0, 4.0), w0(0.3, -0.7, 1.1);
  Particles p;
  p.add(ball(x0, v0, 0.5, 2650.0, w0));
  p.add(ball(x0 + Vector3(10.0, 0.0, 0.0), Vector3::Zero(), 1.2, 2000.0));  // dropped from rest, far from the first
  const Vector3 x1 = p.position[1];
  std::vector<Wall> walls{make_plane_wall("floor", {0, 0, -1000}, {0, 0, 1})};  // far below: never touched
  ContactSetup cs;
  cs.viscous_damping = true;
  cs.ball_wall.normal_damping_ratio = 0.7;
  cs.ball_ball.normal_damping_ratio = 0.7;
  SimulationSettings s;
  s.time_step = 1e-3;
  Simulation sim(std::move(p), std::move(walls), cs, effects_of(gravity(g)), s);

  const double dt = sim.time_step();
  double worst_position = 0.0, worst_velocity = 0.0, worst_time = 0.0;
  for (int n = 1; n <= 3000; ++n) {  // 3 s of flight
    sim.step(n % 100 == 0);
    const double t = n * dt;
    worst_time = std::max(worst_time, std::abs(sim.time() - t) / t);
    const Vector3 x_exact[2] = {x0 + v0 * t + 0.5 * g * t * t, x1 + 0.5 * g * t * t};
    const Vector3 v_exact[2] = {v0 + g * t, g * t};
    const Vector3 start[2] = {x0, x1};
    for (int i = 0; i < 2; ++i) {
      // Position relative to the distance travelled (stricter than relative to |x|, 150 m here), once
      // that is well above the rounding of x itself (from 0.1 s on); before, relative to |x|.
      const double travelled = (x_exact[i] - start[i]).norm();
      const double scale = n >= 100 ? travelled : x_exact[i].norm();
      worst_position = std::max(worst_position, (sim.particles().position[i] - x_exact[i]).norm() / scale);
      worst_velocity = std::max(worst_velocity, (sim.particles().velocity[i] - v_exact[i]).norm() / v_exact[i].norm());
    }
    REQUIRE(sim.contact_model().wall_contacts().count[0] == 0);
  }
  UNSCOPED_INFO("free fall: worst relative position error " << worst_position << ", velocity " << worst_velocity);
  CHECK(worst_time < 1e-12);
  CHECK(worst_position < 1e-9);
  CHECK(worst_velocity < 1e-9);
  // Spin is untouched in flight.
  CHECK((sim.particles().spin[0] - w0).norm() == 0.0);
  CHECK(sim.particles().spin[1].norm() == 0.0);
  // Mechanical energy is conserved (to rounding) and nothing is dissipated.
  const EnergyReport e = sim.energy();
  for (const auto& [name, joules] : e.dissipated) {
    INFO("mechanism " << name);
    CHECK(joules == 0.0);
  }
}

// The half-steps on several threads: 6,000 balls (each thread's block then runs its own part of the
// kick, drift and the claims of its cache lines for writing, dem/simulation.cpp) fall apart from one
// another. Each must follow its parabola as in the test above, and the state must be that of one
// thread bit for bit: with no contact, nothing in a step depends on how the balls are shared out.
TEST_CASE("verification: 6000 balls in free fall on two threads follow their parabolas and the one-thread run bit for bit",
          "[verification][fast]") {
  const SerialScope restore_thread_count;
  const Vector3 g(0.0, 0.0, -9.81);
  const auto run = [&g](int threads) {
    Particles p;
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 20; ++j)
        for (int k = 0; k < 15; ++k)  // 3 m apart, radius 0.4 m: no two ever touch
          p.add(ball(Vector3(3.0 * i, 3.0 * j, 100.0 + 3.0 * k), Vector3(0.1 * i, -0.05 * j, 0.2 * k), 0.4));
    ContactSetup cs;
    SimulationSettings s;
    s.time_step = 1e-3;
    s.threads = threads;
    Simulation sim(std::move(p), {}, cs, effects_of(gravity(g)), s);
    sim.run_steps(1000);
    return sim;
  };
  const Simulation one = run(1), two = run(2);
  REQUIRE(two.particles().size() == 6000);
  const double t = two.time();
  double worst_position = 0.0;
  std::size_t differing = 0;
  for (std::size_t b = 0; b < two.particles().size(); ++b) {
    const int i = static_cast<int>(b / 300), j = static_cast<int>(b / 15 % 20), k = static_cast<int>(b % 15);
    const Vector3 x0(3.0 * i, 3.0 * j, 100.0 + 3.0 * k), v0(0.1 * i, -0.05 * j, 0.2 * k);
    const Vector3 exact = x0 + v0 * t + 0.5 * g * t * t;
    worst_position = std::max(worst_position, (two.particles().position[b] - exact).norm() / (exact - x0).norm());
    differing += two.particles().position[b] != one.particles().position[b] || two.particles().velocity[b] != one.particles().velocity[b];
  }
  UNSCOPED_INFO("6,000 balls in free fall, two threads: worst relative position error " << worst_position);
  CHECK(worst_position < 1e-9);
  CHECK(differing == 0);
}
