// Interrupted runs: a run stopped by SIGTERM (simulated at a given step
// through TALUS_TEST_INTERRUPT_AT_STEP, so the test is deterministic) writes
// checkpoint.h5 and exits with 128 + 15; `talus run --resume RUN_DIR` then
// finishes it, and every output equals the uninterrupted run's byte for byte
// (summary.json: every figure but the wall-clock ones). Covered: contacts,
// a gate removed, energy series, trajectories, snapshots, the stop rule,
// and bonds that break (their state is in the checkpoint). A checkpoint whose
// scene changed is refused, and a real SIGTERM to a running `talus` writes a
// checkpoint and leaves nothing that looks finished. A checkpoint written
// by another build of the engine (its fingerprint differs or is missing) is
// refused too.
#include "pipeline/build_identity.hpp"
#include "pipeline/checkpoint_file.hpp"
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace talus::pipeline::testing;
using Catch::Matchers::ContainsSubstring;

namespace {

nlohmann::json summary_without_clock(const std::filesystem::path& run_directory) {
  auto summary = json_of(run_directory / "summary.json");
  summary.erase("wall_time_s");
  summary.erase("particle_steps_per_s");
  return summary;
}

std::string h5dump_of(const std::filesystem::path& file, const std::string& dataset) {
  const std::string command = "h5dump -d '" + dataset + "' '" + file.string() + "' 2>&1 | tail -n +2";
  std::string output;
  if (FILE* pipe = popen(command.c_str(), "r")) {
    char buffer[4096];
    std::size_t count = 0;
    while ((count = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, count);
    pclose(pipe);
  }
  return output;
}

// Runs `arguments` with a simulated SIGTERM after `step` (0: none).
CommandResult run_interrupted_at(std::uint64_t step, const std::string& arguments) {
  if (step > 0) setenv("TALUS_TEST_INTERRUPT_AT_STEP", std::to_string(step).c_str(), 1);
  CommandResult result = run_talus(arguments);
  unsetenv("TALUS_TEST_INTERRUPT_AT_STEP");
  return result;
}

void check_resume_equals_uninterrupted(const std::string& scene, const std::string& options, std::uint64_t interrupt_step,
                                       const std::vector<std::string>& files) {
  ScratchDirectory scratch;
  const auto whole = scratch.path() / "whole", resumed = scratch.path() / "resumed";
  const auto uninterrupted = run_talus("run '" + scene + "' -o '" + whole.string() + "' " + options);
  INFO(uninterrupted.output);
  REQUIRE(uninterrupted.exit_code == 0);

  const auto interrupted = run_interrupted_at(interrupt_step, "run '" + scene + "' -o '" + resumed.string() + "' " + options);
  INFO(interrupted.output);
  REQUIRE(interrupted.exit_code == 128 + 15);
  CHECK_THAT(interrupted.output, ContainsSubstring("checkpoint written") && ContainsSubstring("--resume"));
  CHECK(std::filesystem::exists(resumed / "checkpoint.h5"));
  CHECK_FALSE(std::filesystem::exists(resumed / "summary.json"));  // nothing looks finished
  CHECK_FALSE(std::filesystem::exists(resumed / "energy.csv"));

  const auto continued = run_talus("run --resume '" + resumed.string() + "'");
  INFO(continued.output);
  REQUIRE(continued.exit_code == 0);
  CHECK_FALSE(std::filesystem::exists(resumed / "checkpoint.h5"));  // complete: nothing left to resume
  for (const auto& file : files) {
    INFO(file);
    REQUIRE(std::filesystem::exists(resumed / file));
    CHECK(text_of(resumed / file) == text_of(whole / file));
  }
  CHECK(summary_without_clock(resumed) == summary_without_clock(whole));
  CHECK(h5dump_of(resumed / "snapshots.h5", "/time_s") == h5dump_of(whole / "snapshots.h5", "/time_s"));
  CHECK(h5dump_of(resumed / "snapshots.h5", "/snapshot_000003/position") == h5dump_of(whole / "snapshots.h5", "/snapshot_000003/position"));
  CHECK(text_of(resumed / "snapshots.xdmf") == text_of(whole / "snapshots.xdmf"));
}

}  // namespace

TEST_CASE("a run interrupted by SIGTERM and resumed equals the uninterrupted run, byte for byte", "[fast][checkpoint][run]") {
  const std::string scene = std::string(TALUS_SOURCE_DIR) + "/configs/examples/box_gate.toml";
  // 72 balls behind a gate removed at t = 1 s; interrupted before the gate opens, with a periodic checkpoint written first.
  check_resume_equals_uninterrupted(scene, "--threads 1 --set output.trajectory_interval=0.05 --set output.checkpoint_interval=0.25",
                                    2000, {"energy.csv", "trajectories.csv", "final_balls.csv", "removed_balls.csv"});
}

TEST_CASE("a bonded run resumed from a checkpoint breaks the same bonds at the same times", "[fast][checkpoint][run][bonds]") {
  const std::string scene = std::string(TALUS_SOURCE_DIR) + "/configs/examples/bonded_block.toml";
  check_resume_equals_uninterrupted(scene, "--threads 1 --set output.snapshot_interval=0.1", 2000,
                                    {"energy.csv", "final_balls.csv", "bond_breaks.csv", "bonds_intact.csv"});
}

TEST_CASE("a checkpoint whose scene changed since is refused, naming the run directory", "[fast][checkpoint][run]") {
  ScratchDirectory scratch;
  const std::string original = text_of(std::string(TALUS_SOURCE_DIR) + "/configs/examples/box_gate.toml");
  const auto scene = scratch.write("box_gate.toml", original);
  const auto run_directory = scratch.path() / "run";
  const auto interrupted = run_interrupted_at(500, "run '" + scene.string() + "' -o '" + run_directory.string() + "' --threads 1");
  REQUIRE(interrupted.exit_code == 128 + 15);
  scratch.write("box_gate.toml", original + "\n[neighbour]\nskin = 0.2\n");  // another scene now
  const auto refused = run_talus("run --resume '" + run_directory.string() + "'");
  INFO(refused.output);
  CHECK(refused.exit_code == 2);
  CHECK_THAT(refused.output, ContainsSubstring("another config") && ContainsSubstring(run_directory.string()));
  const auto missing = run_talus("run --resume '" + (scratch.path() / "nowhere").string() + "'");
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.output, ContainsSubstring("checkpoint.h5 does not exist"));
}

