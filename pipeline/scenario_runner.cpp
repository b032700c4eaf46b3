// Parallel scenario runs as child processes (see scenario_runner.hpp).
#include "pipeline/scenario_runner.hpp"

#include "pipeline/atomic_file.hpp"
#include "pipeline/config.hpp"
#include "pipeline/config_schema.hpp"
#include "pipeline/run_interruption.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <map>
#include <set>
#include <string_view>
#include <thread>

extern char** environ;

namespace talus::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

struct ScenarioProcess {
  std::string name;
  std::filesystem::path directory;
  pid_t pid = -1;
  Clock::time_point start;
  int exit_code = -1;  // -1: not finished; 128 + n: killed by signal n
  double seconds = 0.0;
};

// Loads every scenario; all their errors together (each distinct text once).
void validate_all(const ScenarioRunRequest& request, const std::vector<std::string>& names) {
  std::vector<ConfigDiagnostic> all;
  std::set<std::string> seen;
  for (const auto& name : names) {
    auto overrides = request.overrides;
    overrides.push_back("output.directory=" + schema::toml_string((request.run_directory / name).string()));
    try {
      load_scene_config(request.config_file, overrides, name);
    } catch (const ConfigError& error) {
      for (const auto& diagnostic : error.diagnostics())
        if (seen.insert(diagnostic.text()).second) all.push_back(diagnostic);
    }
  }
  if (!all.empty()) throw ConfigError(std::move(all));
}

std::filesystem::path own_executable() {
  std::error_code error;
  auto path = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) throw InputError("cannot find the talus executable (/proc/self/exe) to run the scenarios");
  return path;
}

pid_t spawn(const std::filesystem::path& executable, const std::vector<std::string>& arguments, const std::filesystem::path& console) {
  std::vector<char*> argv;
  for (const auto& argument : arguments) argv.push_back(const_cast<char*>(argument.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, console.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  // The environment, and the parent's pid for stop_when_scenario_parent_dies.
  std::vector<std::string> variables;
  for (char** entry = environ; *entry != nullptr; ++entry)
    if (std::string_view(*entry).rfind(std::string(scenario_parent_variable) + "=", 0) != 0) variables.emplace_back(*entry);
  variables.push_back(fmt::format("{}={}", scenario_parent_variable, getpid()));
  std::vector<char*> environment;
  for (auto& variable : variables) environment.push_back(variable.data());
  environment.push_back(nullptr);
  pid_t pid = -1;
  const int status = posix_spawn(&pid, executable.c_str(), &actions, nullptr, argv.data(), environment.data());
  posix_spawn_file_actions_destroy(&actions);
  if (status != 0) throw std::runtime_error(fmt::format("cannot start {}: {}", executable.string(), std::strerror(status)));
  return pid;
}

std::vector<std::string> child_arguments(const ScenarioRunRequest& request, const ScenarioProcess& process, int threads) {
  std::vector<std::string> arguments{"talus", "run", request.config_file.string(), "--scenario", process.name,
                                     "-o", process.directory.string(), "--threads", std::to_string(threads)};
  for (const auto& override_text : request.overrides) {
    arguments.push_back("--set");
    arguments.push_back(override_text);
  }
  return arguments;
}

void write_scenario_index(const std::filesystem::path& run_directory, const std::vector<ScenarioProcess>& processes) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const auto& p : processes)
    j.push_back({{"name", p.name}, {"directory", p.name}, {"exit_code", p.exit_code}, {"wall_time_s", p.seconds}});
  write_file_atomically(run_directory / "scenarios.json", j.dump(2) + "\n");
}

// An interrupt of the parent (Ctrl-C, SIGTERM from `kill`, a batch system or `timeout`) goes on to
// the running scenarios as SIGTERM: each writes its checkpoint and exits with 143. SIGTERM, not a
// second SIGINT, because a terminal's Ctrl-C reaches them too, and a second SIGINT ends a run at
// once, without its checkpoint (a repeated SIGTERM is ignored).
void pass_on_interrupt(const std::vector<ScenarioProcess>& processes) {
  for (const auto& p : processes)
    if (p.pid > 0 && p.exit_code < 0) kill(p.pid, SIGTERM);
}

