// Verification 2 (paper 2.2, Eqs. 5-8): the linear spring-dashpot impact.
//
// Full dashpot mode: the overlap obeys m* d'' + C d' + k d = 0 while d > 0,
// with C = 2 beta sqrt(m* k) (Eq. 7), so d(t) = v/omega_d e^(-beta omega_n t)
// sin(omega_d t), omega_n = sqrt(k/m*), omega_d = omega_n sqrt(1 - beta^2). The
// overlap returns to zero at t_c = pi/omega_d (the contact duration) with the
// velocity e^(-beta omega_n t_c) times the incoming one, so
//   e = exp(-pi beta / sqrt(1 - beta^2)).
// Ball-wall: k is the contact's stiffness and m* = m. Ball-ball: each ball's
// stiffness k in series gives k/2, and m* = m/2 for equal balls, so
// omega_n = sqrt(k/m) again.
// No-tension mode: the total force is clipped at zero, the ball leaves the
// spring when k d + C d' = 0, before d = 0, and keeps a larger share of its
// velocity; there is no simple closed form, so the e(beta) table is recorded
// and checked to be monotonic and at least the full-mode value.
#include "test_verification_common.hpp"

#include <catch2/catch_test_macros.hpp>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

using namespace talus::dem;
using namespace talus::dem::verification;

namespace {

constexpr double radius = 0.5, density = 2650.0, stiffness = 1e7, speed = 1.0;
// Time step = undamped contact time / 2000. In full mode the force is
// discontinuous at separation (it is -C v_out when the overlap reaches zero),
// so the measured e carries an error first order in dt, about 2 beta pi / N
// of e for N steps per contact: measured at beta = 0.7, 2.6 % at N = 314
// (safety 0.01 x sqrt(m/k)), 0.57 % at 1000, 0.22 % at 2000, 0.07 % at 8000.
constexpr double steps_per_contact = 2000.0;

double ball_mass() { return sphere_mass(radius, density); }

ImpactRecord drop_on_plane(double beta, NormalDashpotMode mode) {
  Particles p;
  p.add(ball({0, 0, radius + 0.01}, {0, 0, -speed}, radius, density));
  std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})};
  ContactSetup cs;
  cs.ball_wall.normal_stiffness = stiffness;
  cs.ball_wall.shear_stiffness = stiffness;
  cs.viscous_damping = true;
  cs.dashpot_mode = mode;
  cs.ball_wall.normal_damping_ratio = beta;
  SimulationSettings s;
  s.time_step = pi * std::sqrt(ball_mass() / stiffness) / steps_per_contact;
  Simulation sim(std::move(p), std::move(walls), cs, {}, s);
  return run_impact(sim, ball_plane_probe(Vector3::UnitZ()), 1000000);
}

ImpactRecord head_on(double beta, NormalDashpotMode mode) {
  Particles p;
  p.add(ball({-radius - 0.01, 0, 0}, {speed, 0, 0}, radius, density));
  p.add(ball({radius + 0.01, 0, 0}, {-speed, 0, 0}, radius, density));
  ContactSetup cs;
  cs.ball_ball.normal_stiffness = stiffness;  // of one ball: the contact has stiffness/2
  cs.ball_ball.shear_stiffness = stiffness;
  cs.ball_wall = cs.ball_ball;
  cs.viscous_damping = true;
  cs.dashpot_mode = mode;
  cs.ball_ball.normal_damping_ratio = beta;
  SimulationSettings s;
  // omega_n = sqrt((k/2) / (m/2)) = sqrt(k/m)
  s.time_step = pi * std::sqrt(ball_mass() / stiffness) / steps_per_contact;
  Simulation sim(std::move(p), {}, cs, {}, s);
  return run_impact(sim, ball_ball_probe(), 1000000);
}

double full_mode_duration(double beta) { return pi / (std::sqrt(stiffness / ball_mass()) * std::sqrt(1.0 - beta * beta)); }

}  // namespace

