// Balls that leave the domain are removed and recorded, never lost
// silently; a NaN or Inf stops the run with a NumericalError naming the
// ball, its position and the time; a temporary wall disappears at its
// removal time and the balls it held fall.
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <algorithm>
#include <limits>
#include <random>
#include <set>

using namespace talus::dem;
using namespace talus::dem::test;
using Catch::Matchers::ContainsSubstring;

// The half-steps bound the positions only while some ball lay within half the skin of a face of
// the domain at the last rebuild (a ball farther in cannot leave before the next rebuild). Fast
// balls from everywhere in the box, towards every face, with skins from a hundredth of the radius
// to forty radii: after every step no ball remaining is outside, and each removed one is recorded
// where it first was outside.
TEST_CASE("a ball is removed in the step it leaves the domain, wherever it was at the last rebuild", "[fast][hard]") {
  const Box domain{{-10, -10, -10}, {10, 10, 10}};
  for (const double skin : {0.001, 0.03, 0.3, 4.0}) {
    std::mt19937 random(7);
    std::uniform_real_distribution<double> coordinate(-9.5, 9.5), speed(-300.0, 300.0), fast(100.0, 300.0);
    std::bernoulli_distribution positive(0.5);
    Particles particles;
    for (int k = 0; k < 60; ++k) {
      Vector3 velocity(speed(random), speed(random), speed(random));  // m/s; the k % 3 component at least 100 m/s
      velocity[k % 3] = positive(random) ? fast(random) : -fast(random);
      particles.add(ball({coordinate(random), coordinate(random), coordinate(random)}, 0.1, velocity));
    }
    SimulationSettings settings;
    settings.domain = domain;
    settings.skin = skin;
    settings.time_step = 1e-4;  // s: a ball moves up to 5 cm a step, from a fiftieth to ten times the half skin
    Simulation sim(std::move(particles), {}, linear_setup(1e5), {}, settings);
    std::vector<Vector3> before(sim.particles().position);
    std::vector<std::int64_t> ids(sim.particles().id);
    for (int s = 0; s < 2000 && !sim.particles().empty(); ++s) {
      const std::size_t removed_before = sim.removed_balls().size();
      sim.step();
      for (const Vector3& position : sim.particles().position) REQUIRE(domain.contains(position));
      for (std::size_t r = removed_before; r < sim.removed_balls().size(); ++r) {
        const RemovedBall& gone = sim.removed_balls()[r];
        REQUIRE_FALSE(domain.contains(gone.position));
        const auto index = static_cast<std::size_t>(std::find(ids.begin(), ids.end(), gone.id) - ids.begin());
        REQUIRE(index < ids.size());
        CHECK(domain.contains(before[index]));  // inside one step earlier: it left in this step
      }
      before = sim.particles().position;
      ids = sim.particles().id;
    }
    INFO("skin " << skin << " m");
    CHECK(sim.removed_balls().size() == 60);
  }
}

