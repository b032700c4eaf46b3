// A pile of balls (radii 0.4-0.6 m) poured into a box with a mesh floor
// (mixed-diagonal triangles, so the bottom layer sits on seams) settles
// with local damping, contact dashpots and rolling resistance, then stays
// put: no creep, kinetic energy decays, nothing escapes or sinks into the
// floor, and the energy ledger closes over the whole run. [fast]: 300 balls,
// about 2.7e4 steps (GCC 1.9e4 to settle, clang 2.3e4, then 8000 at rest);
// [slow]: 2100 balls, about 1e5 steps.
//
// Why the test is built as it is. A poured pile can come to rest in a
// metastable state: a ball perched on a saddle of its neighbours, nearly
// still, that rolls off thousands of steps later. Which ball, and whether
// any, depends on the last bits of the trajectory (clang's code and GCC's
// differ there): under clang the 300-ball pile, once declared settled by a
// loose criterion (translational energy below 1e-2 J at three checks),
// lost one ball that rolled 0.95 m with a 61 J peak, and the old test
// (creep < 1 mm after "settled") failed on physics, not on the engine. So:
//  - settled means what static equilibrium means for a pile: translational
//    kinetic energy below 1e-4 J (a 1000 kg ball at 0.45 mm/s) and no ball
//    moved more than 0.1 mm over the last 1000 steps, at three checks in a
//    row (3000 steps);
//  - the rest period (8000 steps; 4e4 for the slow pile) must then be quiet:
//    every ball within 1 mm of where it settled. If instead some ball moves
//    more than 1 mm (a metastable ball lets go), that rearrangement is
//    accepted once, if it is local and downhill: the pile then settles again
//    by the same criterion, fewer than 5 % of the balls ended more than 1 mm
//    from their first settled place, and the potential energy only dropped.
//    Then a full rest period is run again and must pass every check. A second
//    rearrangement, or a pile-wide one (an avalanche, numerical creep), fails.
//    (Measured under clang ASan+UBSan, 2026-12-12: with this criterion the
//    pile settles after 2.3e4 steps and rests quietly, creep 2e-8 m; with the
//    old loose one it "settled", then rearranged at step 1.4e4, 7 balls
//    moving over 1 mm and 6.1 kJ of potential energy released, then settled
//    again and rested quietly: the case this accepts. GCC: 1.9e4 steps, no
//    rearrangement.);
//  - what an unstable integration would break is checked at every 1000th
//    step, trajectory or not: the energy ledger (kinetic + potential +
//    elastic + dissipated) stays within 1 % of the potential energy the fall
//    released (measured 1.5e-3, GCC and clang alike), kinetic energy never
//    exceeds the energy released since the start (dissipation only takes),
//    no ball leaves the box or sinks through the floor, floor overlaps stay
//    small (the engine throws on a non-finite state).
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>

#include <chrono>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

constexpr std::uint64_t chunk = 1000;       // steps between checks
constexpr double quiet_translation = 1e-4;  // J, translational kinetic energy of a settled pile
constexpr double quiet_motion = 1e-4;       // m, largest displacement over a chunk of a settled pile
constexpr double creep_limit = 1e-3;        // m, largest displacement over a rest period
constexpr double ledger_tolerance = 1e-2;   // of the potential energy released by the fall (measured 1.5e-3)

// The energy ledger at each check: error of the total, and kinetic energy above what was released.
struct Ledger {
  double initial_total = 0, initial_mechanical = 0, released = 0, worst_error = 0, worst_excess = 0;
  void record(const EnergyReport& e) {
    released = std::max(released, initial_mechanical - e.potential - e.elastic);
    worst_error = std::max(worst_error, std::abs(e.total() - initial_total));
    const double available = initial_mechanical - e.potential - e.elastic;
    worst_excess = std::max(worst_excess, e.kinetic_translation + e.kinetic_rotation - available);
  }
};

struct Rearrangement {
  std::uint64_t at_step = 0, resettle_steps = 0;
  std::size_t moved_balls = 0;  // more than 1 mm from the first settled place once settled again
  double potential_change = 0;  // J, between the two settled states
};

struct PileResult {
  std::uint64_t settle_steps = 0, steps = 0;  // to the (last) settled state, then the rest period
  double creep = 0;                           // max displacement over the last rest period, m
  double kinetic_settled = 0, kinetic_end = 0;                                  // J, translation and rotation
  double translation_settled = 0, translation_end = 0, translation_peak_after = 0;  // J, translation only
  double deepest = 0;                         // largest overlap with the floor over the run, m
  double lowest_centre = 1e9;                 // m
  std::size_t balls = 0, removed = 0, outside_box = 0;
  std::vector<Rearrangement> rearrangements;
  Ledger ledger;
  double seconds_per_step = 0;
};

double largest_displacement(const Particles& p, const std::vector<Vector3>& from) {
  double largest = 0;
  for (std::size_t i = 0; i < p.size(); ++i) largest = std::max(largest, (p.position[i] - from[i]).norm());
  return largest;
}

// The pile being run, with its box and the running checks.
struct Pile {
  Simulation sim;
  double side;
  PileResult result;

