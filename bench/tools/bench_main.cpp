// A small stand-alone runner of the benchmarks, the same as `talus bench`
// without the rest of the pipeline:
//   NAME [--threads N] [--disable EFFECT]... [--steps N] [--scale S] [--settle N] [--skin M] [--sort REBUILDS]
//   [--zero-damping-ratios] [--step-by-step]
// Built twice (bench/CMakeLists.txt): talus_bench_run with the full engine,
// and talus_bench_minimal with TALUS_MINIMAL_ENGINE, whose registries hold
// only the undamped linear law without shear spring and gravity; the
// minimal build needs every optional effect switched off, which it does
// itself.
#include "bench/benchmarks.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>

int main(int argc, char** argv) {
  talus::bench::BenchmarkOptions options;
  std::string name;
  try {
    for (int a = 1; a < argc; ++a) {
      const std::string arg = argv[a];
      const auto value = [&]() -> std::string {
        if (a + 1 >= argc) throw std::invalid_argument(arg + " needs a value");
        return argv[++a];
      };
      if (arg == "--threads") options.threads = std::stoi(value());
      else if (arg == "--disable") options.disabled_effects.push_back(value());
      else if (arg == "--steps") options.steps = std::stol(value());
      else if (arg == "--scale") options.scale = std::stod(value());
      else if (arg == "--settle") options.settle_steps = std::stol(value());
      else if (arg == "--skin") options.skin = std::stod(value());
      else if (arg == "--sort") options.sort_interval = std::stol(value());
      else if (arg == "--zero-damping-ratios") options.zero_damping_ratios = true;
      else if (arg == "--step-by-step") options.step_by_step = true;
      else if (!arg.empty() && arg[0] != '-' && name.empty()) name = arg;
      else throw std::invalid_argument("unknown argument '" + arg + "'");
    }
    if (name.empty()) throw std::invalid_argument("usage: NAME [--threads N] [--disable EFFECT]... [--steps N] [--scale S] [--settle N] [--skin M] [--sort REBUILDS] [--zero-damping-ratios] [--step-by-step]");
#ifdef TALUS_MINIMAL_ENGINE
    options.disabled_effects = {"rolling_resistance", "shear_spring", "viscous_damping"};
    std::printf("minimal engine build (TALUS_MINIMAL_ENGINE): linear law, no shear spring, undamped; gravity only\n");
#endif
    return talus::bench::run_benchmark(name, options);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "error: %s\n", error.what());
    return 2;
  }
}
