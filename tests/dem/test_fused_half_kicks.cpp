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
// fused and the runs still agree. And that the after-integration effects run in the second
// half-kick's team (Effect::begin_after_integration) change the balls exactly as when run after it,
// and that the second half-kick run in the contact model's team (ForceTeamTail) gives exactly
// the state of the kick in its own team, awake or half asleep, and stays in its own team where an
// effect adds forces after the contacts; and that run_steps' next first half-step run in that team
// after the kick gives the state of as many step() calls.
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

// Rolling resistance run apart from the second half-kick, as before it could run in the kick's
// team: the effect with everything forwarded but begin_after_integration, so the engine calls its
// after_integration after the kick.
class RollingResistanceApart final : public Effect {
 public:
  explicit RollingResistanceApart(std::unique_ptr<Effect> inner) : inner_(std::move(inner)) {}
  std::string name() const override { return inner_->name(); }
  unsigned hooks() const override { return inner_->hooks(); }
  void check(const Particles& p) const override { inner_->check(p); }
  void after_integration(Particles& p, const ContactModel& contacts, const ActiveBalls& balls, double dt) override {
    inner_->after_integration(p, contacts, balls, dt);
  }
  const std::vector<std::int32_t>* after_integration_balls(const ContactModel& contacts) const override {
    return inner_->after_integration_balls(contacts);
  }
  double dissipated_energy() const override { return inner_->dissipated_energy(); }
  void on_permute(const std::vector<std::int32_t>& kept) override { inner_->on_permute(kept); }

 private:
  std::unique_ptr<Effect> inner_;
};

// What the scene has besides the heap: nothing, or something that reads the state between steps,
// or the engine's default fusing threshold (65,536 balls, far above the heap's); or (the last two)
// nothing or sleeping, with rolling resistance run apart from the second half-kick.
enum class Extra { none, sleeping, spin_drag, speed_recorder, default_threshold, rolling_apart, sleeping_rolling_apart };

// Linear contacts (1e7 N/m) with viscous damping at this ratio, between balls and on walls.
ContactSetup damped_linear_setup(double damping_ratio) {
  ContactSetup setup = linear_setup(1e7);
  setup.viscous_damping = true;
  setup.ball_ball.normal_damping_ratio = damping_ratio;
  setup.ball_wall.normal_damping_ratio = damping_ratio;
  return setup;
}

// Gravity and rolling resistance by a sag of 0.01 m, the latter run after the kick when `apart`.
std::vector<std::unique_ptr<Effect>> gravity_and_rolling_resistance(bool apart) {
  EffectParameters sag;
  sag.numbers["sag"] = 0.01;
  std::unique_ptr<Effect> rolling = make_effect("rolling_resistance", sag);
  if (apart) rolling = std::make_unique<RollingResistanceApart>(std::move(rolling));
  return effects_of(gravity(), std::move(rolling));
}

