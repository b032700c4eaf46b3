// [[scenario]] entries: expansion of sweeps into named runs, overrides checked
// like the file (an unknown key names its own line), and `talus run` running
// every scenario in its own process and subdirectory with an exit status
// that reflects failures; SIGTERM to that parent stops each running scenario
// with its checkpoint and starts no other, and so does the parent's death.
#include "pipeline/config.hpp"
#include "pipeline/scenario_runner.hpp"
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>

using namespace talus::pipeline;
using namespace talus::pipeline::testing;
using Catch::Matchers::ContainsSubstring;

namespace {

// minimal_scene() (a floor and two balls, 1 s) plus scenarios; line numbers matter below.
std::string scenarios_text() {
  return minimal_scene() + R"(
[[scenario]]
name = "base"

[[scenario]]
name = "friction"
overrides = { "effects.viscous_damping.ball_wall.restitution" = 0.5 }
sweep = { "contact.ball_wall.friction" = [0.3, 0.6] }
)";
}

std::size_t line_of(const std::string& text, const std::string& part) {
  const auto position = text.find(part);
  REQUIRE(position != std::string::npos);
  return static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(position), '\n')) + 1;
}

}  // namespace

TEST_CASE("scenarios expand sweeps into named runs and apply their overrides", "[fast][scenario]") {
  const std::string text = scenarios_text();
  const SceneConfig base = parse_scene_config(text, "scene.toml");
  CHECK(base.scenario_names == std::vector<std::string>{"base", "friction-0.3", "friction-0.6"});
  CHECK(base.contact.ball_wall.friction == 0.4);
  CHECK_FALSE(base.effects.viscous_damping.has_value());
  CHECK(base.resolved_toml.find("scenario") == std::string::npos);  // a resolved config is one scene

  const SceneConfig swept = parse_scene_config(text, "scene.toml", {}, std::string("friction-0.6"));
  CHECK(swept.scenario == "friction-0.6");
  CHECK(swept.contact.ball_wall.friction == 0.6);
  REQUIRE(swept.effects.viscous_damping.has_value());
  CHECK(swept.effects.viscous_damping->ball_wall->restitution == 0.5);
  CHECK(swept.resolved_toml.find("friction = 0.6") != std::string::npos);
  // --set comes after the scenario's own values.
  const SceneConfig overridden = parse_scene_config(text, "scene.toml", {"contact.ball_wall.friction=0.7"}, std::string("friction-0.6"));
  CHECK(overridden.contact.ball_wall.friction == 0.7);
  const SceneConfig plain = parse_scene_config(text, "scene.toml", {}, std::string("base"));
  CHECK(plain.contact.ball_wall.friction == 0.4);
}

TEST_CASE("a sweep over two keys runs every combination, in key order", "[fast][scenario]") {
  const std::string text = minimal_scene() + R"(
[[scenario]]
name = "grid"
sweep = { "contact.ball_wall.friction" = [0.3, 0.6], "release.seed" = [1, 2, 3] }
)";
  const SceneConfig base = parse_scene_config(text, "scene.toml");
  // toml++ keeps an inline table's keys sorted: contact... before release...
  CHECK(base.scenario_names == std::vector<std::string>{"grid-0.3-1", "grid-0.3-2", "grid-0.3-3", "grid-0.6-1", "grid-0.6-2",
                                                        "grid-0.6-3"});
}

TEST_CASE("bad [[scenario]] entries are refused naming the entry", "[fast][scenario]") {
  std::string text = scenarios_text();
  text.replace(text.find("\"contact.ball_wall.friction\""), 28, "\"contact.ball_wall.fricton\"");
  const auto line = line_of(text, "fricton");
  try {
    parse_scene_config(text, "scene.toml", {}, std::string("friction-0.3"));
    FAIL("the scenario loaded");
  } catch (const ConfigError& error) {
    INFO(error.what());
    CHECK(has_diagnostic(error.diagnostics(), {"scene.toml:" + std::to_string(line) + ":", "unknown key 'fricton'",
                                               "did you mean 'friction'"}));
  }
  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "[[scenario]]\nname = \"a\"\n[[scenario]]\nname = \"a\"\n"),
                       {"scenario name \"a\" is used twice"}));
  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "[[scenario]]\nname = \"a\"\nsweep = { \"release.seed\" = 3 }\n"),
                       {"scene.toml:", "sweep \"release.seed\": expected a non-empty array"}));
  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "[[scenario]]\nname = \"a/b\"\n"), {"must be non-empty and contain no '/'"}));
  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "[[scenario]]\nname = \"a\"\noverides = {}\n"),
                       {"unknown key 'overides' in [[scenario]]", "did you mean 'overrides'"}));
}

