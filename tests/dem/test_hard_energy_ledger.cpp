// The slip and rolling-slip tallies of the energy ledger are the work the
// Coulomb-limited springs do, not the stored energy of the over-stretched
// trial spring (which counts k |v_t dt|^2 / 2 of phantom dissipation every
// slipping step, all of the tally when mu = 0). Checked against the
// analytic energy a sliding sphere loses before it rolls, with and without
// viscous damping: a sliding contact's friction is slip, never shear damping.
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

constexpr double radius = 0.5, density = 2650.0;

struct Slide {
  double initial = 0, error = 0, slip = 0, rolling_slip = 0, shear_damping = 0, normal_damping = 0;
  Vector3 velocity, spin;
};

// A ball resting on the floor (at its static overlap), launched sideways at v0 with the given spin.
Slide slide(const ContactSetup& setup, double v0, const Vector3& spin, double seconds, double rest_overlap) {
  Particles particles;
  particles.add(ball({0, 0, radius - rest_overlap}, radius, {v0, 0, 0}, spin, density));
  std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})};
  Simulation sim(std::move(particles), std::move(walls), setup, effects_of(gravity()), SimulationSettings{});
  Slide result;
  result.initial = sim.energy().total();
  const auto steps = static_cast<std::uint64_t>(seconds / sim.time_step());
  for (std::uint64_t s = 0; s < steps; ++s) {
    sim.step(true);
    REQUIRE(sim.contact_model().wall_contacts().count[0] == 1);
  }
  const EnergyReport e = sim.energy();
  result.error = e.total() - result.initial;
  result.slip = e.dissipated.at("slip");
  result.rolling_slip = e.dissipated.at("rolling_slip");
  result.shear_damping = e.dissipated.at("shear_damping");
  result.normal_damping = e.dissipated.at("normal_damping");
  result.velocity = sim.particles().velocity[0];
  result.spin = sim.particles().spin[0];
  return result;
}

}  // namespace

TEST_CASE("frictionless sliding dissipates nothing through the shear spring", "[fast][hard]") {
  const double k = 1e7, mass = sphere_mass(radius, density), overlap = mass * 9.81 / k;
  const Slide s = slide(linear_setup(k, 0.0), 3.0, {0, -4.0, 0}, 5.0, overlap);
  INFO("slip " << s.slip << " J, ledger error " << s.error << " J");
  CHECK(std::abs(s.slip) < 1e-9);
  CHECK(std::abs(s.error) < 1e-9 * s.initial);
  CHECK(s.velocity.x() == 3.0);  // no tangential force at all
  CHECK(s.spin.y() == -4.0);
}

TEST_CASE("a sliding sphere loses 2/7 of its kinetic energy to slip before it rolls", "[fast][hard]") {
  const double mass = sphere_mass(radius, density), v0 = 3.0;
  const double kinetic = 0.5 * mass * v0 * v0;
  struct Law {
    const char* name;
    ContactSetup setup;
    double overlap;
  };
  ContactSetup linear = linear_setup(1e7, 0.3);
  ContactSetup hertz = linear;
  hertz.normal_law = "hertz";
  hertz.tangential_law = "mindlin";
  hertz.ball_ball.youngs_modulus = hertz.ball_wall.youngs_modulus = 5e9;
  hertz.ball_ball.poisson_ratio = hertz.ball_wall.poisson_ratio = 0.25;
  // Hertz static overlap: m g = 4/3 E* sqrt(R) d^1.5, E* = E / (2 (1 - nu^2)) for ball and wall alike.
  const double e_star = 5e9 / (2.0 * (1.0 - 0.25 * 0.25));
  const double hertz_overlap = std::pow(mass * 9.81 / (4.0 / 3.0 * e_star * std::sqrt(radius)), 2.0 / 3.0);
  for (const Law& law : {Law{"linear + coulomb spring", linear, mass * 9.81 / 1e7}, Law{"hertz + mindlin", hertz, hertz_overlap}}) {
    const Slide s = slide(law.setup, v0, Vector3::Zero(), 3.0, law.overlap);
    INFO(law.name << ": slip " << s.slip << " J (expected " << 2.0 / 7.0 * kinetic << "), ledger error " << s.error
                  << " J, final velocity " << s.velocity.transpose());
    TALUS_REPORT("slide to roll, " << law.name << ": slip tally / (2/7 KE0) = " << s.slip / (2.0 / 7.0 * kinetic)
                                   << ", ledger error " << s.error / kinetic << " KE0, v/v0 = " << s.velocity.x() / v0);
    // Rolling at 5/7 v0, rocking on the undamped shear spring by about 1 %, which also holds
    // (briefly) some of the energy; the old trial-spring tally gave several times 2/7 KE0 here.
    CHECK(std::abs(s.velocity.x() - 5.0 / 7.0 * v0) < 0.02 * v0);
    CHECK(std::abs(s.spin.y() * radius - 5.0 / 7.0 * v0) < 0.04 * v0);
    CHECK(std::abs(s.slip - 2.0 / 7.0 * kinetic) < 1e-2 * 2.0 / 7.0 * kinetic);  // the energy slip took
    CHECK(std::abs(s.error) < 1e-4 * kinetic);                                  // and the ledger closes
  }
}