TEST_CASE("a checkpoint written by another build of the engine, or by one that did not record it, is refused", "[fast][checkpoint][run]") {
  ScratchDirectory scratch;
  const std::string scene = std::string(TALUS_SOURCE_DIR) + "/configs/examples/box_gate.toml";
  const auto run_directory = scratch.path() / "run";
  const auto interrupted = run_interrupted_at(500, "run '" + scene + "' -o '" + run_directory.string() + "' --threads 1");
  REQUIRE(interrupted.exit_code == 128 + 15);
  const auto checkpoint = run_directory / "checkpoint.h5";
  talus::pipeline::CheckpointMetadata metadata;
  const talus::dem::StateArchive archive = talus::pipeline::read_checkpoint(checkpoint, metadata);
  CHECK(metadata.engine_fingerprint == talus::pipeline::engine_fingerprint());
  for (const std::string& other : {std::string(64, '0'), std::string()}) {
    metadata.engine_fingerprint = other;  // as another build (or an older one) would have written it
    talus::pipeline::write_checkpoint(checkpoint, archive, metadata);
    const auto refused = run_talus("run --resume '" + run_directory.string() + "'");
    INFO(refused.output);
    CHECK(refused.exit_code == 2);
    CHECK_THAT(refused.output, ContainsSubstring("another build of the engine") && ContainsSubstring(run_directory.string()) &&
                                   ContainsSubstring(talus::pipeline::engine_fingerprint_short()) &&
                                   ContainsSubstring(other.empty() ? "not recorded" : other.substr(0, 12)));
    CHECK_FALSE(std::filesystem::exists(run_directory / "summary.json"));
  }
  metadata.engine_fingerprint = talus::pipeline::engine_fingerprint();  // this build's again: it resumes
  talus::pipeline::write_checkpoint(checkpoint, archive, metadata);
  const auto resumed = run_talus("run --resume '" + run_directory.string() + "'");
  INFO(resumed.output);
  CHECK(resumed.exit_code == 0);
  CHECK(json_of(run_directory / "summary.json").at("engine_fingerprint") == std::string(talus::pipeline::engine_fingerprint()));
}

