// Runs every [[scenario]] of a scene file: each is first loaded and validated
// (all errors of all scenarios are reported together, before anything runs),
// then run as its own `talus run CONFIG --scenario NAME -o RUN_DIR/NAME`
// process (posix_spawn of the talus executable itself), up to `jobs` at a
// time. Each child's console output goes to RUN_DIR/NAME/console.log; the
// parent writes RUN_DIR/scenarios.json (name, directory, exit code, wall
// time of each). Scenarios that share a stage (mesh, packing) share its cache
// entry: the first to need it computes it while the others wait on the
// entry's lock (release_cache.hpp).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace talus::pipeline {

struct ScenarioRunRequest {
  std::filesystem::path config_file;
  std::vector<std::string> overrides;     // the command line's --set KEY=VALUE, passed to every scenario
  std::filesystem::path run_directory;    // scenarios go to run_directory / NAME
  int threads = 0;                        // per scenario; 0: cores / parallel scenarios (at least 1)
  int jobs = 0;                           // scenarios at a time; 0: cores / threads (at least 1)
  std::filesystem::path executable;       // the talus binary; empty: this process's own (/proc/self/exe)
};

// The exit code of the whole: 0 when every scenario succeeded, 2 when the
// scenarios are invalid or the failures were all bad input (exit 2), else 1.
// Throws ConfigError (nothing run) when a scenario does not validate.
int run_scenarios(const ScenarioRunRequest& request);

// Threads per scenario and scenarios at a time for `scenario_count` scenarios on `cores` cores.
struct ScenarioParallelism {
  int threads = 1;
  int jobs = 1;
};
ScenarioParallelism scenario_parallelism(int scenario_count, int cores, int requested_threads, int requested_jobs);

}  // namespace talus::pipeline