TEST_CASE("a damped sliding sphere books its friction as slip: the shear dashpot's share of the capped force too", "[fast][hard]") {
  // Shear damping ratio 0.7 at 1e7 N/m: c |v_t| is about 1e5 N at 3 m/s, far above mu m g = 4e3 N,
  // so the dashpot alone would exceed the Coulomb limit; the limit caps spring and dashpot together.
  const double k = 1e7, mass = sphere_mass(radius, density), v0 = 3.0, kinetic = 0.5 * mass * v0 * v0;
  ContactSetup setup = linear_setup(k, 0.3);
  setup.viscous_damping = true;
  setup.ball_wall.normal_damping_ratio = 0.3;
  setup.ball_wall.shear_damping_ratio = 0.7;
  setup.ball_ball = setup.ball_wall;
  const Slide s = slide(setup, v0, Vector3::Zero(), 3.0, mass * 9.81 / k);
  INFO("slip " << s.slip << " J (expected " << 2.0 / 7.0 * kinetic << "), shear damping " << s.shear_damping << " J, normal damping "
               << s.normal_damping << " J, ledger error " << s.error << " J, final velocity " << s.velocity.transpose());
  TALUS_REPORT("damped slide to roll: slip tally / (2/7 KE0) = " << s.slip / (2.0 / 7.0 * kinetic) << ", shear damping "
                                                                << s.shear_damping / kinetic << " KE0, ledger error " << s.error / kinetic
                                                                << " KE0");
  CHECK(std::abs(s.velocity.x() - 5.0 / 7.0 * v0) < 0.01 * v0);  // rolls at 5/7 v0 (the dashpot stills the rocking)
  // What it lost before rolling, nearly all of it as slip: the shear dashpot takes only what the
  // spring still holds when the contact sticks (the slide leaves c |v_t| - mu m g in it).
  CHECK(std::abs(s.slip + s.shear_damping - 2.0 / 7.0 * kinetic) < 1e-2 * 2.0 / 7.0 * kinetic);
  CHECK(s.slip > 0.95 * 2.0 / 7.0 * kinetic);
  CHECK(s.shear_damping >= 0.0);
  // The dashpots' tallies take the mean of the step's old and new force, as velocity Verlet moves
  // the balls: the ledger closes to 1e-4 (2e-6 measured; 9e-2 with the new force alone, c dt / 2m =
  // 0.085 here, the slide's c dt / 4 v0^2).
  CHECK(std::abs(s.error) < 1e-4 * kinetic);
}

