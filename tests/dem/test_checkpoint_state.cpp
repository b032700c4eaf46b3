// Checkpoints of the engine: a run saved to a StateArchive mid-way and
// restored into a freshly built Simulation of the same scene continues bit
// for bit as the uninterrupted run (tolerance: exact equality of every
// column and of the energy ledger), through contacts with a mesh floor and
// between balls, a wall removed in between, balls leaving the domain, and
// the effects' tallies. A checkpoint from another scene is refused.
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

using namespace talus::dem;
using namespace talus::dem::test;
using Catch::Matchers::ContainsSubstring;

namespace {

std::unique_ptr<Effect> sag_rolling_resistance(double sag) {
  EffectParameters parameters;
  parameters.numbers["sag"] = sag;
  return make_effect("rolling_resistance", parameters);
}

// 6 x 6 x 5 balls falling on a mixed-diagonal mesh floor inside four plane
// walls, the front one (a gate) removed at t = 0.3 s; some balls are thrown
// out of the domain. Linear law with dashpots, gravity and rolling resistance.
Simulation make_scene(bool with_rolling_resistance = true) {
  Particles particles;
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> jitter(-0.05, 0.05);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 5; ++k) {
        const Vector3 position(1.0 + 0.5 * i + jitter(random), 1.0 + 0.5 * j + jitter(random), 0.3 + 0.5 * k);
        const Vector3 velocity = (i == 5 && k == 4) ? Vector3(0, 0, 2.0 + 5.0 * j) : Vector3(jitter(random), jitter(random), 0);
        particles.add(ball(position, 0.2 + 0.5 * std::abs(jitter(random)), velocity));
      }
  std::vector<Wall> walls{make_mesh_wall("floor", mixed_diagonal_grid(10, 10, 0.5, 3)),
                          make_plane_wall("back", {0.5, 0, 0}, {1, 0, 0}), make_plane_wall("left", {0, 0.5, 0}, {0, 1, 0}),
                          make_plane_wall("right", {0, 4.5, 0}, {0, -1, 0}), make_plane_wall("gate", {4.5, 0, 0}, {-1, 0, 0})};
  walls.back().removal_time = 0.3;  // s
  ContactSetup setup = linear_setup(1e6, 0.5);
  setup.viscous_damping = true;
  for (auto* family : {&setup.ball_ball, &setup.ball_wall}) family->normal_damping_ratio = family->shear_damping_ratio = 0.2;
  SimulationSettings settings;
  settings.domain = Box{Vector3(-1, -1, -1), Vector3(6, 6, 6)};
  settings.skin = 0.05;  // m: several rebuilds over the run
  return Simulation(std::move(particles), std::move(walls), setup,
                    effects_of(gravity(), with_rolling_resistance ? sag_rolling_resistance(0.01) : nullptr), settings);
}

void require_identical(const Simulation& a, const Simulation& b) {
  const Particles& p = a.particles();
  const Particles& q = b.particles();
  REQUIRE(p.id == q.id);
  CHECK(p.position == q.position);
  CHECK(p.velocity == q.velocity);
  CHECK(p.spin == q.spin);
  CHECK(p.force == q.force);
  CHECK(a.time() == b.time());
  CHECK(a.step_count() == b.step_count());
  CHECK(a.removed_balls().size() == b.removed_balls().size());
  const EnergyReport e = a.energy(), f = b.energy();
  CHECK(e.dissipated == f.dissipated);
  CHECK(e.removed == f.removed);
  CHECK(a.neighbour_search().rebuild_count() == b.neighbour_search().rebuild_count());
}

}  // namespace

TEST_CASE("a run restored from a checkpoint continues bit for bit (exact equality)", "[fast][checkpoint]") {
  Simulation uninterrupted = make_scene();
  Simulation interrupted = make_scene();
  interrupted.run_steps(1500);
  StateArchive archive;
  interrupted.save_state(archive);
  uninterrupted.run_steps(4000);

  Simulation resumed = make_scene();
  resumed.restore_state(archive);
  CHECK(resumed.step_count() == 1500);
  resumed.run_steps(2500);
  // The run must have done what the checkpoint has to carry: contacts, a removal, a wall gone.
  REQUIRE_FALSE(uninterrupted.removed_balls().empty());
  const double checkpoint_time = 1500 * uninterrupted.time_step();  // s
  CHECK(uninterrupted.removed_balls().front().time < checkpoint_time);
  CHECK(uninterrupted.removed_balls().back().time > checkpoint_time);
  CHECK_FALSE(uninterrupted.walls().back().active);
  CHECK(uninterrupted.contact_model().wall_contacts().count.size() == uninterrupted.particles().size());
  require_identical(uninterrupted, resumed);
}

TEST_CASE("a checkpoint is refused by a scene with other effects, naming the difference", "[fast][checkpoint]") {
  Simulation original = make_scene();
  original.run_steps(10);
  StateArchive archive;
  original.save_state(archive);
  Simulation other = make_scene(false);
  CHECK_THROWS_WITH(other.restore_state(archive), ContainsSubstring("another scene") && ContainsSubstring("effects"));
  StateArchive truncated;
  truncated.put_text("engine/contact_model", original.contact_model().name());
  CHECK_THROWS_WITH(make_scene().restore_state(truncated), ContainsSubstring("checkpoint has no entry"));
}
