// Sleeping balls (dem/sleeping.hpp): a ball at rest falls asleep and is then
// frozen exactly (no integration, no contact work: tallies of the step's
// contact evaluations are zero); it wakes when a ball hits it, when its
// support is removed, or when a wall goes; the energy ledger stays closed
// with the kinetic energy zeroed on falling asleep booked as "sleep"; a
// settled pile with sleeping ends where the same pile without it ends
// (within a stated fraction of a radius); checkpoints carry the sleepers.
// Without [sleep] no controller exists.
#include "test_hard_support.hpp"

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <random>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

ContactSetup damped_setup(double stiffness) {
  ContactSetup setup = linear_setup(stiffness, 0.5);
  setup.viscous_damping = true;
  for (auto* family : {&setup.ball_ball, &setup.ball_wall}) family->normal_damping_ratio = family->shear_damping_ratio = 0.3;
  return setup;
}

SimulationSettings sleeping_settings(double time_step) {
  SimulationSettings settings;
  settings.time_step = time_step;
  settings.skin = 0.02;
  settings.sleep = SleepSettings{0.01, 0.2, 0.02};  // m/s, s, m/s
  return settings;
}

std::size_t index_of(const Particles& p, std::int64_t id) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.id[i] == id) return i;
  FAIL("ball " << id << " not found");
  return 0;
}

bool asleep(const Simulation& simulation, std::int64_t id) {
  return simulation.sleep_control()->asleep()[index_of(simulation.particles(), id)] != 0;
}

// Balls of r = 0.1 m on a floor plane; the first one or two stacked.
Simulation floor_scene(std::vector<BallDefinition> balls, std::vector<Wall> extra_walls = {}) {
  Particles particles;
  for (const auto& b : balls) particles.add(b);
  std::vector<Wall> walls{make_plane_wall("floor", Vector3::Zero(), Vector3::UnitZ())};
  for (auto& wall : extra_walls) walls.push_back(std::move(wall));
  return Simulation(std::move(particles), std::move(walls), damped_setup(1e5), effects_of(gravity()), sleeping_settings(2e-4));
}

void run_for(Simulation& simulation, double seconds) {
  const auto steps = static_cast<std::uint64_t>(std::llround(seconds / simulation.time_step()));
  simulation.run_steps(steps);
}

}  // namespace

TEST_CASE("Without [sleep] the engine has no sleeping controller", "[dem][sleep][fast]") {
  Particles particles;
  particles.add(ball({0, 0, 0.1}, 0.1));
  SimulationSettings settings;
  settings.time_step = 1e-4;
  Simulation simulation(std::move(particles), {make_plane_wall("floor", Vector3::Zero(), Vector3::UnitZ())}, linear_setup(1e5),
                        effects_of(gravity()), settings);
  CHECK(simulation.sleep_control() == nullptr);
  CHECK(simulation.energy().dissipated.count("sleep") == 0);
}

TEST_CASE("A ball at rest falls asleep, is frozen exactly, and its contacts cost nothing", "[dem][sleep][fast]") {
  Simulation simulation = floor_scene({ball({0, 0, 0.1}, 0.1, {0, 0, -0.3})});
  const double initial = simulation.energy().total();
  run_for(simulation, 1.0);
  REQUIRE(asleep(simulation, 0));
  const Vector3 frozen = simulation.particles().position[0];
  CHECK(simulation.particles().velocity[0] == Vector3::Zero());
  run_for(simulation, 0.5);
  CHECK(simulation.particles().position[0] == frozen);  // exactly: not integrated
  simulation.step(false);
  CHECK(simulation.last_step_tally().ball_wall_contacts == 0);  // its wall contact was not evaluated
  simulation.step(true);
  CHECK(simulation.last_step_tally().ball_wall_contacts == 1);  // but is measured for the energy ledger
  const EnergyReport e = simulation.energy();
  // Ledger closed: what the dashpots took and what sleeping zeroed make up the loss (0.1 % of the initial energy).
  CHECK(e.total() == Catch::Approx(initial).epsilon(1e-3));
  CHECK(e.dissipated.at("sleep") >= 0.0);
  CHECK(e.dissipated.at("sleep") < 1e-3 * std::abs(initial));
  CHECK(simulation.sleep_control()->sleep_count() == 1);
}