TEST_CASE("a damped contact that ends while sliding releases its spring's energy into the ledger", "[fast][hard]") {
  // A fast damped slide holds c |v_t| - mu F_n in the tangential spring (spring and dashpot capped
  // together): about twice the ball's kinetic energy here. Ended mid-slide four ways, the contact's
  // history is dropped, and what its spring held is booked as spring_release; for the linear
  // spring (its force the state) and for Mindlin's (its displacement, with the last stiffness).
  // Where the overlap changes, so does Mindlin's k_t, and with it the energy of a spring this
  // loaded: booked as stiffness_change (two Hertz balls parting mid-slide left nine tenths of KE0
  // out of the ledger without it).
  const double mass = sphere_mass(radius, density), v0 = 3.0, kinetic = 0.5 * mass * v0 * v0;
  ContactSetup linear = linear_setup(1e7, 0.3);
  linear.viscous_damping = true;
  linear.ball_wall.normal_damping_ratio = 0.3;
  linear.ball_wall.shear_damping_ratio = 0.7;
  linear.ball_ball = linear.ball_wall;
  ContactSetup hertz = linear;
  hertz.normal_law = "hertz";
  hertz.tangential_law = "mindlin";
  hertz.ball_ball.youngs_modulus = hertz.ball_wall.youngs_modulus = 5e9;
  hertz.ball_ball.poisson_ratio = hertz.ball_wall.poisson_ratio = 0.25;
  const double e_star = 5e9 / (2.0 * (1.0 - 0.25 * 0.25));  // as in the slide above
  const double hertz_overlap = std::pow(mass * 9.81 / (4.0 / 3.0 * e_star * std::sqrt(radius)), 2.0 / 3.0);
  enum class Ending { wall_removed, ball_on_wall_removed, balls_part, ball_of_pair_removed };
  for (const bool is_linear : {true, false}) {
  for (const Ending ending : {Ending::wall_removed, Ending::ball_on_wall_removed, Ending::balls_part, Ending::ball_of_pair_removed}) {
    const bool on_wall = ending == Ending::wall_removed || ending == Ending::ball_on_wall_removed;
    const ContactSetup& setup = is_linear ? linear : hertz;
    const double overlap = is_linear ? mass * 9.81 / 1e7 : hertz_overlap;
    Particles particles;
    std::vector<Wall> walls;
    if (on_wall) {  // sliding on the floor, as above
      particles.add(ball({0, 0, radius - overlap}, radius, {v0, 0, 0}, Vector3::Zero(), density));
      walls.push_back(make_plane_wall("floor", {0, 0, 0}, {0, 0, 1}));
      if (ending == Ending::wall_removed) walls[0].removal_time = 0.05;
    } else {  // no gravity: two balls pressed together by a millimetre, one sliding past the other
      particles.add(ball({0, 0, 0}, radius, Vector3::Zero(), Vector3::Zero(), density));
      particles.add(ball({2.0 * radius - 1e-3, 0, 0}, radius, {0, v0, 0}, Vector3::Zero(), density));
    }
    // A tenth of the default step: the half step's unbooked work (below) falls with dt, what the
    // removal books does not, so a missing term stands out of the error.
    SimulationSettings settings;
    settings.safety_factor = 0.02;
    Simulation sim(std::move(particles), std::move(walls), setup, effects_of(on_wall ? gravity() : nullptr), settings);
    const double initial = sim.energy().total();
    double released_before_end = 0.0;
    const double removal_time = is_linear ? 0.01 : 0.003;  // s, mid-slide: the stiffer Hertz pair parts after about 9 ms
    bool removal_asked = false;
    const auto steps = static_cast<std::uint64_t>(0.2 / sim.time_step());
    for (std::uint64_t s = 0; s < steps; ++s) {
      if (!removal_asked && sim.time() >= removal_time &&
          (ending == Ending::ball_on_wall_removed || ending == Ending::ball_of_pair_removed)) {
        released_before_end = sim.energy().dissipated.at("spring_release");
        sim.remove_balls({on_wall ? 0 : 1}, "test");
        removal_asked = true;
      }
      sim.step(true);
    }
    const EnergyReport e = sim.energy();
    const char* law = is_linear ? "linear" : "hertz + mindlin";
    INFO(law << ", ending " << static_cast<int>(ending) << ": spring_release " << e.dissipated.at("spring_release")
             << " J (before the end " << released_before_end << " J), ledger error " << e.total() - initial << " J of " << kinetic << " J");
    TALUS_REPORT("contact ended mid-slide, " << law << ", way " << static_cast<int>(ending) << ": spring_release "
                                             << e.dissipated.at("spring_release") / kinetic << " KE0, stiffness_change "
                                             << e.dissipated.at("stiffness_change") / kinetic << " KE0, ledger error "
                                             << (e.total() - initial) / kinetic << " KE0");
    if (is_linear) CHECK(e.dissipated.at("stiffness_change") == 0.0);
    CHECK(released_before_end == 0.0);
    CHECK(e.dissipated.at("spring_release") > 0.1 * kinetic);  // left out, the ledger would be off by this much
    // A wall or ball removed mid-slide goes between the step's first half-kick and its forces: the
    // contact's last forces acted for that half step with their work never booked, about
    // mu F_n v0 dt / 2 with F_n = m g on the floor (measured, of KE0, at a tenth of the default step:
    // linear 1.2e-4 and 1.4e-4, Hertz 3.2e-5 and 3.8e-5; ten times as much at the default step).
    // The bound, four times that estimate, fails without the normal spring's share of a removal
    // (linear 1.6e-3 and 1.6e-3, Hertz 3.0e-4 and 3.1e-4, measured with that term left out).
    // A ball removed from the pair (no gravity, pressed by the initial millimetre, which the slide
    // has partly undone by then) leaves less unbooked: 5.2e-6 linear, 5.7e-5 Hertz, against 4.6e-5
    // and 1.4e-3 without the normal spring (the Hertz one as much when the spring is booked without
    // its contact radius, session 11's bug), so its bounds are 2e-5 and 2e-4. Two balls parting unload the contact to nothing first: 1e-4
    // (measured 2.9e-6 and 1.1e-6).
    double tolerance = 1e-4 * kinetic;  // Ending::balls_part
    if (on_wall) tolerance = 2.0 * 0.3 * mass * 9.81 * v0 * sim.time_step();
    if (ending == Ending::ball_of_pair_removed) tolerance = (is_linear ? 2e-5 : 2e-4) * kinetic;
    TALUS_REPORT("  tolerance " << tolerance / kinetic << " KE0");
    CHECK(std::abs(e.total() - initial) < tolerance);
  }
  }
}

