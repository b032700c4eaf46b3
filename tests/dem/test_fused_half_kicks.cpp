// run_steps leaves each step's second half-kick to the next step's first
// half-step when nothing reads the velocities in between (dem/integration.cpp):
// one pass over the balls' columns instead of two. It must give exactly what as
// many step() calls give, bit for bit: the same operations in the same order.
// Checked on a heap that lands on a mesh floor with rolling resistance (an
// after-integration effect on the balls that can reach a wall, kicked apart),
// with balls leaving the domain and spatial sorts (permutations between
// steps), on one and two threads; and that where something reads the state
// between steps (sleeping, an after-step effect, an after-integration effect on
// every ball), or the balls are fewer than the fusing threshold, nothing is
// fused and the runs still agree.
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>

#include <random>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {
// Slows every ball's spin after integration (no list of balls: run_steps must not fuse).
class SpinDrag final : public Effect {
 public:
  std::string name() const override { return "spin_drag"; }
  unsigned hooks() const override { return hook_after_integration; }
  void after_integration(Particles& p, const ContactModel&, const ActiveBalls& balls, double) override {
    for (std::size_t k = 0; k < balls.count; ++k) p.spin[balls[k]] *= 0.999;
  }
};

// Adds up the speeds it sees after every step (an after-step reader of the velocities).
class SpeedRecorder final : public Effect {
 public:
  std::string name() const override { return "speed_recorder"; }
  unsigned hooks() const override { return hook_after_step; }
  void after_step(const Particles& p, double, std::vector<std::int64_t>&) override {
    for (std::size_t i = 0; i < p.size(); ++i) speeds += p.velocity[i].norm();
  }
  double speeds = 0.0;  // m/s, summed over balls and steps
};

// What the scene has besides the heap: nothing, or something that reads the state between steps,
// or the engine's default fusing threshold (65,536 balls, far above the heap's).
enum class Extra { none, sleeping, spin_drag, speed_recorder, default_threshold };

// A loose heap of `balls` balls over a triangulated floor in a box of planes, with damping and
// rolling resistance by sag; its top layer thrown upwards out of the domain (removals), the balls
// sorted every third rebuild (permutations).
Simulation heap(std::size_t balls, int threads, Extra extra) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> radius(0.3, 0.5), jitter(-0.1, 0.1);
  const int per_side = 12;
  const double spacing = 1.05, side = spacing * per_side;
  const std::size_t top_layer = (balls - 1) / (per_side * per_side);
  Particles particles;
  for (std::size_t i = 0; i < balls; ++i) {
    const auto layer = static_cast<double>(i / (per_side * per_side));
    const auto a = static_cast<double>((i / per_side) % per_side), b = static_cast<double>(i % per_side);
    const Vector3 velocity(0.0, 0.0, i / (per_side * per_side) == top_layer ? 30.0 : 0.0);
    particles.add(ball({0.5 + spacing * a + jitter(random), 0.5 + spacing * b + jitter(random), 0.6 + spacing * layer}, radius(random), velocity));
  }
  std::vector<Wall> walls{make_mesh_wall("floor", mixed_diagonal_grid(8, 8, side / 8, 3)),
                          make_plane_wall("x0", {0, 0, 0}, {1, 0, 0}), make_plane_wall("x1", {side, 0, 0}, {-1, 0, 0}),
                          make_plane_wall("y0", {0, 0, 0}, {0, 1, 0}), make_plane_wall("y1", {0, side, 0}, {0, -1, 0})};
  SimulationSettings settings;
  settings.threads = threads;
  settings.skin = 0.2;
  settings.sort_interval = 3;
  if (extra != Extra::default_threshold) settings.fused_half_kick_minimum_balls = 0;  // fused at any size
  settings.domain = Box{Vector3(-1, -1, -1), Vector3(side + 1, side + 1, 0.6 + spacing * static_cast<double>(top_layer) + 3.0)};
  if (extra == Extra::sleeping) settings.sleep = SleepSettings{0.2, 0.05, 0.3};
  ContactSetup setup = linear_setup(1e7);
  setup.viscous_damping = true;
  setup.ball_ball.normal_damping_ratio = 0.2;
  setup.ball_wall.normal_damping_ratio = 0.2;
  EffectParameters sag;
  sag.numbers["sag"] = 0.01;
  std::vector<std::unique_ptr<Effect>> effects = effects_of(gravity(), make_effect("rolling_resistance", sag));
  if (extra == Extra::spin_drag) effects.push_back(std::make_unique<SpinDrag>());
  if (extra == Extra::speed_recorder) effects.push_back(std::make_unique<SpeedRecorder>());
  return Simulation(std::move(particles), std::move(walls), setup, std::move(effects), settings);
}

