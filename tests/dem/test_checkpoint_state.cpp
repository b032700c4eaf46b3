// Checkpoints of the engine: a run saved to a StateArchive mid-way and
// restored into a freshly built Simulation of the same scene continues bit
// for bit as the uninterrupted run (tolerance: exact equality of every
// column and of the energy ledger), through contacts with a mesh floor and
// between balls, a wall removed in between, balls leaving the domain, and
// the effects' tallies. A checkpoint from another scene is refused.
#include "test_gate_scene.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

using namespace talus::dem;
using namespace talus::dem::test;
using Catch::Matchers::ContainsSubstring;

namespace {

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
  Simulation uninterrupted = gate_scene();
  Simulation interrupted = gate_scene();
  interrupted.run_steps(1500);
  StateArchive archive;
  interrupted.save_state(archive);
  uninterrupted.run_steps(4000);

  Simulation resumed = gate_scene();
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

TEST_CASE("a run with spatial sorting restored from a checkpoint continues bit for bit", "[fast][checkpoint]") {
  // The balls are re-sorted every second rebuild: the checkpoint holds them in their sorted order, and
  // the rebuild count that says when the next sort is due.
  constexpr std::uint32_t sort_interval = 2;
  Simulation uninterrupted = gate_scene(true, sort_interval);
  Simulation interrupted = gate_scene(true, sort_interval);
  interrupted.run_steps(1500);
  StateArchive archive;
  interrupted.save_state(archive);
  uninterrupted.run_steps(4000);
  Simulation resumed = gate_scene(true, sort_interval);
  resumed.restore_state(archive);
  resumed.run_steps(2500);
  std::size_t moved_in_memory = 0;
  for (std::size_t i = 0; i < uninterrupted.particles().size(); ++i) moved_in_memory += uninterrupted.particles().id[i] != static_cast<std::int64_t>(i);
  REQUIRE(moved_in_memory > 0);  // the sort did reorder the balls
  require_identical(uninterrupted, resumed);
}

TEST_CASE("a checkpoint is refused by a scene with other effects, naming the difference", "[fast][checkpoint]") {
  Simulation original = gate_scene();
  original.run_steps(10);
  StateArchive archive;
  original.save_state(archive);
  Simulation other = gate_scene(false);
  CHECK_THROWS_WITH(other.restore_state(archive), ContainsSubstring("another scene") && ContainsSubstring("effects"));
  StateArchive truncated;
  truncated.put_text("engine/contact_model", original.contact_model().name());
  CHECK_THROWS_WITH(gate_scene().restore_state(truncated), ContainsSubstring("checkpoint has no entry"));
}