// A loose heap of `balls` balls over a triangulated floor in a box of planes, with damping and
// rolling resistance by sag; its top layer thrown upwards out of the domain (removals), the balls
// sorted every third rebuild (permutations).
// fuse_at_any_size: run_steps fuses the half-kicks from 0 balls on (else from the default 65,536).
Simulation heap(std::size_t balls, int threads, Extra extra, const SleepSettings& sleep = SleepSettings{0.2, 0.05, 0.3},
                bool kick_in_force_team = true, bool fuse_at_any_size = true) {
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
  settings.kick_in_force_team = kick_in_force_team;
  if (extra != Extra::default_threshold && fuse_at_any_size) settings.fused_half_kick_minimum_balls = 0;
  settings.domain = Box{Vector3(-1, -1, -1), Vector3(side + 1, side + 1, 0.6 + spacing * static_cast<double>(top_layer) + 3.0)};
  if (extra == Extra::sleeping || extra == Extra::sleeping_rolling_apart) settings.sleep = sleep;
  const ContactSetup setup = damped_linear_setup(0.2);
  std::vector<std::unique_ptr<Effect>> effects =
      gravity_and_rolling_resistance(extra == Extra::rolling_apart || extra == Extra::sleeping_rolling_apart);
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

// 800 balls high in the air (indices 0 .. 799: no wall candidates) and 800 rolling on the floor,
// too far apart to touch: no ball-ball pairs, so the contact model's team is the ball-wall loop's,
// whose blocks are split by work, not by balls.
Simulation air_and_floor(bool kick_in_force_team) {
  Particles particles;
  for (int i = 0; i < 1600; ++i)
    particles.add(ball({1.1 * (i % 40 + 0.5), 1.1 * (i % 800 / 40 + 0.5), i < 800 ? 30.0 : 0.4}, 0.4, Vector3(i < 800 ? 0.0 : 2.0, 0.0, 0.0)));
  SimulationSettings settings;
  settings.threads = 2;
  settings.skin = 0.2;
  settings.kick_in_force_team = kick_in_force_team;
  return Simulation(std::move(particles), {make_mesh_wall("floor", mixed_diagonal_grid(20, 20, 2.4, 3))}, damped_linear_setup(0.3),
                    gravity_and_rolling_resistance(false), settings);
}

// Steps both simulations by step(), `steps` at a time, `blocks` times, requiring the same state
// after each block.
void step_both_and_compare(Simulation& a, Simulation& b, int blocks, int steps) {
  for (int block = 0; block < blocks; ++block) {
    for (Simulation* simulation : {&a, &b})
      for (int s = 0; s < steps; ++s) simulation->step();
    require_same_state(a, b);
  }
}

// Steps `in_blocks` by run_steps(steps) and `one_by_one` by as many step() calls, `blocks` times,
// requiring the same state after each block; returns the first half-steps `in_blocks` ran in the
// contact model's team.
std::uint64_t run_steps_against_step(Simulation& in_blocks, Simulation& one_by_one, int blocks, std::uint64_t steps) {
  for (int block = 0; block < blocks; ++block) {
    in_blocks.run_steps(steps);
    for (std::uint64_t s = 0; s < steps; ++s) one_by_one.step();
    require_same_state(in_blocks, one_by_one);
  }
  CHECK(one_by_one.step_totals().first_half_steps_in_force_team == 0);
  return in_blocks.step_totals().first_half_steps_in_force_team;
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

// Two layers of 1,600 balls side by side on a triangulated floor, with rolling resistance by sag:
// the first (ball indices 0 .. 1599) at rest, asleep after about 0.2 s, the second sliding then
// rolling at about 2 m/s, away from the first. With the first asleep, the kick splits the awake
// list (the second layer) in two halves, and the effect's ball blocks give the whole second
// layer to thread 1: the effect must wait for thread 0's kicks. Rolling resistance run in the
// kick's team or, `apart`, after the kick.
Simulation resting_and_rolling_layers(int threads, bool apart, bool kick_in_force_team = true) {
  Particles particles;
  const double radius = 0.4, spacing = 0.82, side = 40 * spacing;
  for (const double start : {0.0, side + 4.0})
    for (int i = 0; i < 40; ++i)
      for (int j = 0; j < 40; ++j)
        particles.add(ball({start + spacing * (i + 0.5), spacing * (j + 0.5), radius}, radius, Vector3(start > 0.0 ? 2.0 : 0.0, 0.0, 0.0)));
  SimulationSettings settings;
  settings.threads = threads;
  settings.skin = 0.2;
  settings.sleep = SleepSettings{0.05, 0.05, 0.1};
  settings.kick_in_force_team = kick_in_force_team;
  const double cell = (side + 4.0) / 8;
  return Simulation(std::move(particles), {make_mesh_wall("floor", mixed_diagonal_grid(20, 8, cell, 3))}, damped_linear_setup(0.3),
                    gravity_and_rolling_resistance(apart), settings);
}

TEST_CASE("after-integration effects run in the second half-kick's team change the balls as run after it, bit for bit",
          "[fast][integration][effects]") {
  ThreadCountGuard guard;
  SECTION("all balls awake: the kick split by ball blocks, as the effect visits them") {
    // 2,500 balls: teams of two for the kick and for the effect (from 1,024 balls). step() kicks
    // all balls; run_steps only the effect's balls, by ball blocks too.
    // (One thread runs the same code with a team of one; two threads are the case that can part.)
    for (const bool run_steps : {false, true}) {
      INFO("run_steps " << run_steps);
      Simulation in_team = heap(2500, 2, Extra::none);
      Simulation apart = heap(2500, 2, Extra::rolling_apart);
      for (int block = 0; block < 6; ++block) {  // 0.27 s: the heap lands and rolls on the floor
        for (Simulation* simulation : {&in_team, &apart}) {
          if (run_steps) simulation->run_steps(40);
          else for (int s = 0; s < 40; ++s) simulation->step();
        }
        require_same_state(in_team, apart);
      }
      CHECK(apart.step_totals().effects_in_kick_team == 0);
      CHECK(in_team.step_totals().effects_in_kick_team == in_team.step_count());
      if (run_steps) CHECK(in_team.step_totals().fused_half_kicks > 0);
      CHECK(in_team.last_step_tally().ball_wall_contacts > 20);
      CHECK(in_team.energy().dissipated.at("rolling_resistance") > 0.0);
    }
  }
  SECTION("half the balls asleep: the kick split by the awake list, the effect by ball blocks after every kick") {
    // (Without the wait, thread 1 slows spins that thread 0 has not kicked yet, a race: the states
    // parted in 4 of 4 runs with the barrier taken out.)
    Simulation in_team = resting_and_rolling_layers(2, false);
    Simulation apart = resting_and_rolling_layers(2, true);
    std::uint64_t in_team_while_half_asleep = 0;
    for (int block = 0; block < 12; ++block) {  // 0.5 s: the resting layer sleeps, the other rolls
      const std::uint64_t before = in_team.step_totals().effects_in_kick_team;
      for (Simulation* simulation : {&in_team, &apart})
        for (int s = 0; s < 40; ++s) simulation->step();
      require_same_state(in_team, apart);
      const std::size_t asleep = in_team.sleep_control()->asleep_count();
      if (asleep >= 1000 && in_team.particles().size() - asleep >= 1024)
        in_team_while_half_asleep += in_team.step_totals().effects_in_kick_team - before;
    }
    CHECK(apart.step_totals().effects_in_kick_team == 0);
    CHECK(in_team_while_half_asleep >= 100);  // steps with half the balls asleep and two threads
    CHECK(in_team.energy().dissipated.at("rolling_resistance") > 0.0);
  }
}

TEST_CASE("the second half-kick run in the contact model's team gives the state of the kick in its own team, bit for bit",
          "[fast][integration]") {
  ThreadCountGuard guard;
  // Two threads: the contacts' team and the kick's are the same size from 1,024 balls.
  const SleepSettings sleep{0.2, 0.05, 0.3};
  SECTION("all balls awake, rolling resistance in the kick's part or after the team") {
    for (const Extra extra : {Extra::none, Extra::rolling_apart}) {
      INFO("rolling resistance apart " << (extra == Extra::rolling_apart));
      Simulation in_team = heap(2500, 2, extra, sleep, true);
      Simulation own_team = heap(2500, 2, extra, sleep, false);
      step_both_and_compare(in_team, own_team, 6, 40);  // 0.27 s: the heap lands, loses its top layer, rolls on the floor
      CHECK(own_team.step_totals().kicks_in_force_team == 0);
      CHECK(in_team.step_totals().kicks_in_force_team == in_team.step_count());
      CHECK(in_team.step_totals().effects_in_kick_team == (extra == Extra::none ? in_team.step_count() : 0));
      CHECK(in_team.last_step_tally().ball_wall_contacts > 20);
    }
  }
  SECTION("half the balls asleep: the kick split by the awake list, the effect waiting for every kick") {
    Simulation in_team = resting_and_rolling_layers(2, false, true);
    Simulation own_team = resting_and_rolling_layers(2, false, false);
    std::uint64_t in_team_while_half_asleep = 0;
    for (int block = 0; block < 12; ++block) {  // 0.5 s: the resting layer sleeps, the other rolls
      const std::uint64_t before = in_team.step_totals().kicks_in_force_team;
      for (Simulation* simulation : {&in_team, &own_team})
        for (int s = 0; s < 40; ++s) simulation->step();
      require_same_state(in_team, own_team);
      const std::size_t asleep = in_team.sleep_control()->asleep_count();
      if (asleep >= 1000 && in_team.particles().size() - asleep >= 1024)
        in_team_while_half_asleep += in_team.step_totals().kicks_in_force_team - before;
    }
    CHECK(own_team.step_totals().kicks_in_force_team == 0);
    CHECK(in_team_while_half_asleep >= 100);
  }
  SECTION("no ball-ball pairs: the kick after the ball-wall loop's blocks, split by work, not by balls") {
    // The wall blocks give thread 0 the air and part of the floor, whose balls thread 1 kicks; it
    // must wait for thread 0's wall forces.
    Simulation in_team = air_and_floor(true), own_team = air_and_floor(false);
    step_both_and_compare(in_team, own_team, 5, 40);
    CHECK(in_team.last_step_tally().ball_ball_contacts == 0);
    CHECK(in_team.last_step_tally().ball_wall_contacts >= 800);
    CHECK(in_team.step_totals().kicks_in_force_team == in_team.step_count());
  }
  SECTION("an effect that adds forces after the contacts keeps the kick in its own team") {
    EffectParameters coefficient;
    coefficient.numbers["coefficient"] = 0.1;
    Particles particles;
    for (int i = 0; i < 1600; ++i) particles.add(ball({0.82 * (i % 40 + 0.5), 0.82 * (i / 40 + 0.5), 0.4}, 0.4));  // resting on the floor
    SimulationSettings settings;
    settings.threads = 2;
    settings.skin = 0.2;
    Simulation damped(std::move(particles), {make_mesh_wall("floor", mixed_diagonal_grid(8, 8, 33.0 / 8, 3))}, damped_linear_setup(0.3),
                      effects_of(gravity(), make_effect("local_damping", coefficient)), settings);
    for (int s = 0; s < 20; ++s) damped.step();
    CHECK(damped.step_totals().kicks_in_force_team == 0);
    CHECK(damped.last_step_tally().ball_wall_contacts > 1000);
  }
}

TEST_CASE("run_steps runs the next step's first half-step in the contact model's team and gives the state of as many step() calls, "
          "bit for bit", "[fast][integration]") {
  ThreadCountGuard guard;
  // Two threads, 1,600 balls or more: the contacts' team and the half-steps' are the same size (from 1,024
  // balls); below the 65,536 balls from which run_steps fuses the half-kicks instead. Each thread
  // moves on the balls it has just kicked, after rolling resistance has changed those of them that
  // touch a wall; a rebuild, a removal or a sort between the steps finds the half-step done.
  const SleepSettings sleep{0.2, 0.05, 0.3};
  const std::uint64_t steps = 40;
  SECTION("all balls awake, rolling resistance in the kick's part: every step of a block but its last") {
    // 1,728 balls: twelve full layers, the top one thrown out of the domain.
    Simulation in_blocks = heap(1728, 2, Extra::none, sleep, true, false);
    Simulation one_by_one = heap(1728, 2, Extra::none, sleep, true, false);
    CHECK(run_steps_against_step(in_blocks, one_by_one, 6, steps) == 6 * (steps - 1));  // 0.27 s: the heap lands
    CHECK(in_blocks.step_totals().fused_half_kicks == 0);
    CHECK(in_blocks.removed_balls().size() >= 100);              // the thrown layer left the domain
    CHECK(in_blocks.last_step_tally().ball_wall_contacts > 20);  // rolling resistance works on the floor
    CHECK(in_blocks.neighbour_search().rebuild_count() > 6);     // sorted (permuted) twice at least
  }
  SECTION("no ball-ball pairs: the half-step after the ball-wall loop's blocks, split by work") {
    Simulation in_blocks = air_and_floor(true), one_by_one = air_and_floor(true);
    CHECK(run_steps_against_step(in_blocks, one_by_one, 4, steps) == 4 * (steps - 1));
    CHECK(in_blocks.last_step_tally().ball_ball_contacts == 0);
  }
  SECTION("where the effects or the balls' state between the steps keep it apart, nothing changes") {
    for (const Extra extra : {Extra::rolling_apart, Extra::sleeping, Extra::speed_recorder}) {
      INFO("case " << static_cast<int>(extra));
      Simulation in_blocks = heap(1600, 2, extra, sleep, true, false);
      Simulation one_by_one = heap(1600, 2, extra, sleep, true, false);
      CHECK(run_steps_against_step(in_blocks, one_by_one, 2, steps) == 0);
    }
  }
}