// Waits for one of the scenario processes to end; records its exit code. Polls (every 50 ms), so
// that an interrupt arriving at any moment is passed on (once: `passed_on`).
void reap_one(std::vector<ScenarioProcess>& processes, bool& passed_on) {
  while (true) {
    if (interrupt_signal() != 0 && !passed_on) {
      pass_on_interrupt(processes);
      passed_on = true;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid == 0 || (pid < 0 && errno == EINTR)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    if (pid < 0) throw std::runtime_error(fmt::format("waiting for the scenario processes: {}", std::strerror(errno)));
    for (auto& p : processes) {
      if (p.pid != pid || p.exit_code >= 0) continue;
      p.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
      p.seconds = std::chrono::duration<double>(Clock::now() - p.start).count();
      const std::string outcome = p.exit_code == 0 ? "done" : fmt::format("FAILED (exit {}; see {})", p.exit_code, (p.directory / "console.log").string());
      spdlog::info("scenario '{}': {} in {:.1f} s", p.name, outcome, p.seconds);
      return;
    }
  }
}

// After an interrupt: which scenarios were stopped (with a checkpoint) and which never started; 128 + signal.
int report_interrupt(const std::filesystem::path& run_directory, const std::vector<ScenarioProcess>& processes, int signal_number) {
  std::vector<std::string> stopped, not_started;
  for (const auto& p : processes) {
    if (p.pid < 0) not_started.push_back(p.name);
    else if (p.exit_code == 128 + SIGTERM || p.exit_code == 128 + SIGINT) stopped.push_back(p.name);
  }
  spdlog::warn("interrupted by signal {}: stopped with a checkpoint: {} (continue each with: talus run --resume {}/NAME); not started: {}",
               signal_number, stopped.empty() ? "none" : fmt::format("{}", fmt::join(stopped, ", ")), run_directory.string(),
               not_started.empty() ? "none" : fmt::format("{} (run each with --scenario NAME)", fmt::join(not_started, ", ")));
  return 128 + signal_number;
}

}  // namespace

ScenarioParallelism scenario_parallelism(int scenario_count, int cores, int requested_threads, int requested_jobs) {
  cores = std::max(cores, 1);
  ScenarioParallelism result;
  const int concurrent = std::clamp(std::min(scenario_count, cores), 1, cores);
  result.threads = requested_threads > 0 ? requested_threads : std::max(1, cores / concurrent);
  result.jobs = requested_jobs > 0 ? requested_jobs : std::max(1, cores / result.threads);
  return result;
}

int run_scenarios(const ScenarioRunRequest& request) {
  const SceneConfig base = load_scene_config(request.config_file, request.overrides);
  validate_all(request, base.scenario_names);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const auto parallel = scenario_parallelism(static_cast<int>(base.scenario_names.size()), cores, request.threads, request.jobs);
  const auto executable = request.executable.empty() ? own_executable() : request.executable;
  spdlog::info("{} scenarios of {}: {} at a time, {} thread{} each, in {}", base.scenario_names.size(), request.config_file.string(),
               parallel.jobs, parallel.threads, parallel.threads == 1 ? "" : "s", request.run_directory.string());
  std::vector<ScenarioProcess> processes;
  for (const auto& name : base.scenario_names) {
    ScenarioProcess process;
    process.name = name;
    process.directory = request.run_directory / name;
    processes.push_back(std::move(process));
  }
  const InterruptHandlerScope interrupt_scope;  // the handlers only while the scenarios run
  bool passed_on = false;
  std::size_t running = 0;
  for (auto& process : processes) {
    if (running == static_cast<std::size_t>(parallel.jobs)) {
      reap_one(processes, passed_on);
      --running;
    }
    if (interrupt_signal() != 0) break;  // no scenario starts after an interrupt
    std::filesystem::create_directories(process.directory);
    process.start = Clock::now();
    process.pid = spawn(executable, child_arguments(request, process, parallel.threads), process.directory / "console.log");
    spdlog::info("scenario '{}': started (process {})", process.name, process.pid);
    ++running;
  }
  for (; running > 0; --running) reap_one(processes, passed_on);
  write_scenario_index(request.run_directory, processes);
  if (const int signal_number = interrupt_signal()) return report_interrupt(request.run_directory, processes, signal_number);
  bool only_bad_input = true, all_ok = true;
  for (const auto& p : processes) {
    all_ok = all_ok && p.exit_code == 0;
    only_bad_input = only_bad_input && (p.exit_code == 0 || p.exit_code == 2);
  }
  return all_ok ? 0 : only_bad_input ? 2 : 1;
}

}  // namespace talus::pipeline