TEST_CASE("talus run runs every scenario in its own subdirectory; the exit status reflects failures", "[fast][scenario]") {
  ScratchDirectory scratch;
  // A dt over the stable limit is found when the run starts, so "unstable" passes validation and fails running.
  std::string text = scenarios_text() + "\n[[scenario]]\nname = \"unstable\"\noverrides = { \"time.dt\" = 0.1 }\n";
  text.replace(text.find("duration = 1.0"), 14, "duration = 0.2");
  const auto scene_file = scratch.write("scene.toml", text);
  const auto runs = scratch.path() / "runs";
  const auto result = run_talus("run '" + scene_file.string() + "' -o '" + runs.string() + "' --jobs 2");
  INFO(result.output);
  CHECK(result.exit_code == 2);  // the one failure is bad input
  for (const char* name : {"base", "friction-0.3", "friction-0.6"}) {
    INFO(name);
    const auto summary = json_of(runs / name / "summary.json");
    CHECK(summary["scenario"] == name);
    CHECK(summary["ball_count"] == 2);
  }
  const std::string resolved_text = text_of(runs / "friction-0.3" / "resolved_config.toml");
  CHECK_THAT(resolved_text, ContainsSubstring("friction = 0.3"));
  CHECK_FALSE(std::filesystem::exists(runs / "unstable" / "summary.json"));
  CHECK_THAT(result.output, ContainsSubstring("scenario 'unstable': FAILED (exit 2"));
  const auto index = json_of(runs / "scenarios.json");
  REQUIRE(index.size() == 4);
  CHECK(index[0]["exit_code"] == 0);
  CHECK(index[3]["name"] == "unstable");
  CHECK(index[3]["exit_code"] == 2);

  // Without the failing scenario: exit 0.
  const auto passing = run_talus("run '" + scene_file.string() + "' -o '" + (scratch.path() / "again").string() +
                                 "' --scenario base");
  CHECK(passing.exit_code == 0);
  CHECK(std::filesystem::exists(scratch.path() / "again" / "summary.json"));  // one scenario: in the run directory itself

  // An unknown key in an override fails before anything runs, naming the line.
  std::string bad = text;
  bad.replace(bad.find("\"time.dt\""), 9, "\"time.dtt\"");
  const auto bad_file = scratch.write("bad.toml", bad);
  const auto refused = run_talus("run '" + bad_file.string() + "' -o '" + (scratch.path() / "bad").string() + "'");
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.output, ContainsSubstring("bad.toml:" + std::to_string(line_of(bad, "time.dtt")) + ":") &&
                                 ContainsSubstring("unknown key 'dtt' in [time]"));
  CHECK_FALSE(std::filesystem::exists(scratch.path() / "bad" / "base"));
}

TEST_CASE("scenario parallelism fills the cores", "[fast][scenario]") {
  CHECK(scenario_parallelism(2, 2, 0, 0).threads == 1);
  CHECK(scenario_parallelism(2, 2, 0, 0).jobs == 2);
  CHECK(scenario_parallelism(1, 2, 0, 0).threads == 2);
  CHECK(scenario_parallelism(1, 2, 0, 0).jobs == 1);
  CHECK(scenario_parallelism(5, 16, 0, 0).threads == 3);
  CHECK(scenario_parallelism(5, 16, 0, 0).jobs == 5);
  CHECK(scenario_parallelism(3, 2, 2, 0).jobs == 1);
  CHECK(scenario_parallelism(3, 2, 1, 3).jobs == 3);
}

