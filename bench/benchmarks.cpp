// Registry of the benchmarks; the scenes themselves are in bench/*_scene.cpp.
// Every benchmark prints its set-up, then its figures, and as its last line
// `particle-steps/s: <value>` (balls x steps / wall seconds of the timed
// stepping; set-up and settling excluded).
#include "bench/benchmarks.hpp"

#include "bench/scenes.hpp"
#include "dem/composed_contact_model.hpp"  // dem::one_thread_pair_block

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>

namespace talus::bench {

namespace {

std::string disabled_list(const BenchmarkOptions& options) {
  std::string out;
  for (const auto& name : options.disabled_effects) out += (out.empty() ? "" : ", ") + name;
  return out.empty() ? "none" : out;
}

void print_run(const TimedRun& run) {
  std::printf("balls: %zu at start, %zu at end of the timed steps\n", run.balls_at_start, run.balls_at_end);
  std::printf("set-up: %.2f s, settling: %.2f s (untimed)\n", run.setup_seconds, run.settle_seconds);
  std::printf("timed: %ld steps in %.3f s, %llu neighbour rebuilds, %llu second half-kicks fused into the next step's first, %llu run in "
              "the contact team, %llu first half-steps in the last step's contact team\n", run.steps, run.seconds,
              static_cast<unsigned long long>(run.rebuilds), static_cast<unsigned long long>(run.fused_half_kicks),
              static_cast<unsigned long long>(run.kicks_in_force_team), static_cast<unsigned long long>(run.first_half_steps_in_force_team));
  std::printf("per step, mean: %.0f ball-ball contacts of %.0f listed pairs, %.0f ball-wall contacts\n", run.mean_ball_ball_contacts,
              run.mean_pairs, run.mean_ball_wall_contacts);
  std::printf("end state: kinetic energy %.6g J, position checksum %.17g m\n", run.kinetic_energy, run.position_checksum);
  std::printf("cost: %.1f ns per particle-step\n", run.nanoseconds_per_particle_step());
  std::printf("particle-steps/s: %.4g\n", run.particle_steps_per_second());
}

BenchmarkOptions with_defaults(const BenchmarkOptions& options) {
  BenchmarkOptions o = options;
  if (o.threads < 1) throw std::invalid_argument("threads must be >= 1");
  return o;
}

int run_scene(const std::function<Scene(const BenchmarkOptions&)>& make, const BenchmarkOptions& given) {
  const BenchmarkOptions options = with_defaults(given);
  Scene scene = make(options);
  apply_run_options(scene, options);  // before the deck and the set-up line, which show them
  if (!options.liggghts_deck.empty()) {
    write_liggghts_deck(scene, options, options.liggghts_deck);
    std::printf("%s\nwrote the LIGGGHTS-PUBLIC deck %s/in.talus\n", scene.description.c_str(), options.liggghts_deck.c_str());
    return 0;
  }
  std::printf("%s\n", scene.description.c_str());
  std::printf("threads: %d, skin: %g m, spatial sort every %u rebuilds (0: never), stepping: %s, effects off: %s, contact law: %s%s%s%s\n",
              options.threads, scene.settings.skin, scene.settings.sort_interval, options.step_by_step ? "step by step" : "run_steps",
              disabled_list(options).c_str(),
              scene.contact.normal_law.c_str(), scene.contact.tangential_law == "none" ? "" : ("+" + scene.contact.tangential_law).c_str(),
              scene.contact.viscous_damping ? (options.zero_damping_ratios ? "+viscous_damping (ratios 0)" : "+viscous_damping") : "",
              scene.contact.rolling_spring ? "+rolling_spring" : "");
  std::fflush(stdout);
  print_run(time_scene(std::move(scene), options));
  return 0;
}

// Cost per particle-step of the slope scene at several sizes (scales 0.2, 1,
// 5 and 20: about 2k, 10k, 50k and 200k balls, the block grown in plan so
// that each column of balls does the same), the same 10,000 steps for every
// size unless --steps is given; --scale S runs only the sizes up to S.
int run_sweep(const BenchmarkOptions& given) {
  BenchmarkOptions options = with_defaults(given);
  if (!options.liggghts_deck.empty())
    throw std::invalid_argument("--liggghts-deck writes one scene; for a size of the sweep use: slope --scale S --steps 10000 --liggghts-deck DIR");
  if (options.steps <= 0) options.steps = 10000;
  const double largest = given.scale > 1.0 ? given.scale : 20.0;
  std::printf("slope size sweep: %ld steps per size, threads %d, spatial sort every %ld rebuilds (-1: the scene's own, never), stepping: %s, effects off: %s\n",
              options.steps, options.threads, options.sort_interval, options.step_by_step ? "step by step" : "run_steps", disabled_list(options).c_str());
  std::printf("%10s %10s %12s %14s %16s %12s\n", "scale", "balls", "seconds", "ns/ball-step", "particle-steps/s", "contacts/ball");
  std::fflush(stdout);
  double lowest_cost = 0, highest_cost = 0, particle_steps = 0, seconds = 0;
  for (const double scale : {0.2, 1.0, 5.0, 20.0}) {
    if (scale > largest) break;
    BenchmarkOptions o = options;
    o.scale = scale;
    const TimedRun run = time_scene(make_slope_scene(o, RollingModel::sag_effect), o);
    const double cost = run.nanoseconds_per_particle_step();
    lowest_cost = lowest_cost == 0 ? cost : std::min(lowest_cost, cost);
    highest_cost = std::max(highest_cost, cost);
    particle_steps += run.particle_steps;
    seconds += run.seconds;
    std::printf("%10.1f %10zu %12.3f %14.1f %16.4g %12.2f\n", scale, run.balls_at_start, run.seconds, cost,
                run.particle_steps_per_second(), 2.0 * run.mean_ball_ball_contacts / static_cast<double>(run.balls_at_start));
    std::fflush(stdout);
  }
  std::printf("cost per particle-step, largest / smallest: %.2f\n", highest_cost / lowest_cost);
  std::printf("particle-steps/s: %.4g\n", particle_steps / seconds);
  return 0;
}

// The sweep's sizes, each built as a simulation ready to step.
std::vector<std::unique_ptr<dem::Simulation>> sweep_simulations(const BenchmarkOptions& options, const std::vector<double>& scales) {
  std::vector<std::unique_ptr<dem::Simulation>> simulations;
  for (const double scale : scales) {
    BenchmarkOptions o = options;
    o.scale = scale;
    Scene scene = make_slope_scene(o, RollingModel::sag_effect);
    apply_run_options(scene, o);
    simulations.push_back(std::make_unique<dem::Simulation>(std::move(scene.particles), std::move(scene.walls), scene.contact,
                                                            std::move(scene.effects), scene.settings));
    simulations.back()->run_steps(static_cast<std::uint64_t>(scene.settle_steps));  // untimed, as in time_scene
  }
  return simulations;
}

// Seconds and particle-steps of each size, summed separately over the even and the odd rounds.
struct InterleavedTimes {
  std::size_t sizes = 0;
  std::vector<double> seconds, particle_steps;  // [parity * sizes + size]
  // ns per particle-step of each size over the rounds of that parity (-1: all rounds).
  std::vector<double> costs(int parity) const {
    std::vector<double> cost(sizes);
    for (std::size_t size = 0; size < sizes; ++size) {
      double time = 0, steps = 0;
      for (std::size_t p = 0; p < 2; ++p)
        if (parity < 0 || static_cast<std::size_t>(parity) == p) time += seconds[p * sizes + size], steps += particle_steps[p * sizes + size];
      cost[size] = 1e9 * time / steps;
    }
    return cost;
  }
};

// Each round steps every size `chunk` steps, the first size turning round from round to round;
// by run_steps, or one step() at a time where `step_by_step` (as time_scene).
InterleavedTimes step_interleaved(std::vector<std::unique_ptr<dem::Simulation>>& simulations, long steps, long chunk, bool step_by_step) {
  using Clock = std::chrono::steady_clock;
  InterleavedTimes times;
  times.sizes = simulations.size();
  times.seconds.assign(2 * times.sizes, 0.0);
  times.particle_steps.assign(2 * times.sizes, 0.0);
  for (long round = 0; round * chunk < steps; ++round) {
    const long count = std::min(chunk, steps - round * chunk);
    for (std::size_t turn = 0; turn < times.sizes; ++turn) {
      const std::size_t size = (turn + static_cast<std::size_t>(round)) % times.sizes;
      dem::Simulation& simulation = *simulations[size];
      const double before = simulation.step_totals().particle_steps;
      const auto start = Clock::now();
      advance(simulation, count, step_by_step);
      const std::size_t slot = static_cast<std::size_t>(round % 2) * times.sizes + size;
      times.seconds[slot] += std::chrono::duration<double>(Clock::now() - start).count();
      times.particle_steps[slot] += simulation.step_totals().particle_steps - before;
    }
  }
  return times;
}

// The same sweep with the sizes stepped in turn, a chunk of steps at a time, within one process:
// this VM's speed drifts by 20-30 % from minute to minute (bench/RESULTS.md, issue 8, session 24:
// identical whole-sweep runs spread the one-thread factor from 1.5 to 1.9), and here every size
// is timed in the same minutes, so the drift falls on all sizes alike instead of on the factor.
// All sizes go through the same steps, each from its own state, to the same end states as the
// sweep's (the checksums say so). A size's cost is its seconds over its particle-steps, summed
// over the rounds; the factor is also given from the even and the odd rounds alone, which cover
// the same phases of the run (the fall, then the landing) and so show the measurement's spread.
int run_interleaved_sweep(const BenchmarkOptions& given) {
  BenchmarkOptions options = with_defaults(given);
  if (!options.liggghts_deck.empty()) throw std::invalid_argument("--liggghts-deck writes one scene: use slope --scale S --liggghts-deck DIR");
  if (options.steps <= 0) options.steps = 10000;
  const long chunk = 500;  // steps per size and round: at 2,000 balls about 25 ms, at 200,000 about 3.5 s
  const double largest = given.scale > 1.0 ? given.scale : 20.0;  // as run_sweep: --scale S, the sizes up to S
  std::vector<double> scales;
  for (const double scale : {0.2, 1.0, 5.0, 20.0})
    if (scale <= largest) scales.push_back(scale);
  auto simulations = sweep_simulations(options, scales);
  std::printf("slope size sweep, sizes interleaved: %ld steps per size in rounds of %ld, threads %d, spatial sort every %ld rebuilds "
              "(-1: the scene's own, never), untimed settling steps first: %ld (-1: the scene's own, none), stepping: %s, effects off: %s\n",
              options.steps, chunk, options.threads, options.sort_interval, options.settle_steps,
              options.step_by_step ? "step by step" : "run_steps", disabled_list(options).c_str());
  std::fflush(stdout);
  const InterleavedTimes times = step_interleaved(simulations, options.steps, chunk, options.step_by_step);
  std::printf("%10s %10s %14s %14s %14s %26s\n", "scale", "balls", "ns/ball-step", "even rounds", "odd rounds", "position checksum, m");
  const std::vector<double> all = times.costs(-1), even = times.costs(0), odd = times.costs(1);
  for (std::size_t size = 0; size < scales.size(); ++size) {
    double checksum = 0;
    for (const auto& position : simulations[size]->particles().position) checksum += position.sum();
    std::printf("%10.1f %10zu %14.1f %14.1f %14.1f %26.17g\n", scales[size], simulations[size]->particles().size(), all[size], even[size],
                odd[size], checksum);
  }
  const auto ratio = [](const std::vector<double>& c) { return *std::max_element(c.begin(), c.end()) / *std::min_element(c.begin(), c.end()); };
  std::printf("cost per particle-step, largest / smallest: %.3f (even rounds %.3f, odd rounds %.3f)\n", ratio(all), ratio(even), ratio(odd));
  double total_seconds = 0, total_steps = 0;
  for (std::size_t slot = 0; slot < times.seconds.size(); ++slot) total_seconds += times.seconds[slot], total_steps += times.particle_steps[slot];
  std::printf("particle-steps/s: %.4g\n", total_steps / total_seconds);
  return 0;
}

// The one-thread ball-ball loop by blocks of pairs (dem::one_thread_pair_block) against one pass
// over the whole pair list (block 0), compared inside one process: the slope at --scale S built
// twice, the two copies stepped in turn, 500 steps each a round, so that this VM's drift falls on
// both alike (as in slope_sweep_interleaved). The copies themselves differ: with the same code
// the second ran the 200,000-ball slope 1.6-3.6 % faster than the first (bench/RESULTS.md,
// issue 8, session 26; where each lies in memory). So neither copy keeps one way: each takes the
// blocks for two rounds and one pass for the next two, the other copy the other way, and the
// order within a round turns round every round. Each way's cost is summed over both copies, and
// so over the same rounds, the same phases of the run (the fall, then the landing), in both ways.
// The ratio is also given for each cycle of four rounds alone (each cycle balanced in the same
// way), which shows the measurement's spread. The two copies' checksums must be equal: the blocks
// change the timing, not the sums.
int run_pair_blocks(const BenchmarkOptions& given) {
  BenchmarkOptions options = with_defaults(given);
  if (options.threads != 1) throw std::invalid_argument("slope_pair_blocks compares the one-thread ball-ball loop: use --threads 1");
  if (!options.liggghts_deck.empty()) throw std::invalid_argument("--liggghts-deck writes one scene: use slope --scale S --liggghts-deck DIR");
  if (options.steps <= 0) options.steps = 10000;
  const long chunk = 500;
  const std::size_t engine_block = dem::one_thread_pair_block;
  const std::size_t blocks[2] = {0, engine_block};  // way 0: one pass; way 1: the engine's blocks
  auto simulations = sweep_simulations(options, {options.scale, options.scale});
  std::printf("slope at scale %g (%zu balls), one thread: pairs by blocks of %zu against one pass, %ld steps each in rounds of %ld\n",
              options.scale, simulations[0]->particles().size(), engine_block, options.steps, chunk);
  std::fflush(stdout);
  double seconds[2][2] = {{0, 0}, {0, 0}}, particle_steps[2][2] = {{0, 0}, {0, 0}};  // [copy][way]
  std::vector<double> cycle_ratios;
  double cycle_seconds[2] = {0, 0}, cycle_steps[2] = {0, 0};  // [way], this cycle of four rounds
  using Clock = std::chrono::steady_clock;
  for (long round = 0; round * chunk < options.steps; ++round) {
    const long count = std::min(chunk, options.steps - round * chunk);
    for (std::size_t turn = 0; turn < 2; ++turn) {
      const std::size_t copy = (turn + static_cast<std::size_t>(round)) % 2;
      const std::size_t way = (copy + static_cast<std::size_t>(round / 2)) % 2;
      dem::one_thread_pair_block = blocks[way];
      const double before = simulations[copy]->step_totals().particle_steps;
      const auto start = Clock::now();
      advance(*simulations[copy], count, options.step_by_step);
      const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      const double stepped = simulations[copy]->step_totals().particle_steps - before;
      seconds[copy][way] += elapsed;
      particle_steps[copy][way] += stepped;
      cycle_seconds[way] += elapsed;
      cycle_steps[way] += stepped;
    }
    if (round % 4 == 3) {
      cycle_ratios.push_back((cycle_seconds[1] / cycle_steps[1]) / (cycle_seconds[0] / cycle_steps[0]));
      cycle_seconds[0] = cycle_seconds[1] = cycle_steps[0] = cycle_steps[1] = 0;
    }
  }
  dem::one_thread_pair_block = engine_block;
  const auto cost = [&](std::size_t way) {  // ns per particle-step, both copies
    return 1e9 * (seconds[0][way] + seconds[1][way]) / (particle_steps[0][way] + particle_steps[1][way]);
  };
  std::printf("one pass: %.2f ns per particle-step, blocks: %.2f ns\n", cost(0), cost(1));
  for (std::size_t copy = 0; copy < 2; ++copy) {
    double checksum = 0;
    for (const auto& position : simulations[copy]->particles().position) checksum += position.sum();
    std::printf("copy %zu: %.2f ns per particle-step, position checksum %.17g m\n", copy,
                1e9 * (seconds[copy][0] + seconds[copy][1]) / (particle_steps[copy][0] + particle_steps[copy][1]), checksum);
  }
  std::printf("cost with blocks / one pass: %.4f; by cycle of four rounds:", cost(1) / cost(0));
  for (const double ratio : cycle_ratios) std::printf(" %.4f", ratio);
  std::printf("\n");
  std::printf("particle-steps/s: %.4g\n", 1e9 / cost(1));
  return 0;
}

struct Benchmark {
  std::string name;
  std::function<int(const BenchmarkOptions&)> run;
};

const std::vector<Benchmark>& registry() {
  static const std::vector<Benchmark> benchmarks = {
      {"slope", [](const BenchmarkOptions& o) { return run_scene([](const BenchmarkOptions& b) { return make_slope_scene(b, RollingModel::sag_effect); }, o); }},
      {"pile", [](const BenchmarkOptions& o) { return run_scene([](const BenchmarkOptions& b) { return make_pile_scene(b, RollingModel::sag_effect); }, o); }},
      {"pile_jittered",
       [](const BenchmarkOptions& o) { return run_scene([](const BenchmarkOptions& b) { return make_pile_scene(b, RollingModel::sag_effect, 0.02); }, o); }},
      {"slope_rolling_spring",
       [](const BenchmarkOptions& o) { return run_scene([](const BenchmarkOptions& b) { return make_slope_scene(b, RollingModel::rolling_spring); }, o); }},
      {"pile_rolling_spring",
       [](const BenchmarkOptions& o) { return run_scene([](const BenchmarkOptions& b) { return make_pile_scene(b, RollingModel::rolling_spring); }, o); }},
      {"slope_sweep", run_sweep},
      {"slope_sweep_interleaved", run_interleaved_sweep},
      {"slope_pair_blocks", run_pair_blocks},
  };
  return benchmarks;
}

}  // namespace

std::vector<std::string> benchmark_names() {
  std::vector<std::string> names;
  for (const auto& b : registry()) names.push_back(b.name);
  return names;
}

int run_benchmark(const std::string& name, const BenchmarkOptions& options) {
  for (const auto& b : registry())
    if (b.name == name) return b.run(options);
  std::string valid;
  for (const auto& n : benchmark_names()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown benchmark '" + name + "'; valid: " + valid);
}

}  // namespace talus::bench