TEST_CASE("the rolling spring's slip tally closes the ledger of a ball rolling to rest", "[fast][hard]") {
  const double k = 1e7, mass = sphere_mass(radius, density), v0 = 2.0;
  ContactSetup setup = linear_setup(k, 0.5);
  setup.rolling_spring = true;
  setup.ball_wall.rolling_friction = 0.05;
  const Slide s = slide(setup, v0, {0, v0 / radius, 0}, 8.0, mass * 9.81 / k);  // rolling from the start
  const double kinetic = 0.5 * mass * v0 * v0 * 1.4;                          // translation + rotation
  INFO("rolling slip " << s.rolling_slip << " J, slip " << s.slip << " J, ledger error " << s.error << " J of " << kinetic);
  TALUS_REPORT("rolling to rest: rolling slip " << s.rolling_slip / kinetic << " KE0, slip " << s.slip / kinetic
                                                << " KE0, ledger error " << s.error / kinetic << " KE0");
  CHECK(std::abs(s.velocity.x()) < 1e-2 * v0);  // stopped by the rolling resistance
  CHECK(s.rolling_slip > 0.9 * kinetic);         // most of the energy went there
  CHECK(s.rolling_slip + s.slip < 1.001 * kinetic);
  CHECK(std::abs(s.error) < 1e-3 * kinetic);
}

