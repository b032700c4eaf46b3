// A pile of balls (radii 0.4-0.6 m) poured into a box with a mesh floor
// (mixed-diagonal triangles, so the bottom layer sits on seams) settles
// with local damping, contact dashpots and rolling resistance, then stays
// put: no creep, kinetic energy decays, nothing escapes or sinks into the
// floor. [fast]: 300 balls, 2.5e4 steps; [slow]: 2100 balls, 1e5 steps.
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>

#include <chrono>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

struct PileResult {
  std::uint64_t settle_steps = 0, steps = 0;
  double creep = 0;                 // max displacement after settling, m
  double kinetic_settled = 0, kinetic_end = 0;                                  // J, translation and rotation
  double translation_settled = 0, translation_end = 0, translation_peak_after = 0;  // J, translation only
  double deepest = 0;               // largest overlap with the floor, m
  double lowest_centre = 1e9;       // m
  std::size_t balls = 0, removed = 0, outside_box = 0;
  double seconds_per_step = 0;
};

double kinetic(const Simulation& sim) {
  const EnergyReport e = sim.energy();
  return e.kinetic_translation + e.kinetic_rotation;
}
double translation(const Simulation& sim) { return sim.energy().kinetic_translation; }

// Balls on a jittered lattice (1.25 m spacing, per_side^2 a layer) over the floor of a box
// of side 1.25 per_side; settles until the translational kinetic energy stays below `settled` J
// for three checks in a row (at most settle_limit steps), then runs to total_steps.
PileResult pile(std::size_t count, int per_side, std::uint64_t settle_limit, std::uint64_t total_steps, double settled) {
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
  Simulation sim(std::move(particles), std::move(walls), setup, effects_of(gravity(), local_damping(0.7)), settings);

  PileResult result;
  result.balls = count;
  const auto start = std::chrono::steady_clock::now();
  int quiet = 0;
  while (result.settle_steps < settle_limit && quiet < 3) {
    sim.run_steps(1000);
    result.settle_steps += 1000;
    quiet = translation(sim) < settled ? quiet + 1 : 0;
  }
  const std::vector<Vector3> settled_positions = sim.particles().position;
  result.kinetic_settled = kinetic(sim);
  result.translation_settled = translation(sim);
  while (result.settle_steps + result.steps < total_steps) {
    sim.run_steps(1000);
    result.steps += 1000;
    result.translation_peak_after = std::max(result.translation_peak_after, translation(sim));
  }
  result.seconds_per_step = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() /
                            static_cast<double>(result.settle_steps + result.steps);
  result.kinetic_end = kinetic(sim);
  result.translation_end = translation(sim);
  const Particles& p = sim.particles();
  REQUIRE(p.size() == settled_positions.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    result.creep = std::max(result.creep, (p.position[i] - settled_positions[i]).norm());
    result.deepest = std::max(result.deepest, p.radius[i] - p.position[i].z());
    result.lowest_centre = std::min(result.lowest_centre, p.position[i].z());
    const Vector3& x = p.position[i];
    if (x.x() < 0 || x.y() < 0 || x.x() > side || x.y() > side) ++result.outside_box;
  }
  result.removed = sim.removed_balls().size();
  return result;
}

void check_pile(const PileResult& r) {
  INFO("settled after " << r.settle_steps << " steps, then " << r.steps << ": creep " << r.creep << " m, kinetic "
                        << r.kinetic_settled << " -> " << r.kinetic_end << " J (translation " << r.translation_settled << " -> "
                        << r.translation_end << "; peak after " << r.translation_peak_after
                        << "), deepest floor overlap " << r.deepest << " m, " << r.seconds_per_step * 1e6 << " us/step");
  TALUS_REPORT("pile of " << r.balls << ": settled after " << r.settle_steps << " steps, then " << r.steps << " steps: creep "
                          << r.creep << " m, kinetic " << r.kinetic_settled << " -> " << r.kinetic_end << " J (translation "
                          << r.translation_settled << " -> " << r.translation_end << "; peak "
                          << r.translation_peak_after << "), deepest floor overlap " << r.deepest << " m, "
                          << r.seconds_per_step * 1e6 << " us/step");
  CHECK(r.steps >= 8000);                      // a real rest period was observed
  CHECK(r.creep < 1e-3);                       // 1 mm: 0.2 % of a radius over the rest period
  // Kinetic energy decays: translation to nothing (1e-4 J: a 1000 kg ball at 0.4 mm/s); the total
  // never rises. (A ball spinning about its only contact normal keeps that spin: the law has no
  // twisting resistance and local damping acts on torque, which is zero then.)
  CHECK(r.kinetic_end <= r.kinetic_settled * (1.0 + 1e-9));
  CHECK(r.translation_peak_after < 1.0);  // no avalanche (the fall released MJ; micro-settling releases mJ)
  CHECK(r.translation_end <= r.translation_settled);
  CHECK(r.translation_end < 1e-4);
  CHECK(r.removed == 0);                       // nothing escaped
  CHECK(r.outside_box == 0);
  CHECK(r.lowest_centre > 0.3);                // none through the floor
  // Floor overlaps: the static load of the column above (k = 1e7 N/m, about 2 cm for 14 layers,
  // more along force chains) stays below 15 % of the smallest radius.
  CHECK(r.deepest < 0.15 * 0.4);
}

}  // namespace

TEST_CASE("a pile of 300 balls on a mesh floor settles and stays put (2.5e4 steps)", "[fast][hard][mesh]") {
  check_pile(pile(300, 6, 17000, 25000, 1e-2));
}

TEST_CASE("a pile of 2100 balls on a mesh floor settles and stays put (1e5 steps)", "[slow][hard][mesh]") {
  // Above the engine's 2048-ball threshold, so every loop runs on all threads.
  check_pile(pile(2100, 12, 60000, 100000, 1e-2));
}