namespace {

// Whether process `pid` still runs (a zombie, ended but not yet reaped, does not).
bool process_running(long pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (pid <= 0 || !std::getline(stat, line)) return false;
  const auto state = line.find(") ");
  return state != std::string::npos && state + 2 < line.size() && line[state + 2] != 'Z';
}

// The pids of the scenario processes the parent's log names ("started (process N)").
std::vector<long> scenario_pids(const std::string& parent_log) {
  std::vector<long> pids;
  const std::string marker = "started (process ";
  for (auto at = parent_log.find(marker); at != std::string::npos; at = parent_log.find(marker, at + 1))
    pids.push_back(std::stol(parent_log.substr(at + marker.size())));
  return pids;
}

// Starts `talus run SCENE -o RUNS --jobs 1` for a long run (1000 s simulated) in the background,
// its log in LOG and its pid in PID_FILE, waits until the first scenario steps (its
// energy.csv.partial exists, and 0.5 s more), then runs `then` (shell text; $pid is the parent).
// Only sh and coreutils; `timeout` ends the lot should the test hang.
int run_scenarios_then(const std::filesystem::path& scene, const std::filesystem::path& runs, const std::string& first,
                       const std::filesystem::path& log, const std::filesystem::path& pid_file, const std::string& then) {
  std::string command = "timeout 120 sh -c \"'";
  command.append(TALUS_EXECUTABLE).append("' run '").append(scene.string()).append("' -o '").append(runs.string());
  command.append("' --jobs 1 --threads 1 --set time.duration=1000 --set stop.when_settled=false > '").append(log.string());
  command.append("' 2>&1 & pid=\\$!; echo \\$pid > '").append(pid_file.string()).append("'; while [ ! -e '");
  command.append((runs / first / "energy.csv.partial").string()).append("' ]; do sleep 0.05; done; sleep 0.5; ").append(then).append("\"");
  return std::system(command.c_str());
}

// Kills whatever of the parent and its scenarios still runs (the test failed, or hung).
void kill_leftovers(const std::filesystem::path& pid_file, const std::string& parent_log) {
  std::vector<long> pids = scenario_pids(parent_log);
  std::ifstream in(pid_file);
  long parent = 0;
  if (in >> parent) pids.push_back(parent);
  for (const long pid : pids)
    if (process_running(pid)) kill(static_cast<pid_t>(pid), SIGKILL);
}

std::string gate_with_scenarios(const std::string& first, const std::string& second) {
  return text_of(std::string(TALUS_SOURCE_DIR) + "/configs/examples/box_gate.toml") + "\n[[scenario]]\nname = \"" + first +
         "\"\n\n[[scenario]]\nname = \"" + second + "\"\n";
}

}  // namespace

TEST_CASE("SIGTERM to the parent of a scenario run reaches the running scenario, which writes its checkpoint; none starts after it", "[fast][scenario][checkpoint]") {
  ScratchDirectory scratch;
  const auto scene = scratch.write("two.toml", gate_with_scenarios("first", "second"));
  const auto runs = scratch.path() / "runs", log = scratch.path() / "parent.log", pid_file = scratch.path() / "pid";
  const auto status_file = scratch.path() / "status";
  // One scenario at a time: "first" runs and "second" waits. The signal goes to the parent alone,
  // as `kill PID` or a batch system sends it.
  const int outcome = run_scenarios_then(scene, runs, "first", log, pid_file, "kill -TERM \\$pid; wait \\$pid; echo \\$? > '" + status_file.string() + "'");
  const std::string parent_log = text_of(log);
  kill_leftovers(pid_file, parent_log);
  INFO(parent_log);
  REQUIRE(outcome == 0);
  int parent_status = -1;
  std::ifstream(status_file) >> parent_status;
  CHECK(parent_status == 143);  // 128 + SIGTERM, as a single run's
  const std::vector<long> children = scenario_pids(parent_log);
  REQUIRE(children.size() == 1);
  CHECK_FALSE(process_running(children[0]));
  CHECK(std::filesystem::exists(runs / "first" / "checkpoint.h5"));
  CHECK_FALSE(std::filesystem::exists(runs / "first" / "summary.json"));
  CHECK_FALSE(std::filesystem::exists(runs / "second"));
  const auto index = json_of(runs / "scenarios.json");
  REQUIRE(index.size() == 2);
  CHECK(index[0]["exit_code"] == 143);
  CHECK(index[1]["exit_code"] == -1);  // never started
  CHECK_THAT(parent_log, ContainsSubstring("stopped with a checkpoint: first") && ContainsSubstring("not started: second"));
}

TEST_CASE("a scenario whose parent is killed (SIGKILL) stops with its checkpoint instead of running on", "[fast][scenario][checkpoint]") {
  ScratchDirectory scratch;
  const auto scene = scratch.write("one.toml", gate_with_scenarios("only", "next"));
  const auto runs = scratch.path() / "runs", log = scratch.path() / "parent.log", pid_file = scratch.path() / "pid";
  const auto checkpoint = runs / "only" / "checkpoint.h5";
  // No handler runs in the parent; the scenario process learns of its end from the kernel
  // (PR_SET_PDEATHSIG) and stops as if sent SIGTERM. The shell waits for its checkpoint, 60 s at most.
  const int outcome = run_scenarios_then(scene, runs, "only", log, pid_file,
                                         "kill -KILL \\$pid; for i in \\$(seq 600); do [ -e '" + checkpoint.string() +
                                             "' ] && break; sleep 0.1; done; sleep 0.5");
  const std::string parent_log = text_of(log);
  const std::vector<long> children = scenario_pids(parent_log);
  const bool child_ran_on = !children.empty() && process_running(children[0]);
  kill_leftovers(pid_file, parent_log);
  INFO(parent_log);
  CHECK(outcome == 0);
  REQUIRE(children.size() == 1);
  CHECK_FALSE(child_ran_on);  // the scenario process has ended
  CHECK(std::filesystem::exists(checkpoint));
  CHECK_FALSE(std::filesystem::exists(runs / "only" / "summary.json"));
}
