// Verification 5: oblique impacts of a spin-free ball on a plane (no gravity)
// against rigid-body impulse theory, within 2 %.
//
// Incoming velocity v_n towards the plane and v_t along it; the normal impulse
// is J_n = m (1 + e) v_n (e measured off the normal rebound). The contact-point
// slip velocity is u = v_t - omega r; a tangential impulse J_t changes v_t by
// -J_t/m and omega by J_t r / I = 5 J_t / (2 m r), hence u by -7/2 J_t/m.
//
// Sliding impacts (small mu): the contact slips throughout when
// 7/2 mu (1 + e) v_n < v_t; then J_t = mu J_n (the friction force is mu F_n at
// every instant, F_n >= 0 in no-tension mode and without a dashpot), so
//   v_t' = v_t - mu (1 + e) v_n,  omega' = 5 mu (1 + e) v_n / (2 r).
// Exact for beta = 0. With the dashpot (beta = 0.3, no tension) the normal
// force jumps to C v_n at first touch while the tangential spring starts from
// zero, so the contact sticks for t* = 2 beta mu (v_n / v_t) / omega_n before
// it slips: a deficit in J_t of order t* / T_c = 2 beta mu v_n / (pi v_t)
// (1.6 % of the contact at 30 degrees), a property of the compliant model and
// below the tolerance.
//
// Sticking impacts (large mu), linear springs, beta = 0: the normal contact
// lasts T_c = pi / omega_n, omega_n = sqrt(k_n / m). While stuck, the spring
// force F = -k_s int u dt gives du/dt = F (1/m + r^2/I) = 7/2 F/m, so
// u = v_t cos(omega_t t) with omega_t = sqrt(7/2 k_s / m). With k_s = k_n / 14,
// omega_t = omega_n / 2 and omega_t T_c = pi / 2: u = 0 at separation, the
// rigid-body "rolling at separation" outcome. Then J_t = 2/7 m v_t and
//   v_t' = 5/7 v_t,  omega' = v_t' / r.
// The stuck spring force k_s v_t sin(omega_t t) / omega_t peaks at separation
// while F_n = m v_n omega_n sin(2 omega_t t) vanishes there: the ratio is
// tan(alpha) / (14 cos(omega_t t)), so any finite mu slips in the last
// fraction ~ tan(alpha) / (14 mu) of the contact. mu = 50 keeps that window
// (and the impulse it misses) far below the tolerance.
// The overlap is kept small (delta_max / r = 0.1 %) so the lever arm r - delta
// is r to the tolerance.
#include "test_verification_common.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::verification;

namespace {

constexpr double radius = 0.5, density = 2650.0, kn = 1e9, speed = 0.5;

struct Rebound {
  double normal_in, normal_out, tangential_out, spin_out, slip_out;  // spin about the rolling axis y
  bool separated;
};

Rebound oblique(double alpha, double friction, double ks, double beta, NormalDashpotMode mode) {
  const double m = sphere_mass(radius, density);
  const Vector3 v(speed * std::sin(alpha), 0.0, -speed * std::cos(alpha));
  Particles p;
  p.add(ball({0, 0, radius + 1e-4}, v, radius, density));
  std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})};
  ContactSetup cs;
  cs.ball_wall.normal_stiffness = kn;
  cs.ball_wall.shear_stiffness = ks;
  cs.ball_wall.friction = friction;
  cs.viscous_damping = beta > 0.0;
  cs.dashpot_mode = mode;
  cs.ball_wall.normal_damping_ratio = beta;
  SimulationSettings s;
  s.time_step = pi * std::sqrt(m / kn) / 2000.0;
  Simulation sim(std::move(p), std::move(walls), cs, {}, s);
  const ImpactRecord r = run_impact(sim, ball_plane_probe(Vector3::UnitZ()), 1000000);
  const Vector3 w = sim.particles().spin[0];
  const Vector3 out = sim.particles().velocity[0];
  return {r.approach_in, -r.approach_out, out.x(), w.y(), out.x() - w.y() * radius, r.separated};
}

}  // namespace

TEST_CASE("verification: sliding oblique impacts: dv_t = mu (1+e) v_n, d_omega = 5 mu (1+e) v_n / (2 r) within 2 %",
          "[verification][fast]") {
  const SerialScope serial;
  const double friction = 0.05;
  for (const double degrees : {30.0, 45.0, 60.0, 80.0})
    for (const double beta : {0.0, 0.3}) {
      const double alpha = degrees * pi / 180.0;
      const Rebound b = oblique(alpha, friction, kn, beta, NormalDashpotMode::no_tension);
      REQUIRE(b.separated);
      const double e = b.normal_out / b.normal_in;
      const double vn = speed * std::cos(alpha), vt = speed * std::sin(alpha);
      REQUIRE(3.5 * friction * (1.0 + e) * vn < vt);  // the impact slips throughout
      const double dv = friction * (1.0 + e) * vn;
      const double spin = 5.0 * friction * (1.0 + e) * vn / (2.0 * radius);
      INFO("alpha = " << degrees << " deg, beta = " << beta << ", e = " << e << ": dv_t = " << vt - b.tangential_out
                      << " (expected " << dv << "), omega = " << b.spin_out << " (expected " << spin << ")");
      UNSCOPED_INFO("oblique sliding alpha=" << degrees << " beta=" << beta << " e=" << e << " err dv_t="
                                             << relative_error(vt - b.tangential_out, dv)
                                             << " err omega=" << relative_error(b.spin_out, spin));
      if (beta == 0.0) CHECK(relative_error(e, 1.0) < 1e-3);
      CHECK(relative_error(vt - b.tangential_out, dv) < 0.02);
      CHECK(relative_error(b.spin_out, spin) < 0.02);
    }
}

TEST_CASE("verification: sticking oblique impacts with k_s = k_n/14 leave rolling: v_t' = 5/7 v_t, omega' = v_t'/r within 2 %",
          "[verification][fast]") {
  const SerialScope serial;
  const double friction = 50.0;
  for (const double degrees : {10.0, 30.0, 45.0, 60.0, 70.0}) {
    const double alpha = degrees * pi / 180.0;
    const Rebound b = oblique(alpha, friction, kn / 14.0, 0.0, NormalDashpotMode::full);
    REQUIRE(b.separated);
    const double vt = speed * std::sin(alpha);
    const double expected = 5.0 / 7.0 * vt;
    INFO("alpha = " << degrees << " deg: v_t' = " << b.tangential_out << " (expected " << expected << "), omega' r = "
                    << b.spin_out * radius << ", slip velocity " << b.slip_out);
    UNSCOPED_INFO("oblique sticking alpha=" << degrees << " err v_t=" << relative_error(b.tangential_out, expected)
                                            << " err omega=" << relative_error(b.spin_out * radius, expected)
                                            << " slip/v_t=" << b.slip_out / vt);
    CHECK(relative_error(b.normal_out / b.normal_in, 1.0) < 1e-3);
    CHECK(relative_error(b.tangential_out, expected) < 0.02);
    CHECK(relative_error(b.spin_out * radius, expected) < 0.02);
    CHECK(std::abs(b.slip_out) < 0.02 * vt);
  }
}
