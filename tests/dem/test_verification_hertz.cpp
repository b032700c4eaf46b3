// Verification 3: Hertz sphere-plane impact, undamped.
// Energy balance m* v^2 / 2 = int_0^d 4/3 E* sqrt(R*) x^1.5 dx = 8/15 E* sqrt(R*) d^2.5 gives
//   d_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5),  F_max = 4/3 E* sqrt(R*) d_max^1.5,
// and the duration t_c = 2 (d_max / v) int_0^1 dx / sqrt(1 - x^(5/2))
//   = 2 (d_max / v) Gamma(2/5) Gamma(1/2) / (5/2 Gamma(9/10)) = 2.9432 d_max / v
//   = 2.868 (m*^2 / (R* E*^2 v))^(1/5).
// E* = 1 / ((1 - nu_b^2)/E_b + (1 - nu_w^2)/E_w), the ball's moduli from ball_ball,
// the wall's from ball_wall; R* = r and m* = m against a wall. All within 2 %.
#include "test_verification_common.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::verification;

TEST_CASE("verification: Hertz sphere-plane impact: peak force, peak overlap and duration within 2 %", "[verification][fast]") {
  const SerialScope serial;
  const double r = 0.5, density = 2650.0;
  const double e_ball = 1e10, nu_ball = 0.25, e_wall = 5e10, nu_wall = 0.2;
  const double e_star = 1.0 / ((1 - nu_ball * nu_ball) / e_ball + (1 - nu_wall * nu_wall) / e_wall);
  const double m = sphere_mass(r, density);
  for (const char* tangential : {"mindlin", "none"})
    for (const double v : {0.5, 2.0, 8.0}) {
      Particles p;
      p.add(ball({0, 0, r + 1e-3}, {0, 0, -v}, r, density));
      std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})};
      ContactSetup cs;
      cs.normal_law = "hertz";
      cs.tangential_law = tangential;
      cs.ball_ball.youngs_modulus = e_ball;
      cs.ball_ball.poisson_ratio = nu_ball;
      cs.ball_wall.youngs_modulus = e_wall;
      cs.ball_wall.poisson_ratio = nu_wall;
      SimulationSettings s;
      s.safety_factor = 0.01;  // of the Rayleigh step
      Simulation sim(std::move(p), std::move(walls), cs, {}, s);
      const ImpactRecord rec = run_impact(sim, ball_plane_probe(Vector3::UnitZ()), 10000000);

      const double d_max = std::pow(15.0 * m * v * v / (16.0 * e_star * std::sqrt(r)), 0.4);
      const double f_max = 4.0 / 3.0 * e_star * std::sqrt(r) * std::pow(d_max, 1.5);
      const double integral = std::tgamma(0.4) * std::tgamma(0.5) / (2.5 * std::tgamma(0.9));
      const double t_c = 2.0 * integral * d_max / v;
      const double t_c_approx = 2.868 * std::pow(m * m / (r * e_star * e_star * v), 0.2);
      INFO("tangential " << tangential << ", v = " << v << " m/s: d_max " << rec.peak_overlap << " vs " << d_max << ", F_max "
                         << rec.peak_force << " vs " << f_max << ", t_c " << rec.duration << " vs " << t_c << " ("
                         << rec.steps << " steps)");
      UNSCOPED_INFO("hertz " << tangential << " v=" << v << " err d_max=" << relative_error(rec.peak_overlap, d_max)
                             << " F_max=" << relative_error(rec.peak_force, f_max)
                             << " t_c=" << relative_error(rec.duration, t_c) << " e=" << rec.restitution);
      REQUIRE(rec.separated);
      CHECK(relative_error(t_c_approx, t_c) < 1e-3);  // the two forms of the duration agree
      CHECK(relative_error(rec.peak_overlap, d_max) < 0.02);
      CHECK(relative_error(rec.peak_force, f_max) < 0.02);
      CHECK(relative_error(rec.duration, t_c) < 0.02);
      CHECK(relative_error(rec.restitution, 1.0) < 1e-3);  // undamped: elastic
    }
}

// Two equal balls head-on: R* = r/2, m* = m/2, E* = E / (2 (1 - nu^2)) from the
// ball-ball moduli; the relative speed v gives the same formulas. Within 2 %.
TEST_CASE("verification: Hertz ball-ball head-on impact: peak force, peak overlap and duration within 2 %", "[verification][fast]") {
  const SerialScope serial;
  const double r = 0.5, density = 2650.0, youngs = 2e10, nu = 0.3;
  const double e_star = youngs / (2.0 * (1.0 - nu * nu)), r_star = r / 2.0, m_star = sphere_mass(r, density) / 2.0;
  for (const double v : {1.0, 6.0}) {
    Particles p;
    p.add(ball({-r - 1e-3, 0, 0}, {0.5 * v, 0, 0}, r, density));
    p.add(ball({r + 1e-3, 0, 0}, {-0.5 * v, 0, 0}, r, density));
    ContactSetup cs;
    cs.normal_law = "hertz";
    cs.tangential_law = "mindlin";
    cs.ball_ball.youngs_modulus = youngs;
    cs.ball_ball.poisson_ratio = nu;
    SimulationSettings s;
    s.safety_factor = 0.01;
    Simulation sim(std::move(p), {}, cs, {}, s);
    const ImpactRecord rec = run_impact(sim, ball_ball_probe(), 10000000);
    const double d_max = std::pow(15.0 * m_star * v * v / (16.0 * e_star * std::sqrt(r_star)), 0.4);
    const double f_max = 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(d_max, 1.5);
    const double t_c = 2.0 * std::tgamma(0.4) * std::tgamma(0.5) / (2.5 * std::tgamma(0.9)) * d_max / v;
    INFO("v = " << v << " m/s: d_max " << rec.peak_overlap << " vs " << d_max << ", F_max " << rec.peak_force << " vs " << f_max
                << ", t_c " << rec.duration << " vs " << t_c);
    UNSCOPED_INFO("hertz ball-ball v=" << v << " err d_max=" << relative_error(rec.peak_overlap, d_max)
                                       << " F_max=" << relative_error(rec.peak_force, f_max)
                                       << " t_c=" << relative_error(rec.duration, t_c) << " e=" << rec.restitution);
    REQUIRE(rec.separated);
    CHECK(relative_error(rec.peak_overlap, d_max) < 0.02);
    CHECK(relative_error(rec.peak_force, f_max) < 0.02);
    CHECK(relative_error(rec.duration, t_c) < 0.02);
    CHECK(relative_error(rec.restitution, 1.0) < 1e-3);
  }
}