TEST_CASE("A sleeper wakes when a ball hits it", "[dem][sleep][fast]") {
  // Ball 0 at rest; ball 1 thrown at it along the floor at 2 m/s from 2 m away (it slides, then
  // rolls at 5/7 of that, and arrives after about 1.3 s, long after ball 0 has fallen asleep).
  Simulation scene = floor_scene({ball({0, 0, 0.1}, 0.1), ball({-2.0, 0, 0.1}, 0.1, {2.0, 0, 0})});
  double target_speed_peak = 0.0;
  bool slept_before_hit = false;
  for (int s = 0; s < 15000; ++s) {  // 3 s
    scene.step(false);
    const std::size_t target = index_of(scene.particles(), 0);
    if (scene.time() < 1.0 && asleep(scene, 0)) slept_before_hit = true;
    target_speed_peak = std::max(target_speed_peak, scene.particles().velocity[target].norm());
  }
  CHECK(slept_before_hit);
  CHECK(scene.sleep_control()->wake_count() >= 1);
  CHECK(target_speed_peak > 0.5);  // knocked away (equal masses: about the projectile's 1.4 m/s)
  CHECK(scene.particles().position[index_of(scene.particles(), 0)].x() > 0.3);
}

TEST_CASE("A sleeper wakes and falls when the ball under it is removed", "[dem][sleep][fast]") {
  Simulation simulation = floor_scene({ball({0, 0, 0.1}, 0.1), ball({0, 0, 0.3}, 0.1)});
  run_for(simulation, 1.0);
  REQUIRE(asleep(simulation, 0));
  REQUIRE(asleep(simulation, 1));
  const double top_height = simulation.particles().position[index_of(simulation.particles(), 1)].z();
  REQUIRE(top_height > 0.25);
  simulation.remove_balls({0}, "test");
  run_for(simulation, 1.0);
  REQUIRE(simulation.particles().size() == 1);
  // On the floor now: centre at one radius less the static overlap m g / k = 1.1 mm (margin 2 mm).
  CHECK(simulation.particles().position[0].z() == Catch::Approx(0.1).margin(2e-3));
}

TEST_CASE("Removing a wall wakes the balls leaning on it", "[dem][sleep][fast]") {
  Wall gate = make_plane_wall("gate", {0.5, 0, 0}, {-1, 0, 0});
  gate.removal_time = 1.0;  // s
  // Gravity tilted towards +x (1 m/s²) holds the ball against the gate.
  Particles particles;
  particles.add(ball({0.39, 0, 0.1}, 0.1, {0.5, 0, 0}));
  std::vector<Wall> walls{make_plane_wall("floor", Vector3::Zero(), Vector3::UnitZ()), std::move(gate)};
  Simulation simulation(std::move(particles), std::move(walls), damped_setup(1e5), effects_of(gravity(Vector3(1.0, 0, -9.81))),
                        sleeping_settings(2e-4));
  run_for(simulation, 0.9);
  REQUIRE(asleep(simulation, 0));  // pushed against the gate by the tilted gravity, quiet
  const double x = simulation.particles().position[0].x();
  run_for(simulation, 1.0);
  CHECK_FALSE(asleep(simulation, 0));
  // Rolls on once the gate is gone at t = 1 s: (5/7) 1 m/s² for 0.6 s is 0.13 m.
  CHECK(simulation.particles().position[0].x() > x + 0.05);
}

namespace {
// 60 balls dropped into a 1 m x 1 m box, settling under dashpots and local damping.
Simulation pile(bool sleeping) {
  Particles particles;
  std::mt19937_64 random(3);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 3; ++k)  // r = 0.07 to 0.075 m, no initial overlap
        particles.add(ball({0.12 + 0.19 * i + jitter(random), 0.15 + 0.23 * j + jitter(random), 0.1 + 0.22 * k},
                           0.07 + 0.5 * std::abs(jitter(random))));
  std::vector<Wall> walls{make_plane_wall("floor", Vector3::Zero(), Vector3::UnitZ()), make_plane_wall("x0", {0, 0, 0}, {1, 0, 0}),
                          make_plane_wall("x1", {1, 0, 0}, {-1, 0, 0}), make_plane_wall("y0", {0, 0, 0}, {0, 1, 0}),
                          make_plane_wall("y1", {0, 1, 0}, {0, -1, 0})};
  SimulationSettings settings = sleeping_settings(2e-4);
  if (!sleeping) settings.sleep.reset();
  return Simulation(std::move(particles), std::move(walls), damped_setup(1e5), effects_of(gravity(), local_damping(0.3)), settings);
}
}  // namespace

