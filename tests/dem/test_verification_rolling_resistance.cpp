// Verification 6 (paper 2.3, Eqs. 9-16): rolling resistance by sag u on a flat
// wall, as implemented in dem/effects.cpp.
//
// After each step's integration the effect removes from the rolling spin
//   d_omega = (N / m) c_rr dt / (r (r_rr - 2/5 r)),  c_rr = sqrt(2 r u - u^2),
//   r_rr = r - u (= sqrt(r^2 - c_rr^2), paper below Eq. 14),
// i.e. it decelerates the spin alone at the rate rho = (N/m) c_rr / (r (r_rr - 2/5 r)).
// The contact friction then couples translation and rotation: rolling without
// slip, with F the friction force on the ball (backwards),
//   m dv/dt = -F,  I domega/dt = F r - I rho,  dv/dt = r domega/dt,
// so (m + I/r^2) dv/dt = -I rho / r, and with I = 2/5 m r^2
//   dv/dt = -(2/7) r rho.
// On flat ground N = m g, so the deceleration is constant,
//   a = (2/7) g c_rr / (r_rr - 2/5 r),
// and a ball started rolling at v0 (spin v0/r) stops after v0^2 / (2 a).
// The friction force needed is F = m a; the tangential spring starts unloaded
// and overshoots to 2 F, so mu > 2 a / g keeps the ball rolling throughout.
// (Note: the paper's Eq. 14 is meant as the whole angular deceleration,
// r d_omega/dt = g c_rr / (r_rr - 2/5 r); applied to the spin alone, as PFC's
// FISH and this engine do, the ball decelerates at 2/7 of that.)
// Within 1 %.
#include "test_verification_common.hpp"

#include <catch2/catch_test_macros.hpp>

#include <Eigen/Dense>

using namespace talus::dem;
using namespace talus::dem::verification;

namespace {

constexpr double g = 9.81;

double implied_deceleration(double r, double sag) {
  const double c_rr = std::sqrt(2.0 * r * sag - sag * sag);
  const double r_rr = r - sag;
  return 2.0 / 7.0 * g * c_rr / (r_rr - 0.4 * r);
}

struct RollOut {
  double distance = 0;      // m, where the forward velocity first reaches zero (interpolated)
  double time = 0;          // s
  double deceleration = 0;  // m/s^2, least-squares slope of v(t) over the roll
  double slipped = 0;       // J dissipated by Coulomb slip: 0 when the ball rolled throughout
  double energy_error = 0;  // |E_total(end) - E_total(0)| / E_kinetic(0)
  bool stopped = false;
};

RollOut roll_out(double r, double sag, double v0) {
  const double density = 2650.0, kn = 1e8;
  const double m = sphere_mass(r, density);
  Particles p;
  p.add(ball({0, 0, r - m * g / kn}, {v0, 0, 0}, r, density, {0, v0 / r, 0}));  // static overlap, rolling without slip
  std::vector<Wall> walls{make_plane_wall("ground", {0, 0, 0}, {0, 0, 1})};
  ContactSetup cs;
  cs.ball_wall.normal_stiffness = kn;
  cs.ball_wall.shear_stiffness = kn;
  cs.ball_wall.friction = 3.0;  // > 2 a / g for every case below
  SimulationSettings s;
  s.safety_factor = 0.1;
  Simulation sim(std::move(p), std::move(walls), cs, effects_of(gravity({0, 0, -g}), rolling_resistance(sag)), s);
  sim.step(true);
  const double e0 = sim.energy().total(), kinetic0 = 0.5 * m * v0 * v0 * 1.4;
  RollOut out;
  double previous_x = sim.particles().position[0].x(), previous_v = sim.particles().velocity[0].x(),
         previous_t = sim.time();
  const auto limit = static_cast<std::uint64_t>(10.0 * v0 / implied_deceleration(r, sag) / sim.time_step());
  std::vector<double> times, speeds;
  for (std::uint64_t n = 0; n < limit; ++n) {
    sim.step(n % 20 == 0);
    const double x = sim.particles().position[0].x(), v = sim.particles().velocity[0].x(), t = sim.time();
    if (n % 20 == 0) {
      times.push_back(t);
      speeds.push_back(v);
    }
    if (v <= 0.0) {
      const double f = previous_v / (previous_v - v);
      out.distance = previous_x + f * (x - previous_x);
      out.time = previous_t + f * (t - previous_t);
      out.stopped = true;
      break;
    }
    previous_x = x;
    previous_v = v;
    previous_t = t;
  }
  // v(t) = v0 - a t: fitted over the middle 80 % of the roll (away from the start-up of the spring and the stop).
  const std::size_t first = times.size() / 10, count = times.size() * 8 / 10;
  Eigen::MatrixXd design(count, 2);
  Eigen::VectorXd speed(count);
  for (std::size_t k = 0; k < count; ++k) {
    design.row(static_cast<Eigen::Index>(k)) << 1.0, times[first + k];
    speed[static_cast<Eigen::Index>(k)] = speeds[first + k];
  }
  out.deceleration = -design.colPivHouseholderQr().solve(speed)[1];
  sim.step(true);
  out.slipped = sim.energy().dissipated.at("slip");
  out.energy_error = std::abs(sim.energy().total() - e0) / kinetic0;
  return out;
}

}  // namespace

