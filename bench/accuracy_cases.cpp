// The analytic cases of the accuracy–cost study (see accuracy_cases.hpp): the
// scenes of the verification tests in tests/dem/, built through the same
// engine API, with the scene's own time step factor, skin, stiffnesses,
// restitution and sag instead of the tests' fine settings.
#include "bench/accuracy_cases.hpp"

#include "dem/contact_setup.hpp"
#include "dem/effects.hpp"
#include "dem/particles.hpp"
#include "dem/simulation.hpp"
#include "dem/walls.hpp"

#include <Eigen/Dense>

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>

namespace talus::bench {
namespace {

using dem::Vector3;
using Clock = std::chrono::steady_clock;
constexpr double g = 9.81;  // m/s²
constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

dem::BallDefinition ball(const Vector3& position, const Vector3& velocity, const AnalyticSettings& s, const Vector3& spin = Vector3::Zero()) {
  dem::BallDefinition b;
  b.position = position;
  b.velocity = velocity;
  b.spin = spin;
  b.radius = s.radius;
  b.density = s.density;
  return b;
}

std::vector<std::unique_ptr<dem::Effect>> effects(bool with_gravity, double sag) {
  std::vector<std::unique_ptr<dem::Effect>> out;
  if (with_gravity) {
    dem::EffectParameters parameters;
    parameters.vectors["acceleration"] = Vector3(0.0, 0.0, -g);
    out.push_back(dem::make_effect("gravity", parameters));
  }
  if (sag > 0.0) {
    dem::EffectParameters parameters;
    parameters.numbers["sag"] = sag;
    out.push_back(dem::make_effect("rolling_resistance", parameters));
  }
  return out;
}

dem::SimulationSettings simulation_settings(const AnalyticSettings& s) {
  dem::SimulationSettings settings;
  settings.safety_factor = s.safety_factor;
  settings.skin = s.skin;
  settings.threads = 1;
  return settings;
}

dem::ContactSetup contact_setup(const AnalyticSettings& s, double wall_friction) {
  dem::ContactSetup setup;
  setup.ball_wall.normal_stiffness = s.wall_normal_stiffness;
  setup.ball_wall.shear_stiffness = s.wall_shear_stiffness;
  setup.ball_wall.friction = wall_friction;
  setup.ball_ball.normal_stiffness = s.ball_normal_stiffness;
  setup.ball_ball.shear_stiffness = s.ball_shear_stiffness;
  return setup;
}

AnalyticResult result(std::string name, std::string quantity, double measured, double exact, Clock::time_point start,
                      unsigned long long steps) {
  const double error = std::isfinite(measured) ? std::abs(measured - exact) / std::abs(exact) : not_a_number;
  return {std::move(name), std::move(quantity), measured, exact, error, std::chrono::duration<double>(Clock::now() - start).count(), steps};
}

// Steps until the overlap, once positive, is negative again, then three more;
// returns -(approach velocity after) / (approach velocity before), NaN if it never separated.
double impact_restitution(dem::Simulation& sim, const std::function<double()>& overlap, const std::function<double()>& approach,
                          unsigned long long& steps) {
  const double approach_in = approach();
  bool touched = false;
  int after = 0;
  for (steps = 0; steps < 10000000ULL && after < 3; ++steps) {
    sim.step();
    if (overlap() > 0.0) touched = true;
    else if (touched) ++after;
  }
  return after >= 3 ? -approach() / approach_in : not_a_number;
}

AnalyticResult restitution_on_plane(const AnalyticSettings& s) {
  const auto start = Clock::now();
  dem::Particles particles;
  particles.add(ball({0, 0, 1.01 * s.radius}, {0, 0, -s.impact_speed}, s));
  dem::ContactSetup setup = contact_setup(s, 0.5);
  setup.viscous_damping = true;
  setup.ball_wall.normal_damping_ratio = dem::damping_ratio_from_restitution(s.wall_restitution);
  dem::Simulation sim(std::move(particles), {dem::make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})}, setup, {}, simulation_settings(s));
  unsigned long long steps = 0;
  const double e = impact_restitution(
      sim, [&] { return sim.particles().radius[0] - sim.particles().position[0].z(); }, [&] { return -sim.particles().velocity[0].z(); }, steps);
  return result("restitution_ball_wall", "restitution e of a ball dropped on a plane", e, s.wall_restitution, start, steps);
}