TEST_CASE("A settled pile sleeps, stops all contact work, and ends where the pile without sleeping ends", "[dem][sleep][fast]") {
  Simulation with = pile(true), without = pile(false);
  const SleepControl& sleep = *with.sleep_control();
  for (int check = 1; check <= 12 && sleep.asleep_count() < with.particles().size(); ++check) {
    run_for(with, 0.5);
    TALUS_REPORT("t = " << with.time() << " s: " << sleep.asleep_count() << " asleep");
  }
  REQUIRE(sleep.asleep_count() == with.particles().size());
  // Falling asleep re-partitions the pair list without a search: the balls fell asleep in many
  // separate events, each of them a repartition, none of them a rebuild.
  run_for(without, with.time());
  CHECK(with.neighbour_search().repartition_count() >= 10);
  TALUS_REPORT("settling pile: " << with.neighbour_search().rebuild_count() << " rebuilds and "
                                 << with.neighbour_search().repartition_count() << " repartitions with sleeping, "
                                 << without.neighbour_search().rebuild_count() << " rebuilds without");
  CHECK(with.neighbour_search().rebuild_count() <= without.neighbour_search().rebuild_count() + 1);
  with.step(false);
  CHECK(with.neighbour_search().active_pair_count() == 0);
  CHECK(with.last_step_tally().ball_ball_contacts == 0);
  CHECK(with.last_step_tally().ball_wall_contacts == 0);
  // Accuracy: the deposit with sleeping against the same run without (same ids; tolerance 5 % of the smallest radius).
  // A ball sleeps once slower than sleep.speed (1 cm/s) for 0.2 s; the pile without sleeping goes
  // on creeping at about that speed (5 mm/s at the end) for the second or so the pile takes to
  // settle, so the deposits may differ by up to sleep.speed x 1 s = 1 cm (14 % of r) for a ball;
  // on average much less: mean difference below 2 % of the smallest radius.
  double largest = 0.0, sum = 0.0;
  for (std::size_t i = 0; i < with.particles().size(); ++i) {
    const double difference =
        (with.particles().position[i] - without.particles().position[index_of(without.particles(), with.particles().id[i])]).norm();
    largest = std::max(largest, difference);
    sum += difference;
  }
  const double mean = sum / static_cast<double>(with.particles().size());
  double fastest = 0.0;
  for (const Vector3& v : without.particles().velocity) fastest = std::max(fastest, v.norm());
  TALUS_REPORT("pile deposit difference with sleeping: largest " << largest << " m, mean " << mean
                                                               << " m; fastest ball without sleeping " << fastest << " m/s");
  CHECK(largest < 0.01 * 1.0);
  CHECK(mean < 0.02 * 0.07);
  CHECK(with.energy().total() == Catch::Approx(without.energy().total()).epsilon(1e-3));
}

TEST_CASE("A checkpoint with sleepers continues bit for bit; one without sleeping is refused", "[dem][sleep][fast]") {
  Simulation original = pile(true);
  run_for(original, 1.9);  // part of the pile asleep (43 of 60 at 2 s), part still settling
  REQUIRE(original.sleep_control()->asleep_count() > 0);
  REQUIRE(original.sleep_control()->asleep_count() < original.particles().size());
  StateArchive archive;
  original.save_state(archive);
  Simulation restored = pile(true);
  restored.restore_state(archive);
  run_for(original, 0.5);
  run_for(restored, 0.5);
  CHECK(original.particles().position == restored.particles().position);
  CHECK(original.particles().velocity == restored.particles().velocity);
  CHECK(original.sleep_control()->asleep_column() == restored.sleep_control()->asleep_column());
  Simulation awake = pile(false);
  CHECK_THROWS_WITH(awake.restore_state(archive), Catch::Matchers::ContainsSubstring("engine/sleeping"));
}