TEST_CASE("verification: rolling resistance by sag: stopping distance v0^2 / (2 a), a = 2/7 g c_rr / (r_rr - 0.4 r), within 1 %",
          "[verification][fast]") {
  const SerialScope serial;
  struct Case {
    double r, sag, v0;
  };
  for (const Case c : {Case{0.8, 0.25, 4.0}, Case{1.6, 0.25, 4.0}, Case{0.8, 0.05, 3.0}, Case{1.0, 0.01, 2.0}}) {
    const double a = implied_deceleration(c.r, c.sag);
    const double expected = c.v0 * c.v0 / (2.0 * a);
    const RollOut run = roll_out(c.r, c.sag, c.v0);
    INFO("r = " << c.r << " m, sag = " << c.sag << " m, v0 = " << c.v0 << " m/s: stopped after " << run.distance << " m (expected "
                << expected << "), deceleration " << run.deceleration << " (expected " << a << "), slip dissipation " << run.slipped
                << " J, energy ledger error " << run.energy_error);
    UNSCOPED_INFO("rolling resistance r=" << c.r << " sag=" << c.sag << " distance=" << run.distance << " expected=" << expected
                                          << " err=" << relative_error(run.distance, expected)
                                          << " a err=" << relative_error(run.deceleration, a) << " energy err=" << run.energy_error);
    REQUIRE(run.stopped);
    CHECK(relative_error(run.distance, expected) < 0.01);
    CHECK(relative_error(run.deceleration, a) < 0.01);
    CHECK(run.slipped == 0.0);          // it rolled: the friction limit was never reached
    CHECK(run.energy_error < 1e-3);     // the effect's dissipation is in the ledger
  }
}

TEST_CASE("verification: rolling resistance by sag: with one sag a 1.6 m ball rolls further than a 0.8 m one by the predicted ratio, within 1 %",
          "[verification][fast]") {
  const SerialScope serial;
  const double sag = 0.25, v0 = 4.0;
  const RollOut small = roll_out(0.8, sag, v0), large = roll_out(1.6, sag, v0);
  REQUIRE(small.stopped);
  REQUIRE(large.stopped);
  const double expected = implied_deceleration(0.8, sag) / implied_deceleration(1.6, sag);  // = d(1.6) / d(0.8)
  const double measured = large.distance / small.distance;
  INFO("distance ratio " << measured << " (expected " << expected << ")");
  UNSCOPED_INFO("rolling resistance ratio=" << measured << " expected=" << expected
                                            << " err=" << relative_error(measured, expected));
  CHECK(measured > 1.0);  // paper 2.3: larger blocks run further with the same sag
  CHECK(relative_error(measured, expected) < 0.01);
}