TEST_CASE("a heap of Hertz-Mindlin balls poured into a box closes its energy ledger", "[fast][hard]") {
  // 64 balls (r 0.1-0.15 m) dropped from a loose lattice into a 1.4 m box, every part of the Hertz
  // law on (Mindlin spring, dashpots, rolling spring): thousands of contacts begin, stick, slide,
  // roll and part while the overlaps, and with them k_t and k_r, change. At safety factor 0.05 the
  // ledger holds to 7.6e-4 of the released energy: the integration's error at the impacts, first
  // order in dt as the dashpot tallies are (6.3e-3 at the default 0.2, 1.2e-4 at 0.0125; the same
  // heap without the tangential spring 1.4e-2, 1.9e-3, 2.5e-4: the Hertz impacts set it, not the
  // Mindlin spring). Without stiffness_change and with Mindlin's slip tallied at the step's k_t
  // (5e415fd) the heap's ledger was off by 8.9e-2, 1.6e-1 and 3.4e-1, growing as dt shrank. How the
  // total splits between slip, shear damping and stiffness_change still moves with dt (capped
  // together, a sliding contact's spring holds c |v_t| - mu F_n, which the overlap's changes then
  // load or unload); only the total is checked.
  ContactSetup setup = linear_setup(1e7, 0.5);
  setup.normal_law = "hertz";
  setup.tangential_law = "mindlin";
  setup.viscous_damping = true;
  setup.rolling_spring = true;
  for (auto* family : {&setup.ball_ball, &setup.ball_wall}) {
    family->youngs_modulus = 1e8;
    family->poisson_ratio = 0.25;
    family->normal_damping_ratio = family->shear_damping_ratio = 0.2;
    family->rolling_friction = 0.05;
  }
  Particles particles;
  std::uint64_t seed = 7;
  const auto unit = [&seed] { seed = seed * 6364136223846793005ULL + 1442695040888963407ULL; return static_cast<double>(seed >> 11) * 0x1.0p-53; };
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i)
        particles.add(ball({0.2 + 0.33 * i, 0.2 + 0.33 * j, 0.2 + 0.35 * k}, 0.1 + 0.05 * unit(), {unit() - 0.5, unit() - 0.5, 0},
                           Vector3::Zero(), density));
  std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1}), make_plane_wall("west", {0, 0, 0}, {1, 0, 0}),
                          make_plane_wall("east", {1.4, 0, 0}, {-1, 0, 0}), make_plane_wall("south", {0, 0, 0}, {0, 1, 0}),
                          make_plane_wall("north", {0, 1.4, 0}, {0, -1, 0})};
  SimulationSettings settings;
  settings.threads = 1;
  settings.safety_factor = 0.05;
  Simulation sim(std::move(particles), std::move(walls), setup, effects_of(gravity()), settings);
  const EnergyReport start = sim.energy();
  double worst = 0.0;
  const auto steps = static_cast<std::uint64_t>(2.0 / sim.time_step());
  for (std::uint64_t s = 1; s <= steps; ++s) {
    sim.step(s % 50 == 0);
    if (s % 50 == 0) worst = std::max(worst, std::abs(sim.energy().total() - start.total()));
  }
  const EnergyReport end = sim.energy();
  const double released = start.potential - end.potential;
  INFO("released " << released << " J, worst ledger error " << worst << " J, stiffness_change " << end.dissipated.at("stiffness_change")
                   << " J, slip " << end.dissipated.at("slip") << " J, kinetic at the end " << end.kinetic_translation << " J, "
                   << steps << " steps");
  TALUS_REPORT("Hertz-Mindlin heap: worst ledger error " << worst / released << " of the released " << released
                                                          << " J, stiffness_change " << end.dissipated.at("stiffness_change") / released
                                                          << ", slip " << end.dissipated.at("slip") / released << ", " << steps << " steps");
  REQUIRE(released > 0.0);
  CHECK(end.kinetic_translation < 0.05 * released);  // the heap has come to rest
  CHECK(end.dissipated.at("stiffness_change") != 0.0);
  CHECK(worst < 2e-3 * released);
}