AnalyticResult restitution_head_on(const AnalyticSettings& s) {
  const auto start = Clock::now();
  dem::Particles particles;
  particles.add(ball({-1.01 * s.radius, 0, 0}, {0.5 * s.impact_speed, 0, 0}, s));
  particles.add(ball({1.01 * s.radius, 0, 0}, {-0.5 * s.impact_speed, 0, 0}, s));
  dem::ContactSetup setup = contact_setup(s, 0.5);
  setup.viscous_damping = true;
  setup.ball_ball.normal_damping_ratio = dem::damping_ratio_from_restitution(s.ball_restitution);
  dem::Simulation sim(std::move(particles), {}, setup, {}, simulation_settings(s));
  const auto& q = sim.particles();
  unsigned long long steps = 0;
  const double e = impact_restitution(
      sim, [&] { return q.radius[0] + q.radius[1] - (q.position[1] - q.position[0]).norm(); },
      [&] { return (q.velocity[0] - q.velocity[1]).dot((q.position[1] - q.position[0]).normalized()); }, steps);
  return result("restitution_ball_ball", "restitution e of a head-on ball-ball impact", e, s.ball_restitution, start, steps);
}

// From rest at the static overlap; a least-squares fit of s(t) = s0 + v0 t + a t²/2 over 2 s (as the verification test).
AnalyticResult incline_rolling(const AnalyticSettings& s) {
  const auto start = Clock::now();
  const double theta = s.incline_degrees * std::numbers::pi / 180.0;
  const Vector3 normal(std::sin(theta), 0.0, std::cos(theta)), down_slope(std::cos(theta), 0.0, -std::sin(theta));
  const double overlap = dem::sphere_mass(s.radius, s.density) * g * std::cos(theta) / s.wall_normal_stiffness;
  dem::Particles particles;
  particles.add(ball((s.radius - overlap) * normal, Vector3::Zero(), s));
  // mu = tan(theta), well above the rolling threshold 2/7 tan(theta) (the spring's start-up overshoot must not slip).
  dem::Simulation sim(std::move(particles), {dem::make_plane_wall("slope", {0, 0, 0}, normal)}, contact_setup(s, std::tan(theta)),
                      effects(true, 0.0), simulation_settings(s));
  const auto steps = static_cast<unsigned long long>(std::ceil(2.0 / sim.time_step()));
  const int samples = 400;
  const unsigned long long every = std::max(1ULL, steps / samples);
  Eigen::MatrixXd design(samples, 3);
  Eigen::VectorXd distance(samples);
  int row = 0;
  for (unsigned long long n = 1; n <= steps; ++n) {
    sim.step();
    if (n % every != 0 || row >= samples) continue;
    const double t = sim.time();
    design.row(row) << 1.0, t, 0.5 * t * t;
    distance[row++] = sim.particles().position[0].dot(down_slope);
  }
  const double a = design.topRows(row).colPivHouseholderQr().solve(distance.head(row))[2];
  return result("incline_rolling", "acceleration of a ball rolling down the incline, m/s²", a, 5.0 / 7.0 * g * std::sin(theta), start, steps);
}

// Started rolling without slip at the static overlap; the distance where the forward speed first reaches zero.
AnalyticResult rolling_resistance(const AnalyticSettings& s) {
  const auto start = Clock::now();
  const double r = s.radius, c_rr = std::sqrt(2.0 * r * s.sag - s.sag * s.sag), r_rr = r - s.sag;
  const double deceleration = 2.0 / 7.0 * g * c_rr / (r_rr - 0.4 * r);
  const double v0 = s.rolling_speed, m = dem::sphere_mass(r, s.density);
  dem::Particles particles;
  particles.add(ball({0, 0, r - m * g / s.wall_normal_stiffness}, {v0, 0, 0}, s, {0, v0 / r, 0}));
  // mu = 3 (as the verification test): far above the 2 a / g rolling needs, so it never slips.
  dem::Simulation sim(std::move(particles), {dem::make_plane_wall("ground", {0, 0, 0}, {0, 0, 1})}, contact_setup(s, 3.0),
                      effects(true, s.sag), simulation_settings(s));
  const auto limit = static_cast<unsigned long long>(10.0 * v0 / deceleration / sim.time_step());
  double previous_x = sim.particles().position[0].x(), previous_v = v0, distance = not_a_number;
  unsigned long long n = 0;
  for (; n < limit; ++n) {
    sim.step();
    const double x = sim.particles().position[0].x(), v = sim.particles().velocity[0].x();
    if (v <= 0.0) {
      distance = previous_x + previous_v / (previous_v - v) * (x - previous_x);
      break;
    }
    previous_x = x;
    previous_v = v;
  }
  return result("rolling_resistance", "stopping distance of a ball rolling on flat ground with sag, m", distance,
                v0 * v0 / (2.0 * deceleration), start, n);
}

}  // namespace

std::vector<AnalyticResult> run_analytic_cases(const AnalyticSettings& settings) {
  std::vector<AnalyticResult> results{restitution_on_plane(settings), restitution_head_on(settings), incline_rolling(settings)};
  if (settings.sag > 0.0) results.push_back(rolling_resistance(settings));
  return results;
}

}  // namespace talus::bench