// Everything of the state the two ways of stepping must agree on, exactly.
void require_same_state(const Simulation& fused, const Simulation& plain) {
  const Particles& a = fused.particles();
  const Particles& b = plain.particles();
  REQUIRE(a.size() == b.size());
  REQUIRE(fused.removed_balls().size() == plain.removed_balls().size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    INFO("ball " << a.id[i] << " at step " << fused.step_count());
    REQUIRE(a.id[i] == b.id[i]);
    REQUIRE(a.position[i] == b.position[i]);
    REQUIRE(a.velocity[i] == b.velocity[i]);
    REQUIRE(a.spin[i] == b.spin[i]);
    REQUIRE(a.force[i] == b.force[i]);
  }
  const EnergyReport energy_a = fused.energy(), energy_b = plain.energy();
  REQUIRE(energy_a.dissipated.at("rolling_resistance") == energy_b.dissipated.at("rolling_resistance"));
  REQUIRE(energy_a.total() == energy_b.total());
}
}  // namespace

TEST_CASE("run_steps fuses the second half-kicks and gives the state of as many step() calls bit for bit", "[fast][integration]") {
  ThreadCountGuard guard;
  // 5,000 balls: above the 4,096 items from which the loops over balls take two threads.
  for (const int threads : {1, 2}) {
    INFO(threads << " thread(s)");
    Simulation fused = heap(5000, threads, Extra::none);
    Simulation plain = heap(5000, threads, Extra::none);
    const std::uint64_t block = 40;
    for (int b = 0; b < 20; ++b) {  // 0.9 s: the heap lands, the thrown layer leaves the domain
      const std::uint64_t fused_before = fused.step_totals().fused_half_kicks;
      fused.run_steps(block);
      for (std::uint64_t s = 0; s < block; ++s) plain.step();
      // Every step of a block but its last leaves its second half-kick to the next one.
      REQUIRE(fused.step_totals().fused_half_kicks - fused_before == block - 1);
      require_same_state(fused, plain);
    }
    CHECK(plain.step_totals().fused_half_kicks == 0);
    CHECK(fused.removed_balls().size() >= 100);               // the thrown layer left the domain
    CHECK(fused.last_step_tally().ball_wall_contacts > 100);   // the heap is on the floor: rolling resistance works
    CHECK(fused.energy().dissipated.at("rolling_resistance") > 0.0);
    CHECK(fused.neighbour_search().rebuild_count() > 6);       // sorted (permuted) twice at least
  }
}

TEST_CASE("run_steps fuses nothing where the velocities are read between steps or below its threshold, and agrees with step()",
          "[fast][integration]") {
  ThreadCountGuard guard;
  for (const Extra extra : {Extra::sleeping, Extra::spin_drag, Extra::speed_recorder, Extra::default_threshold}) {
    INFO("case " << static_cast<int>(extra));
    Simulation fused = heap(1500, 1, extra);
    Simulation plain = heap(1500, 1, extra);
    fused.run_steps(300);
    for (int s = 0; s < 300; ++s) plain.step();
    REQUIRE(fused.step_totals().fused_half_kicks == 0);
    require_same_state(fused, plain);
    if (extra == Extra::speed_recorder) {
      const auto* seen_fused = dynamic_cast<const SpeedRecorder*>(fused.find_effect("speed_recorder"));
      const auto* seen_plain = dynamic_cast<const SpeedRecorder*>(plain.find_effect("speed_recorder"));
      REQUIRE(seen_fused->speeds == seen_plain->speeds);
      CHECK(seen_fused->speeds > 0.0);
    }
  }
}