TEST_CASE("a real SIGTERM to a running talus writes a checkpoint and exits with 143", "[fast][checkpoint][run]") {
  ScratchDirectory scratch;
  const std::string scene = std::string(TALUS_SOURCE_DIR) + "/configs/examples/box_gate.toml";
  const auto run_directory = scratch.path() / "run";
  // Long enough (1000 s simulated) that the signal, 2 s after the start, always comes during the run.
  const std::string command = "timeout --preserve-status -s TERM 2 '" + std::string(TALUS_EXECUTABLE) + "' run '" + scene + "' -o '" +
                              run_directory.string() + "' --threads 1 --set time.duration=1000 --set stop.when_settled=false 2>&1";
  const int status = std::system(command.c_str());
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 143);
  CHECK(std::filesystem::exists(run_directory / "checkpoint.h5"));
  CHECK(std::filesystem::exists(run_directory / "energy.csv.partial"));
  CHECK_FALSE(std::filesystem::exists(run_directory / "summary.json"));
}

TEST_CASE("a run killed with SIGKILL resumes from its last periodic checkpoint to the uninterrupted result", "[fast][checkpoint][run]") {
  ScratchDirectory scratch;
  const std::string scene = std::string(TALUS_SOURCE_DIR) + "/configs/examples/box_gate.toml";
  const std::string options = " --threads 1 --set time.duration=20 --set stop.when_settled=false --set output.checkpoint_interval=0.5";
  const auto whole = scratch.path() / "whole", killed = scratch.path() / "killed";
  const auto uninterrupted = run_talus("run '" + scene + "' -o '" + whole.string() + "'" + options);
  INFO(uninterrupted.output);
  REQUIRE(uninterrupted.exit_code == 0);
  // Killed without warning once the first checkpoints exist: no handler runs, the .partial files go on past the checkpoint.
  std::string command = "'";  // built by appending: GCC 12's -Wrestrict misfires on "literal" + std::string temporaries here
  command.append(TALUS_EXECUTABLE).append("' run '").append(scene).append("' -o '").append(killed.string()).append("'");
  command.append(options).append(" > /dev/null 2>&1 & pid=$!; while [ ! -e '").append((killed / "checkpoint.h5").string());
  command.append("' ]; do sleep 0.05; done; sleep 0.3; kill -KILL $pid; wait $pid; exit 0");
  REQUIRE(std::system(command.c_str()) == 0);
  REQUIRE(std::filesystem::exists(killed / "checkpoint.h5"));
  REQUIRE_FALSE(std::filesystem::exists(killed / "summary.json"));  // it died before the end
  const auto continued = run_talus("run --resume '" + killed.string() + "'");
  INFO(continued.output);
  REQUIRE(continued.exit_code == 0);
  for (const char* file : {"energy.csv", "final_balls.csv", "removed_balls.csv", "snapshots.xdmf"}) {
    INFO(file);
    CHECK(text_of(killed / file) == text_of(whole / file));
  }
  CHECK(summary_without_clock(killed) == summary_without_clock(whole));
}
