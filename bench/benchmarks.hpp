// Benchmarks run by `talus bench NAME`: scenes built in code, timed stepping,
// the last printed line is `particle-steps/s: <value>`.
#pragma once

#include <string>
#include <vector>

namespace talus::bench {

struct BenchmarkOptions {
  int threads = 1;
  std::vector<std::string> disabled_effects;  // e.g. "rolling_resistance", "shear_spring", "viscous_damping"
  long steps = 0;                             // 0: the benchmark's own default
  double scale = 1.0;                         // ball-count multiplier where the benchmark supports it
  long settle_steps = -1;                     // untimed steps before the timing; -1: the benchmark's own
  double skin = 0.0;                          // m, Verlet skin of the neighbour lists; 0: the benchmark's own
  long sort_interval = -1;                    // rebuilds between spatial sorts (0: never); -1: the benchmark's own
  bool zero_damping_ratios = false;           // viscous damping on with both ratios 0: the dashpot's arithmetic at undamped dynamics
  std::string contact_law = "linear";         // "linear" (linear spring, Coulomb spring) or "hertz" (Hertz, Mindlin): see bench_laws
  bool step_by_step = false;                  // time step() by step() (as the pipeline's run loop) instead of run_steps
  std::string liggghts_deck;                  // not empty: write the scene as a LIGGGHTS input deck into this directory, run nothing
};

// The contact-law families a benchmark can run with (BenchmarkOptions::contact_law).
inline const std::vector<std::string> bench_laws = {"linear", "hertz"};

// Names of the registered benchmarks, for `talus bench --help` and errors.
std::vector<std::string> benchmark_names();

// Runs one benchmark, printing its figures to standard output; returns 0, or
// throws std::invalid_argument naming the valid benchmarks for an unknown name.
int run_benchmark(const std::string& name, const BenchmarkOptions& options);

}  // namespace talus::bench
