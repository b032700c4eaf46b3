// Parts shared by the benchmark scenes: contact parameters, effects, the
// random radii and the timed run.
#include "bench/scenes.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace talus::bench {

namespace {
bool disabled(const BenchmarkOptions& options, const std::string& name) {
  return std::find(options.disabled_effects.begin(), options.disabled_effects.end(), name) != options.disabled_effects.end();
}

void check_disabled_names(const BenchmarkOptions& options) {
  for (const auto& name : options.disabled_effects)
    if (name != "rolling_resistance" && name != "shear_spring" && name != "viscous_damping")
      throw std::invalid_argument("unknown effect to disable '" + name +
                                  "'; valid: rolling_resistance, shear_spring, viscous_damping");
}
}  // namespace

double unit_random(std::uint64_t& state) {
  // splitmix64 (Steele, Lea & Flood 2014): fixed sequence for a fixed seed.
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

dem::ContactSetup bench_contact_setup(const BenchmarkOptions& options, RollingModel rolling) {
  check_disabled_names(options);
  if (std::find(bench_laws.begin(), bench_laws.end(), options.contact_law) == bench_laws.end()) {
    std::string valid;  // without fmt: talus_bench_minimal builds these files with Eigen and OpenMP only
    for (const std::string& law : bench_laws) valid += (valid.empty() ? "" : ", ") + law;
    throw std::invalid_argument("unknown contact law '" + options.contact_law + "'; valid: " + valid);
  }
  const bool hertz = options.contact_law == "hertz";
  dem::ContactSetup setup;
  setup.normal_law = hertz ? "hertz" : "linear";
  setup.tangential_law = disabled(options, "shear_spring") ? "none" : hertz ? "mindlin" : "coulomb_spring";
  setup.viscous_damping = !disabled(options, "viscous_damping");
  setup.rolling_spring = rolling == RollingModel::rolling_spring && !disabled(options, "rolling_resistance");
  const double beta = dem::damping_ratio_from_restitution(0.5);
  // Ball-ball stiffnesses are those of one ball: two in series give the
  // contact's 5e8 / 4e8 N/m. Ball-wall stiffnesses are the contact's.
  setup.ball_ball.normal_stiffness = 1e9;
  setup.ball_ball.shear_stiffness = 8e8;
  setup.ball_wall.normal_stiffness = 5e8;
  setup.ball_wall.shear_stiffness = 4e8;
  for (auto* family : {&setup.ball_ball, &setup.ball_wall}) {
    // Hertz: E = 5 GPa (balls and walls), nu = 0.25. A ball of r = 0.4 m (2650 kg/m3) striking a wall
    // or a like ball head-on at 20 m/s then meets 2 E* sqrt(R* delta) = 5.9e8 / 3.9e8 N/m at its
    // deepest overlap (E* = E / (2 (1 - nu^2)); R* = r or r / 2): about the linear laws' 5e8 N/m.
    family->youngs_modulus = 5e9;
    family->poisson_ratio = 0.25;
    family->friction = 0.5;
    family->normal_damping_ratio = setup.viscous_damping && !options.zero_damping_ratios ? beta : 0.0;
    family->shear_damping_ratio = setup.viscous_damping && !options.zero_damping_ratios ? beta : 0.0;
    family->rolling_friction = setup.rolling_spring ? bench_rolling_friction : 0.0;
  }
  return setup;
}

std::vector<std::unique_ptr<dem::Effect>> bench_effects(const BenchmarkOptions& options, RollingModel rolling) {
  check_disabled_names(options);
  std::vector<std::unique_ptr<dem::Effect>> effects;
  dem::EffectParameters gravity;
  gravity.vectors["acceleration"] = dem::Vector3(0.0, 0.0, -bench_gravity);
  effects.push_back(dem::make_effect("gravity", gravity));
  if (rolling == RollingModel::sag_effect && !disabled(options, "rolling_resistance")) {
    dem::EffectParameters sag;
    sag.numbers["sag"] = bench_sag;
    effects.push_back(dem::make_effect("rolling_resistance", sag));
  }
  return effects;
}

void apply_run_options(Scene& scene, const BenchmarkOptions& options) {
  scene.settings.threads = options.threads;
  if (options.settle_steps >= 0) scene.settle_steps = options.settle_steps;
  if (options.skin > 0.0) scene.settings.skin = options.skin;
  if (options.sort_interval >= 0) scene.settings.sort_interval = static_cast<std::uint32_t>(options.sort_interval);
  if (options.steps > 0) scene.timed_steps = options.steps;
}

void advance(dem::Simulation& simulation, long steps, bool step_by_step) {
  if (step_by_step)
    for (long s = 0; s < steps; ++s) simulation.step(false);
  else
    simulation.run_steps(static_cast<std::uint64_t>(steps));
}

TimedRun time_scene(Scene scene, const BenchmarkOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto seconds_since = [](Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); };
  TimedRun run;
  apply_run_options(scene, options);
  const auto setup_start = Clock::now();
  dem::Simulation simulation(std::move(scene.particles), std::move(scene.walls), scene.contact, std::move(scene.effects),
                             scene.settings);
  run.setup_seconds = seconds_since(setup_start);
  const auto settle_start = Clock::now();
  simulation.run_steps(static_cast<std::uint64_t>(scene.settle_steps));
  run.settle_seconds = seconds_since(settle_start);

  run.balls_at_start = simulation.particles().size();
  run.steps = scene.timed_steps;
  const std::uint64_t rebuilds_before = simulation.neighbour_search().rebuild_count();
  const dem::Simulation::StepTotals before = simulation.step_totals();
  const auto start = Clock::now();
  advance(simulation, scene.timed_steps, options.step_by_step);
  run.seconds = seconds_since(start);
  const dem::Simulation::StepTotals& after = simulation.step_totals();
  run.particle_steps = after.particle_steps - before.particle_steps;
  run.fused_half_kicks = after.fused_half_kicks - before.fused_half_kicks;
  run.kicks_in_force_team = after.kicks_in_force_team - before.kicks_in_force_team;
  run.first_half_steps_in_force_team = after.first_half_steps_in_force_team - before.first_half_steps_in_force_team;
  const double ball_ball = after.ball_ball_contacts - before.ball_ball_contacts;
  const double ball_wall = after.ball_wall_contacts - before.ball_wall_contacts;
  const double pairs = after.listed_pairs - before.listed_pairs;
  run.balls_at_end = simulation.particles().size();
  for (std::size_t i = 0; i < simulation.particles().size(); ++i) {
    run.position_checksum += simulation.particles().position[i].sum();
    run.kinetic_energy += 0.5 * simulation.particles().mass[i] * simulation.particles().velocity[i].squaredNorm();
  }
  run.rebuilds = simulation.neighbour_search().rebuild_count() - rebuilds_before;
  if (scene.timed_steps > 0) {
    run.mean_ball_ball_contacts = ball_ball / static_cast<double>(scene.timed_steps);
    run.mean_ball_wall_contacts = ball_wall / static_cast<double>(scene.timed_steps);
    run.mean_pairs = pairs / static_cast<double>(scene.timed_steps);
  }
  return run;
}

}  // namespace talus::bench
