// Verification 8: every composed law of contact_model_registry() (new laws are
// covered automatically). One spinning ball hits a plane obliquely, no
// gravity, friction on, so the normal, tangential and rolling parts all act.
//  - Every entry: the ball rebounds, and the energy ledger (kinetic + elastic
//    + every dissipated mechanism) stays within 1e-3 of the incoming kinetic
//    energy: what the law removes is accounted for.
//  - Undamped entries: the normal force is conservative and independent of
//    the tangential part, so the normal restitution is 1 within 1e-3 and
//    nothing is tallied as viscous damping (damping ratios are set, to show
//    that they are ignored when the dashpot is not composed in).
//  - Damped entries: e < 1 (below 0.95 with beta = 0.3) and the dashpot's work
//    is tallied.
#include "test_verification_common.hpp"

#include "dem/contact_model.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::verification;

TEST_CASE("verification: every registered contact law rebounds, keeps its energy ledger within 1e-3, and damps only when damped",
          "[verification][fast]") {
  const auto& registry = contact_model_registry();
  REQUIRE(registry.size() >= 16);
  for (const ContactModelEntry& entry : registry) {
    const std::string name = entry.normal_law + "+" + entry.tangential_law + (entry.viscous_damping ? "+viscous_damping" : "") +
                             (entry.rolling_spring ? "+rolling_spring" : "");
    DYNAMIC_SECTION("contact law " << name) {
      INFO("contact law " << name);
      const double r = 0.5, speed = 2.0;
      Particles p;
      p.add(ball({0, 0, r + 1e-3}, {0.6, -0.2, -speed}, r, 2650.0, {1.0, 2.0, 0.5}));
      std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})};
      ContactSetup cs;
      cs.normal_law = entry.normal_law;
      cs.tangential_law = entry.tangential_law;
      cs.viscous_damping = entry.viscous_damping;
      cs.rolling_spring = entry.rolling_spring;
      cs.ball_wall.normal_stiffness = 1e7;
      cs.ball_wall.shear_stiffness = 1e7;
      cs.ball_wall.friction = 0.3;
      cs.ball_wall.normal_damping_ratio = 0.3;
      cs.ball_wall.shear_damping_ratio = 0.3;
      cs.ball_wall.rolling_friction = 0.1;
      SimulationSettings s;
      s.safety_factor = 0.01;
      Simulation sim(std::move(p), std::move(walls), cs, {}, s);
      REQUIRE(sim.contact_model().name() == name);
      sim.step(true);
      const double e0 = sim.energy().total();
      const double kinetic0 = sim.energy().kinetic_translation + sim.energy().kinetic_rotation;
      const double vn_in = -sim.particles().velocity[0].z();
      bool touched = false, separated = false;
      for (int n = 0; n < 1000000 && !separated; ++n) {
        sim.step(true);
        const bool touching = sim.contact_model().wall_contacts().count[0] > 0;
        touched = touched || touching;
        separated = touched && !touching;
      }
      REQUIRE(separated);
      const EnergyReport report = sim.energy();
      const double e_n = sim.particles().velocity[0].z() / vn_in;
      const double ledger_error = std::abs(report.total() - e0) / kinetic0;
      UNSCOPED_INFO("registry " << name << " e_n=" << e_n << " ledger error=" << ledger_error << " damping="
                                << report.dissipated.at("normal_damping") << " slip=" << report.dissipated.at("slip")
                                << " rolling_slip=" << report.dissipated.at("rolling_slip"));
      INFO("normal restitution " << e_n << ", ledger error " << ledger_error);
      CHECK(e_n > 0.0);  // rebounds upward
      CHECK(ledger_error < 1e-3);
      if (entry.viscous_damping) {
        CHECK(e_n < 0.95);
        CHECK(report.dissipated.at("normal_damping") > 0.0);
      } else {
        CHECK(std::abs(e_n - 1.0) < 1e-3);
        CHECK(report.dissipated.at("normal_damping") == 0.0);
        CHECK(report.dissipated.at("shear_damping") == 0.0);
      }
    }
  }
}
