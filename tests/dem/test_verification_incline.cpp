// Verification 4 (paper 2.3-2.4): a ball released from rest on an incline of
// angle theta (a plane wall with a tilted normal, gravity straight down).
// Rolling without slip: m a = m g sin(theta) - F, I a / r = F r with
// I = 2/5 m r^2, so a = 5/7 g sin(theta) and F = 2/7 m g sin(theta); it needs
// F <= mu N = mu m g cos(theta), i.e. mu >= 2/7 tan(theta). Otherwise the ball
// slides with a = g (sin(theta) - mu cos(theta)) while its spin grows at
// 5 mu g cos(theta) / (2 r).
// The tangential spring starts unloaded and oscillates about its rolling value
// (undamped), so the acceleration is fitted by least squares to the distance
// travelled over a long run (s = s0 + v0 t + a t^2 / 2). Within 1 %.
#include "test_verification_common.hpp"

#include <catch2/catch_test_macros.hpp>

#include <Eigen/Dense>

using namespace talus::dem;
using namespace talus::dem::verification;

namespace {

struct InclineRun {
  double acceleration;      // m/s^2, fitted along the slope
  double spin_acceleration; // rad/s^2, fitted
  double final_speed, final_spin;
  bool stayed_in_contact = true;
};

InclineRun run_incline(double theta, double friction, double duration) {
  const double r = 0.5, density = 2650.0, g = 9.81, kn = 1e8;
  const double m = sphere_mass(r, density);
  const Vector3 normal(std::sin(theta), 0.0, std::cos(theta));  // the slope z = -x tan(theta) descends towards +x
  const Vector3 down_slope(std::cos(theta), 0.0, -std::sin(theta));
  const Vector3 axis = normal.cross(down_slope);  // rolling down the slope: spin = +(v / r) about this axis
  // Start at the static normal overlap m g cos(theta) / k_n: no normal oscillation.
  const double overlap = m * g * std::cos(theta) / kn;
  Particles p;
  p.add(ball((r - overlap) * normal, Vector3::Zero(), r, density));
  std::vector<Wall> walls{make_plane_wall("slope", {0, 0, 0}, normal)};
  ContactSetup cs;
  cs.ball_wall.normal_stiffness = kn;
  cs.ball_wall.shear_stiffness = kn;
  cs.ball_wall.friction = friction;
  SimulationSettings s;
  s.safety_factor = 0.1;
  Simulation sim(std::move(p), std::move(walls), cs, effects_of(gravity({0, 0, -g})), s);

  // Least squares of s(t) against (1, t, t^2 / 2) and of the spin about the rolling axis against (1, t).
  const int samples = 400;
  const auto steps = static_cast<std::uint64_t>(duration / sim.time_step());
  const std::uint64_t every = std::max<std::uint64_t>(1, steps / samples);
  Eigen::MatrixXd design(samples, 3);
  Eigen::VectorXd distance(samples), spin(samples);
  InclineRun out{};
  int row = 0;
  for (std::uint64_t n = 1; n <= steps && row < samples; ++n) {
    sim.step();
    if (sim.contact_model().wall_contacts().count[0] == 0) out.stayed_in_contact = false;
    if (n % every != 0) continue;
    const double t = sim.time();
    design.row(row) << 1.0, t, 0.5 * t * t;
    distance[row] = sim.particles().position[0].dot(down_slope);
    spin[row] = sim.particles().spin[0].dot(axis);
    ++row;
  }
  design.conservativeResize(row, 3);
  distance.conservativeResize(row);
  spin.conservativeResize(row);
  out.acceleration = design.colPivHouseholderQr().solve(distance)[2];
  const Eigen::MatrixXd linear = design.leftCols(2);  // omega = omega0 + alpha t
  out.spin_acceleration = linear.colPivHouseholderQr().solve(spin)[1];
  out.final_speed = sim.particles().velocity[0].dot(down_slope);
  out.final_spin = sim.particles().spin[0].dot(axis);
  return out;
}

}  // namespace

TEST_CASE("verification: ball on an incline rolls with a = 5/7 g sin(theta) when mu >= 2/7 tan(theta), within 1 %",
          "[verification][fast]") {
  const SerialScope serial;
  const double g = 9.81, r = 0.5;
  for (const double degrees : {10.0, 30.0, 45.0}) {
    const double theta = degrees * pi / 180.0;
    // mu well above 2/7 tan(theta): the spring's start-up overshoot (up to twice the rolling force) must not slip either.
    const double friction = 1.0 * std::tan(theta);
    const InclineRun run = run_incline(theta, friction, 2.0);
    const double expected = 5.0 / 7.0 * g * std::sin(theta);
    INFO("theta = " << degrees << " deg, mu = " << friction << ": a = " << run.acceleration << " (expected " << expected
                    << "), spin acceleration " << run.spin_acceleration << " (expected " << expected / r << ")");
    UNSCOPED_INFO("incline rolling theta=" << degrees << " a=" << run.acceleration << " expected=" << expected
                                           << " err=" << relative_error(run.acceleration, expected));
    REQUIRE(run.stayed_in_contact);
    CHECK(relative_error(run.acceleration, expected) < 0.01);
    CHECK(relative_error(run.spin_acceleration, expected / r) < 0.01);
    CHECK(relative_error(run.final_spin * r, run.final_speed) < 0.01);  // no slip: v = omega r
  }
}

TEST_CASE("verification: ball on an incline slides with a = g (sin(theta) - mu cos(theta)) when mu < 2/7 tan(theta), within 1 %",
          "[verification][fast]") {
  const SerialScope serial;
  const double g = 9.81, r = 0.5;
  for (const double degrees : {20.0, 30.0, 45.0}) {
    const double theta = degrees * pi / 180.0;
    for (const double fraction : {0.0, 0.3, 0.7}) {  // mu as a fraction of the rolling threshold 2/7 tan(theta)
      const double friction = fraction * 2.0 / 7.0 * std::tan(theta);
      const InclineRun run = run_incline(theta, friction, 2.0);
      const double expected = g * (std::sin(theta) - friction * std::cos(theta));
      const double expected_spin = 2.5 * friction * g * std::cos(theta) / r;
      INFO("theta = " << degrees << " deg, mu = " << friction << ": a = " << run.acceleration << " (expected " << expected
                      << "), spin acceleration " << run.spin_acceleration << " (expected " << expected_spin << ")");
      UNSCOPED_INFO("incline sliding theta=" << degrees << " mu=" << friction << " a=" << run.acceleration << " expected="
                                             << expected << " err=" << relative_error(run.acceleration, expected));
      REQUIRE(run.stayed_in_contact);
      CHECK(relative_error(run.acceleration, expected) < 0.01);
      if (friction > 0.0) CHECK(relative_error(run.spin_acceleration, expected_spin) < 0.01);
      else CHECK(std::abs(run.final_spin) < 1e-9);
    }
  }
}