  // One chunk of steps (the last measuring elastic energy); returns the chunk's largest displacement.
  double advance() {
    const std::vector<Vector3> before = sim.particles().position;
    sim.run_steps(chunk - 1);
    sim.step(true);
    result.ledger.record(sim.energy());
    const Particles& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vector3& x = p.position[i];
      result.deepest = std::max(result.deepest, p.radius[i] - x.z());
      result.lowest_centre = std::min(result.lowest_centre, x.z());
      if (x.x() < 0 || x.y() < 0 || x.x() > side || x.y() > side) ++result.outside_box;
    }
    return p.size() == before.size() ? largest_displacement(p, before) : 1e9;
  }

  // Runs chunks until settled (three quiet checks in a row); returns the steps run, 0 when never settled.
  std::uint64_t settle(std::uint64_t limit) {
    int quiet = 0;
    std::uint64_t steps = 0;
    while (steps < limit && quiet < 3) {
      const double motion = advance();
      steps += chunk;
      quiet = sim.energy().kinetic_translation < quiet_translation && motion < quiet_motion ? quiet + 1 : 0;
    }
    return quiet == 3 ? steps : 0;
  }

  // A rest period from the settled state: true when every ball stayed within creep_limit.
  bool rest(std::uint64_t steps, const std::vector<Vector3>& settled) {
    result.kinetic_settled = sim.energy().kinetic_translation + sim.energy().kinetic_rotation;
    result.translation_settled = sim.energy().kinetic_translation;
    result.translation_peak_after = 0;
    result.steps = 0;
    while (result.steps < steps) {
      advance();
      result.steps += chunk;
      result.translation_peak_after = std::max(result.translation_peak_after, sim.energy().kinetic_translation);
      result.creep = largest_displacement(sim.particles(), settled);
      if (result.creep >= creep_limit) return false;
    }
    return true;
  }
};

Pile make_pile(std::size_t count, int per_side) {
  std::mt19937 random(2024);
  std::uniform_real_distribution<double> radius(0.4, 0.6), jitter(-0.05, 0.05);
  const double spacing = 1.25, side = spacing * per_side;
  Particles particles;
  const auto layer_size = static_cast<std::size_t>(per_side * per_side);
  for (std::size_t i = 0; i < count; ++i) {
    const auto layer = static_cast<double>(i / layer_size);
    const auto a = static_cast<double>((i % layer_size) / static_cast<std::size_t>(per_side));
    const auto b = static_cast<double>(i % static_cast<std::size_t>(per_side));
    particles.add(ball({0.5 * spacing + spacing * a + jitter(random), 0.5 * spacing + spacing * b + jitter(random),
                        0.7 + spacing * layer},
                       radius(random)));
  }
  std::vector<Wall> walls{make_mesh_wall("floor", mixed_diagonal_grid(per_side, per_side, spacing, 7)),
                          make_plane_wall("x0", {0, 0, 0}, {1, 0, 0}), make_plane_wall("x1", {side, 0, 0}, {-1, 0, 0}),
                          make_plane_wall("y0", {0, 0, 0}, {0, 1, 0}), make_plane_wall("y1", {0, side, 0}, {0, -1, 0})};
  ContactSetup setup = linear_setup(1e7, 0.5);
  setup.viscous_damping = true;
  setup.rolling_spring = true;  // rock fragments roll poorly; spheres without it roll forever on the floor
  for (ContactFamilyParameters* family : {&setup.ball_ball, &setup.ball_wall}) {
    family->normal_damping_ratio = 0.2;
    family->shear_damping_ratio = 0.2;
    family->rolling_friction = 0.1;
  }
  SimulationSettings settings;
  settings.domain = Box{{-1, -1, -1}, {side + 1, side + 1, 60}};
  return Pile{Simulation(std::move(particles), std::move(walls), setup, effects_of(gravity(), local_damping(0.7)), settings),
              side, PileResult{}};
}

// Pours `count` balls on a jittered lattice (1.25 m spacing, per_side^2 a layer) into a box of side
// 1.25 per_side, settles (at most settle_limit steps), then rests for rest_steps (see the file's comment).
PileResult pile(std::size_t count, int per_side, std::uint64_t settle_limit, std::uint64_t rest_steps) {
  Pile pile = make_pile(count, per_side);
  const EnergyReport initial = pile.sim.energy();
  pile.result.ledger.initial_total = initial.total();
  pile.result.ledger.initial_mechanical = mechanical(initial);
  pile.result.balls = count;
  const auto start = std::chrono::steady_clock::now();
  pile.result.settle_steps = pile.settle(settle_limit);
  REQUIRE(pile.result.settle_steps > 0);
  std::vector<Vector3> first_settled = pile.sim.particles().position, settled = first_settled;
  double settled_potential = pile.sim.energy().potential;
  while (!pile.rest(rest_steps, settled)) {
    Rearrangement event;
    event.at_step = pile.result.settle_steps + pile.result.steps;
    if (!pile.result.rearrangements.empty()) {  // a second one: recorded, and the checks fail
      pile.result.rearrangements.push_back(event);
      break;
    }
    event.resettle_steps = pile.settle(settle_limit);
    REQUIRE(event.resettle_steps > 0);
    pile.result.settle_steps += pile.result.steps + event.resettle_steps;
    REQUIRE(pile.sim.particles().size() == first_settled.size());
    for (std::size_t i = 0; i < first_settled.size(); ++i)
      event.moved_balls += (pile.sim.particles().position[i] - first_settled[i]).norm() > creep_limit ? 1 : 0;
    event.potential_change = pile.sim.energy().potential - settled_potential;
    settled_potential = pile.sim.energy().potential;
    settled = pile.sim.particles().position;
    pile.result.rearrangements.push_back(event);
  }
  const auto total_steps = static_cast<double>(pile.result.settle_steps + pile.result.steps);
  pile.result.seconds_per_step = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / total_steps;
  pile.result.kinetic_end = pile.sim.energy().kinetic_translation + pile.sim.energy().kinetic_rotation;
  pile.result.translation_end = pile.sim.energy().kinetic_translation;
  pile.result.removed = pile.sim.removed_balls().size();
  return pile.result;
}