TEST_CASE("balls leaving the domain are removed and counted with id, time and position", "[fast][hard]") {
  // A 6 x 6 lattice of balls over a floor that covers only x < 3; the domain ends at z = -2.
  // Balls off the floor fall out through the bottom, two more are thrown out sideways and upwards.
  Particles particles;
  std::vector<std::int64_t> thrown;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) particles.add(ball({0.5 + 1.1 * i, 0.5 + 1.1 * j, 0.6}, 0.4));
  thrown.push_back(particles.id[particles.add(ball({1.0, 3.0, 4.0}, 0.3, {-40, 0, 0}))]);
  thrown.push_back(particles.id[particles.add(ball({2.0, 3.0, 4.0}, 0.3, {0, 0, 60}))]);
  const std::size_t initial = particles.size();
  std::vector<Wall> walls{make_mesh_wall("half floor", mixed_diagonal_grid(3, 8, 1.0, 1))};
  SimulationSettings settings;
  settings.domain = Box{{-5, -5, -2}, {12, 12, 30}};
  Simulation sim(std::move(particles), std::move(walls), linear_setup(1e7), effects_of(gravity()), settings);
  std::set<std::int64_t> seen_removed;
  for (int s = 0; s < 4000; ++s) {
    const std::size_t removed_before = sim.removed_balls().size();
    sim.step();
    // Every step: balls in + removed == initial, no id both present and removed.
    REQUIRE(sim.particles().size() + sim.removed_balls().size() == initial);
    for (const Vector3& position : sim.particles().position) REQUIRE(settings.domain->contains(position));  // none left behind
    for (std::size_t r = removed_before; r < sim.removed_balls().size(); ++r) {
      const RemovedBall& gone = sim.removed_balls()[r];
      CHECK(gone.time == sim.time());  // recorded in the step it left
      CHECK_FALSE(settings.domain->contains(gone.position));
      CHECK(gone.reason == "left the domain");
      CHECK(gone.mass > 0.0);
      CHECK(seen_removed.insert(gone.id).second);
    }
  }
  std::set<std::int64_t> present(sim.particles().id.begin(), sim.particles().id.end());
  for (const auto id : seen_removed) CHECK(present.count(id) == 0);
  // The balls over x > 3 (4th to 6th column: 18) and the two thrown ones left; those on the floor stayed.
  CHECK(sim.removed_balls().size() == 18 + 2);
  for (const auto id : thrown) CHECK(seen_removed.count(id) == 1);
  for (std::size_t i = 0; i < sim.particles().size(); ++i) {
    CHECK(sim.particles().position[i].x() < 3.5);
    CHECK(sim.particles().position[i].z() > 0.0);
  }
  // The thrown ones left through the side and the top.
  for (const auto& gone : sim.removed_balls()) {
    if (gone.id == thrown[0]) CHECK(gone.position.x() < -5.0);
    if (gone.id == thrown[1]) CHECK(gone.position.z() > 30.0);
    if (gone.id != thrown[0] && gone.id != thrown[1]) CHECK(gone.position.z() < -2.0);
  }
  TALUS_REPORT("domain removal: " << sim.removed_balls().size() << " removed of " << initial << ", " << sim.particles().size()
                                  << " left after " << sim.time() << " s");
}

TEST_CASE("balls removed on request are recorded with the reason", "[fast][hard]") {
  Particles particles;
  for (int i = 0; i < 10; ++i) particles.add(ball({1.2 * i, 0, 0}, 0.5));
  Simulation sim(std::move(particles), {}, linear_setup(1e7), {}, SimulationSettings{});
  sim.remove_balls({3, 7}, "entered the water");
  sim.step();
  REQUIRE(sim.removed_balls().size() == 2);
  CHECK(sim.particles().size() == 8);
  for (const auto& gone : sim.removed_balls()) {
    CHECK((gone.id == 3 || gone.id == 7));
    CHECK(gone.reason == "entered the water");
    CHECK(gone.position.x() == 1.2 * static_cast<double>(gone.id));
  }
}

namespace {
// A small heap of touching balls on a floor; the ball with the given id gets a non-finite value.
std::string non_finite_message(bool with_domain, std::int64_t victim, double bad, int what) {
  Particles particles;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) particles.add(ball({0.95 * i, 0.95 * j, 0.48}, 0.5));
  std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1})};
  SimulationSettings settings;
  if (with_domain) settings.domain = Box{{-10, -10, -10}, {10, 10, 10}};
  Simulation sim(std::move(particles), std::move(walls), linear_setup(1e7), effects_of(gravity()), settings);
  sim.run_steps(20);
  const std::size_t count = sim.particles().size();
  std::size_t index = 0;
  while (sim.particles().id[index] != victim) ++index;
  if (what == 0) sim.particles().velocity[index].y() = bad;
  if (what == 1) sim.particles().spin[index].x() = bad;
  if (what == 2) sim.particles().position[index].z() = bad;
  try {
    sim.run_steps(5);
  } catch (const NumericalError& error) {
    CHECK(sim.removed_balls().empty());  // never removed silently as "left the domain"
    CHECK(sim.particles().size() == count);
    return error.what();
  }
  FAIL("no NumericalError for a non-finite state");
  return {};
}
}  // namespace

