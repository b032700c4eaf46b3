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

nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream stream(file);
  return nlohmann::json::parse(stream);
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
    const auto summary = read_json(runs / name / "summary.json");
    CHECK(summary["scenario"] == name);
    CHECK(summary["ball_count"] == 2);
  }
  std::ifstream resolved(runs / "friction-0.3" / "resolved_config.toml");
  std::stringstream resolved_text;
  resolved_text << resolved.rdbuf();
  CHECK_THAT(resolved_text.str(), ContainsSubstring("friction = 0.3"));
  CHECK_FALSE(std::filesystem::exists(runs / "unstable" / "summary.json"));
  CHECK_THAT(result.output, ContainsSubstring("scenario 'unstable': FAILED (exit 2"));
  const auto index = read_json(runs / "scenarios.json");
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

TEST_CASE("SIGTERM to the parent of a scenario run reaches the running scenario, which writes its checkpoint; none starts after it", "[fast][scenario][checkpoint]") {
  ScratchDirectory scratch;
  std::ifstream gate(std::string(TALUS_SOURCE_DIR) + "/configs/examples/box_gate.toml");
  std::stringstream gate_text;
  gate_text << gate.rdbuf();
  const auto scene_file = scratch.write("two.toml", gate_text.str() + "\n[[scenario]]\nname = \"first\"\n\n[[scenario]]\nname = \"second\"\n");
  const auto runs = scratch.path() / "runs", log = scratch.path() / "parent.log", status = scratch.path() / "status";
  // One scenario at a time, each far longer (1000 s simulated) than the test: "first" runs and
  // "second" waits. The signal goes to the parent alone (as `kill PID` or a batch system sends it),
  // once "first" is stepping; `timeout` ends everything if the signal were never passed on.
  std::string command = "timeout 120 sh -c \"'";
  command.append(TALUS_EXECUTABLE).append("' run '").append(scene_file.string()).append("' -o '").append(runs.string());
  command.append("' --jobs 1 --threads 1 --set time.duration=1000 --set stop.when_settled=false > '").append(log.string());
  command.append("' 2>&1 & pid=\\$!; while [ ! -e '").append((runs / "first" / "energy.csv.partial").string());
  command.append("' ]; do sleep 0.05; done; sleep 0.5; kill -TERM \\$pid; wait \\$pid; echo \\$? > '").append(status.string()).append("'\"");
  const int outcome = std::system(command.c_str());
  std::system(("pkill -KILL -f '" + runs.string() + "' > /dev/null 2>&1").c_str());  // nothing left running, whatever happened
  std::ifstream parent_log(log);
  std::stringstream parent_output;
  parent_output << parent_log.rdbuf();
  INFO(parent_output.str());
  REQUIRE(outcome == 0);
  std::ifstream status_file(status);
  int parent_status = -1;
  status_file >> parent_status;
  CHECK(parent_status == 143);  // 128 + SIGTERM, as a single run's
  CHECK(std::filesystem::exists(runs / "first" / "checkpoint.h5"));
  CHECK_FALSE(std::filesystem::exists(runs / "first" / "summary.json"));
  CHECK_FALSE(std::filesystem::exists(runs / "second"));
  const auto index = read_json(runs / "scenarios.json");
  REQUIRE(index.size() == 2);
  CHECK(index[0]["exit_code"] == 143);
  CHECK(index[1]["exit_code"] == -1);  // never started
  CHECK_THAT(parent_output.str(), ContainsSubstring("stopped with a checkpoint: first") && ContainsSubstring("not started: second"));
}

TEST_CASE("a scenario whose parent is killed (SIGKILL) stops with its checkpoint instead of running on", "[fast][scenario][checkpoint]") {
  ScratchDirectory scratch;
  std::ifstream gate(std::string(TALUS_SOURCE_DIR) + "/configs/examples/box_gate.toml");
  std::stringstream gate_text;
  gate_text << gate.rdbuf();
  const auto scene_file = scratch.write("one.toml", gate_text.str() + "\n[[scenario]]\nname = \"only\"\n\n[[scenario]]\nname = \"next\"\n");
  const auto runs = scratch.path() / "runs";
  const auto checkpoint = runs / "only" / "checkpoint.h5";
  // No handler runs in the parent; the scenario process learns of its end from the kernel
  // (PR_SET_PDEATHSIG) and stops as if sent SIGTERM. The loop waits for its checkpoint, 60 s at most.
  std::string command = "timeout 120 sh -c \"'";
  command.append(TALUS_EXECUTABLE).append("' run '").append(scene_file.string()).append("' -o '").append(runs.string());
  command.append("' --jobs 1 --threads 1 --set time.duration=1000 --set stop.when_settled=false > /dev/null 2>&1 & pid=\\$!; while [ ! -e '");
  command.append((runs / "only" / "energy.csv.partial").string()).append("' ]; do sleep 0.05; done; sleep 0.5; kill -KILL \\$pid; ");
  command.append("for i in \\$(seq 600); do [ -e '").append(checkpoint.string()).append("' ] && break; sleep 0.1; done; sleep 0.5\"");
  const int outcome = std::system(command.c_str());
  // "[o]nly": the pattern matches the scenario's command line, not that of the shell running pgrep.
  const int still_running = std::system(("pgrep -f '" + runs.string() + "/[o]nly' > /dev/null 2>&1").c_str());
  std::system(("pkill -KILL -f '" + runs.string() + "' > /dev/null 2>&1").c_str());  // nothing left running, whatever happened
  CHECK(outcome == 0);
  CHECK(std::filesystem::exists(checkpoint));
  CHECK_FALSE(std::filesystem::exists(runs / "only" / "summary.json"));
  CHECK(still_running != 0);  // the scenario process has ended
}