TEST_CASE("verification: linear dashpot restitution e = exp(-pi beta/sqrt(1-beta^2)) within 1 %, duration within 2 % (full mode)",
          "[verification][fast]") {
  const SerialScope serial;
  for (const double beta : {0.0, 0.1, 0.3, 0.5, 0.7}) {
    const double e_expected = std::exp(-pi * beta / std::sqrt(1.0 - beta * beta));
    CHECK(relative_error(restitution_from_damping_ratio(beta), e_expected) < 1e-12);
    const double t_expected = full_mode_duration(beta);
    for (const bool wall : {true, false}) {
      const ImpactRecord r = wall ? drop_on_plane(beta, NormalDashpotMode::full) : head_on(beta, NormalDashpotMode::full);
      INFO((wall ? "ball-plane" : "ball-ball") << ", beta = " << beta << ": e = " << r.restitution << " (expected "
                                                << e_expected << "), t_c = " << r.duration << " s (expected " << t_expected << ")");
      UNSCOPED_INFO((wall ? "ball-plane" : "ball-ball") << " full beta=" << beta << " e=" << r.restitution << " expected="
                                                         << e_expected << " err=" << relative_error(r.restitution, e_expected)
                                                         << " t_c err=" << relative_error(r.duration, t_expected));
      REQUIRE(r.separated);
      CHECK(relative_error(r.restitution, e_expected) < 0.01);
      CHECK(relative_error(r.duration, t_expected) < 0.02);
    }
  }
}

TEST_CASE("verification: restitution given through damping_ratio_from_restitution is met within 1 %", "[verification][fast]") {
  const SerialScope serial;
  for (const double e : {0.1, 0.25, 0.5, 0.75, 0.9, 1.0}) {
    const double beta = damping_ratio_from_restitution(e);
    CHECK(relative_error(restitution_from_damping_ratio(beta), e) < 1e-12);
    for (const bool wall : {true, false}) {
      const ImpactRecord r = wall ? drop_on_plane(beta, NormalDashpotMode::full) : head_on(beta, NormalDashpotMode::full);
      INFO((wall ? "ball-plane" : "ball-ball") << ", e given " << e << ", beta " << beta << ", measured " << r.restitution);
      REQUIRE(r.separated);
      CHECK(relative_error(r.restitution, e) < 0.01);
    }
  }
}

TEST_CASE("verification: no-tension dashpot: e(beta) recorded, monotonic decreasing and >= the full-mode value",
          "[verification][fast]") {
  const SerialScope serial;
  const std::vector<double> betas{0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
  std::ostringstream table;
  table << "beta,e_full_analytic,e_full_wall,e_no_tension_wall,e_no_tension_ball_ball,contact_time_no_tension_wall_s\n";
  double previous_wall = 2.0, previous_pair = 2.0;
  for (const double beta : betas) {
    const ImpactRecord full = drop_on_plane(beta, NormalDashpotMode::full);
    const ImpactRecord clipped = drop_on_plane(beta, NormalDashpotMode::no_tension);
    const ImpactRecord pair = head_on(beta, NormalDashpotMode::no_tension);
    REQUIRE(full.separated);
    REQUIRE(clipped.separated);
    REQUIRE(pair.separated);
    table << std::setprecision(6) << beta << "," << restitution_from_damping_ratio(beta) << "," << full.restitution << ","
          << clipped.restitution << "," << pair.restitution << "," << clipped.duration << "\n";
    INFO("beta = " << beta << ": no-tension e = " << clipped.restitution << " (wall), " << pair.restitution
                   << " (ball-ball); full e = " << full.restitution);
    // Monotonic decreasing in beta (strictly for beta > 0)
    CHECK(clipped.restitution < previous_wall);
    CHECK(pair.restitution < previous_pair);
    // Clipping the tensile part of the force can only keep more of the velocity.
    CHECK(clipped.restitution >= full.restitution * (1.0 - 1e-9));
    CHECK(pair.restitution >= full.restitution * (1.0 - 1e-9));
    // The ball-ball contact is the same one-degree-of-freedom oscillator as ball-plane.
    CHECK(relative_error(pair.restitution, clipped.restitution) < 0.01);
    previous_wall = clipped.restitution;
    previous_pair = pair.restitution;
  }
  WARN("no-tension restitution table (linear spring-dashpot):\n" << table.str());
  // Into the build directory (where the talus executable is placed).
  const std::filesystem::path out = std::filesystem::path(TALUS_EXECUTABLE).parent_path() / "verification_no_tension_restitution.csv";
  std::ofstream(out) << table.str();
}