TEST_CASE("a NaN or Inf stops the run with a NumericalError naming ball, position and time", "[fast][hard]") {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const bool with_domain : {false, true}) {
    for (const std::int64_t victim : {std::int64_t{0}, std::int64_t{9}, std::int64_t{15}}) {
      for (const int what : {0, 1, 2}) {
        for (const double bad : {nan, inf}) {
          INFO("domain " << with_domain << ", ball " << victim << ", field " << what << ", value " << bad);
          const std::string message = non_finite_message(with_domain, victim, bad, what);
          CHECK_THAT(message, ContainsSubstring("ball " + std::to_string(victim) + " "));
          CHECK_THAT(message, ContainsSubstring("position ("));
          CHECK_THAT(message, ContainsSubstring("t = "));
        }
      }
    }
  }
}

TEST_CASE("a temporary cap wall is removed at its removal time and the balls it held fall", "[fast][hard]") {
  // Balls rest on a temporary floor at z = 5 (a mesh) over the real floor at z = 0 (a plane).
  const double release = 0.5, radius = 0.5;
  Particles particles;
  for (int i = 0; i < 3; ++i) particles.add(ball({2.0 + 1.2 * i, 2.0, 5.0 + radius - 1e-3}, radius));
  std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0}, {0, 0, 1}),
                          make_mesh_wall("cap", mixed_diagonal_grid(6, 4, 1.0, 5, Placement{Eigen::Matrix3d::Identity(), {0, 0, 5}}))};
  walls[1].removal_time = release;
  Simulation sim(std::move(particles), std::move(walls), linear_setup(1e7), effects_of(gravity()), SimulationSettings{});
  double lowest_before = 1e9;
  while (sim.time() + sim.time_step() < release) {
    sim.step();
    for (std::size_t i = 0; i < 3; ++i) lowest_before = std::min(lowest_before, sim.particles().position[i].z());
    REQUIRE(sim.walls()[1].active);
  }
  CHECK(lowest_before > 5.0 + radius - 0.01);  // held by the cap
  sim.step();                                   // the step that reaches the removal time
  CHECK_FALSE(sim.walls()[1].active);
  const double removed_at = sim.time();
  CHECK(removed_at >= release);
  for (std::size_t i = 0; i < 3; ++i) CHECK(sim.contact_model().wall_contacts().count[i] == 0);
  // Free fall onto the real floor: 5 m in sqrt(2 h / g) = 1.01 s.
  const double fall_time = std::sqrt(2.0 * 5.0 / 9.81);
  while (sim.time() < removed_at + 0.9 * fall_time) sim.step();
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(sim.particles().position[i].z() < 5.0 + radius - 0.8 * 0.81 * 5.0 + 0.1);
    CHECK(sim.particles().velocity[i].z() < -8.0);
  }
  // Caught by the real floor (undamped: they bounce back up, never above the start).
  double lowest = 1e9, highest = -1e9;
  while (sim.time() < removed_at + fall_time + 1.0) {
    sim.step();
    for (std::size_t i = 0; i < 3; ++i) {
      lowest = std::min(lowest, sim.particles().position[i].z());
      highest = std::max(highest, sim.particles().position[i].z());
    }
  }
  // Peak overlap v sqrt(m / k) + m g / k = 0.118 m for the 9.9 m/s impact.
  CHECK(lowest > radius - 0.13);
  CHECK(lowest < radius - 0.1);
  CHECK(highest < 5.0 + radius + 0.01);
}