void check_rearrangements(const PileResult& r) {
  // At most one late rearrangement, local (under 5 % of the balls moved over 1 mm) and downhill.
  REQUIRE(r.rearrangements.size() <= 1);
  for (const Rearrangement& event : r.rearrangements) {
    INFO("rearrangement at step " << event.at_step << ": settled again after " << event.resettle_steps << " steps, "
                                  << event.moved_balls << " balls moved over 1 mm, potential energy changed by "
                                  << event.potential_change << " J");
    TALUS_REPORT("pile of " << r.balls << ": rearrangement at step " << event.at_step << ", " << event.moved_balls
                            << " balls moved, potential " << event.potential_change << " J");
    CHECK(event.moved_balls < r.balls / 20);
    CHECK(event.potential_change < 0.0);
  }
}

void check_pile(const PileResult& r) {
  INFO("settled after " << r.settle_steps << " steps, then " << r.steps << ": creep " << r.creep << " m, kinetic "
                        << r.kinetic_settled << " -> " << r.kinetic_end << " J (translation " << r.translation_settled << " -> "
                        << r.translation_end << "; peak after " << r.translation_peak_after
                        << "), deepest floor overlap " << r.deepest << " m, ledger error " << r.ledger.worst_error
                        << " J of " << r.ledger.released << " J released, kinetic excess " << r.ledger.worst_excess << " J, "
                        << r.seconds_per_step * 1e6 << " us/step");
  TALUS_REPORT("pile of " << r.balls << ": settled after " << r.settle_steps << " steps, then " << r.steps << " steps: creep "
                          << r.creep << " m, kinetic " << r.kinetic_settled << " -> " << r.kinetic_end << " J (translation "
                          << r.translation_settled << " -> " << r.translation_end << "; peak "
                          << r.translation_peak_after << "), deepest floor overlap " << r.deepest << " m, ledger error "
                          << r.ledger.worst_error / r.ledger.released << " of the released " << r.ledger.released << " J, "
                          << r.seconds_per_step * 1e6 << " us/step");
  check_rearrangements(r);
  // Numerical stability over the whole run, whatever the trajectory.
  CHECK(r.ledger.worst_error <= ledger_tolerance * r.ledger.released);
  CHECK(r.ledger.worst_excess <= ledger_tolerance * r.ledger.released);
  CHECK(r.removed == 0);                       // nothing escaped
  CHECK(r.outside_box == 0);
  CHECK(r.lowest_centre > 0.3);                // none through the floor
  // Floor overlaps: the static load of the column above (k = 1e7 N/m, about 2 cm for 14 layers,
  // more along force chains) stays below 15 % of the smallest radius.
  CHECK(r.deepest < 0.15 * 0.4);
  // The last rest period: quiet, as a settled pile must be.
  CHECK(r.creep < creep_limit);                // 1 mm: 0.2 % of a radius over the rest period
  // Kinetic energy decays: translation to nothing (1e-4 J: a 1000 kg ball at 0.45 mm/s); the total
  // never rises. (A ball spinning about its only contact normal keeps that spin: the law has no
  // twisting resistance and local damping acts on torque, which is zero then.)
  CHECK(r.kinetic_end <= r.kinetic_settled * (1.0 + 1e-9));
  CHECK(r.translation_peak_after < 1.0);  // no avalanche (the fall released MJ; micro-settling releases mJ)
  CHECK(r.translation_end <= r.translation_settled);
  CHECK(r.translation_end < quiet_translation);
}

}  // namespace

TEST_CASE("a pile of 300 balls on a mesh floor settles and stays put (2.5e4 steps)", "[fast][hard][mesh]") {
  check_pile(pile(300, 6, 30000, 8000));
}

TEST_CASE("a pile of 2100 balls on a mesh floor settles and stays put (1e5 steps)", "[slow][hard][mesh]") {
  // Above the engine's 1024-item threshold (dem/parallel.hpp), so every loop runs on all threads.
  check_pile(pile(2100, 12, 60000, 40000));
}
