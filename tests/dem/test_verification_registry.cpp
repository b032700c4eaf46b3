// Verification 8: every composed law of contact_model_registry() (new laws are
// covered automatically); failures name the entry.
//
// Normal drop (no spin, no tangential velocity, no gravity), safety 0.01:
//  - undamped entries: the normal force is conservative, so the ball rebounds
//    with e = 1 and the energy ledger holds within 1e-4 (damping ratios are set,
//    to show they are ignored when the dashpot is not composed in);
//  - damped entries (beta_n = 0.3): e < 0.95 and the ledger, with the
//    dashpot's work tallied, holds within 2e-3 (the tally uses the half-step
//    velocity, an error first order in dt: about 0.07 x safety factor here).
// Oblique impact of a spinning ball with friction, so the tangential and
// rolling parts act too:
//  - every entry rebounds; undamped ones with normal e = 1 within 1e-3 (the
//    normal force does not depend on the tangential part);
//  - the ledger closes within 5e-4 for every law (2.2e-4 the worst measured,
//    linear+none+viscous_damping; the dashpot tallies are first order in dt).
//    The Hertz laws' Mindlin and rolling springs have a stiffness that varies
//    with the overlap, so their stored energy changes without work: booked as
//    stiffness_change while they stick and as slip while they slide, and
//    Mindlin's slip tally takes the spring's last force at its last stiffness.
//    Before, hertz+mindlin+rolling_spring left 6.1e-3 of the kinetic energy
//    out, not converging with dt (the bound was 1e-2); now 3e-6.
#include "test_hard_support.hpp"
#include "test_verification_common.hpp"

#include "dem/contact_model.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::verification;

namespace {

std::string entry_name(const ContactModelEntry& entry) {
  return entry.normal_law + "+" + entry.tangential_law + (entry.viscous_damping ? "+viscous_damping" : "") +
         (entry.rolling_spring ? "+rolling_spring" : "");
}

struct Impact {
  double normal_restitution = 0, ledger_error = 0;
  EnergyReport report;
  bool separated = false;
  std::string model_name;
};

Impact impact(const ContactModelEntry& entry, const Vector3& velocity, const Vector3& spin) {
  const double r = 0.5;
  Particles p;
  p.add(ball({0, 0, r + 1e-3}, velocity, r, 2650.0, spin));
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
  Impact out;
  out.model_name = sim.contact_model().name();
  sim.step(true);
  const double e0 = sim.energy().total();
  const double kinetic0 = sim.energy().kinetic_translation + sim.energy().kinetic_rotation;
  const double vn_in = -sim.particles().velocity[0].z();
  bool touched = false;
  for (int n = 0; n < 1000000 && !out.separated; ++n) {
    sim.step(true);
    const bool touching = sim.contact_model().wall_contacts().count[0] > 0;
    touched = touched || touching;
    out.separated = touched && !touching;
  }
  out.report = sim.energy();
  out.normal_restitution = sim.particles().velocity[0].z() / vn_in;
  out.ledger_error = std::abs(out.report.total() - e0) / kinetic0;
  return out;
}

}  // namespace

TEST_CASE("verification: every registered contact law: normal drop rebounds, undamped e = 1 and ledger within 1e-4, damped e < 1",
          "[verification][fast]") {
  const SerialScope serial;
  const auto& registry = contact_model_registry();
  REQUIRE(registry.size() >= 16);
  for (const ContactModelEntry& entry : registry) {
    const std::string name = entry_name(entry);
    INFO("contact law " << name);
    const Impact b = impact(entry, {0, 0, -2.0}, Vector3::Zero());
    INFO("normal restitution " << b.normal_restitution << ", ledger error " << b.ledger_error);
    TALUS_REPORT("registry drop " << name << ": e " << b.normal_restitution << ", ledger error " << b.ledger_error << " KE0");
    CHECK(b.model_name == name);
    REQUIRE(b.separated);
    CHECK(b.normal_restitution > 0.0);  // rebounds upward
    if (entry.viscous_damping) {
      CHECK(b.normal_restitution < 0.95);
      CHECK(b.report.dissipated.at("normal_damping") > 0.0);
      CHECK(b.ledger_error < 2e-3);
    } else {
      CHECK(std::abs(b.normal_restitution - 1.0) < 1e-4);
      CHECK(b.ledger_error < 1e-4);
      CHECK(b.report.dissipated.at("normal_damping") == 0.0);
    }
  }
}

TEST_CASE("verification: every registered contact law: oblique spinning impact rebounds and closes its energy ledger within 5e-4",
          "[verification][fast]") {
  const SerialScope serial;
  for (const ContactModelEntry& entry : contact_model_registry()) {
    const std::string name = entry_name(entry);
    INFO("contact law " << name);
    const Impact b = impact(entry, {0.6, -0.2, -2.0}, {1.0, 2.0, 0.5});
    INFO("normal restitution " << b.normal_restitution << ", ledger error " << b.ledger_error << "; dissipated: normal damping "
                               << b.report.dissipated.at("normal_damping") << " J, shear damping "
                               << b.report.dissipated.at("shear_damping") << " J, slip " << b.report.dissipated.at("slip")
                               << " J, rolling slip " << b.report.dissipated.at("rolling_slip") << " J");
    TALUS_REPORT("registry oblique " << name << ": e_n " << b.normal_restitution << ", ledger error " << b.ledger_error
                                     << " KE0, stiffness_change " << b.report.dissipated.at("stiffness_change") << " J");
    REQUIRE(b.separated);
    CHECK(b.normal_restitution > 0.0);
    if (entry.viscous_damping) CHECK(b.normal_restitution < 0.95);
    else {
      CHECK(std::abs(b.normal_restitution - 1.0) < 1e-3);
      CHECK(b.report.dissipated.at("normal_damping") == 0.0);
      CHECK(b.report.dissipated.at("shear_damping") == 0.0);
    }
    CHECK(b.ledger_error < 5e-4);
    // Only where a stiffness follows the overlap; Mindlin's spring sticks for part of the impact,
    // and there the column is what closes the ledger (a rolling spring that slips throughout, as
    // hertz+none+rolling_spring's, books it all as rolling slip).
    const bool stiffness_varies = entry.tangential_law == "mindlin" || (entry.normal_law == "hertz" && entry.rolling_spring);
    if (!stiffness_varies) CHECK(b.report.dissipated.at("stiffness_change") == 0.0);
    if (entry.tangential_law == "mindlin") CHECK(b.report.dissipated.at("stiffness_change") != 0.0);
  }
}
