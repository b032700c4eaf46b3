// The built `talus` executable: exit codes (0 success, 2 bad input, CLI11
// parse errors included), messages with position and suggestion, --version
// (with the engine fingerprint of the stage cache's keys),
// --help, `talus run` writing resolved_config.toml, and `talus report`.
#include "test_support.hpp"

#include "pipeline/release_cache.hpp"

#include <catch2/catch_test_macros.hpp>

#include <fstream>
#include <sstream>

using talus::pipeline::testing::minimal_scene;
using talus::pipeline::testing::run_talus;
using talus::pipeline::testing::ScratchDirectory;
using talus::pipeline::testing::text_of;

namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("talus --version prints the version and the engine fingerprint", "[fast]") {
  const std::string fingerprint(talus::pipeline::engine_fingerprint());
  CHECK(fingerprint.size() == 64);
  CHECK(fingerprint.find_first_not_of("0123456789abcdef") == std::string::npos);
  const auto result = run_talus("--version");
  CHECK(result.exit_code == 0);
  CHECK(result.output == "talus " TALUS_VERSION " (engine " + fingerprint.substr(0, 12) + ")\n");
}

TEST_CASE("every subcommand has --help", "[fast]") {
  for (const std::string command : {"run", "validate", "report", "bench"}) {
    const auto result = run_talus(command + " --help");
    INFO(command << ": " << result.output);
    CHECK(result.exit_code == 0);
    CHECK(contains(result.output, "Usage:"));
  }
  CHECK(contains(run_talus("run --help").output, "--set"));
  CHECK(contains(run_talus("validate --help").output, "--print-schema-markdown"));
}

TEST_CASE("talus validate accepts a valid scene with 0 and a summary", "[fast]") {
  ScratchDirectory scratch;
  const auto file = scratch.write("scene.toml", minimal_scene());
  const auto result = run_talus("validate '" + file.string() + "' --set time.duration=4");
  INFO(result.output);
  CHECK(result.exit_code == 0);
  CHECK(result.output.starts_with("OK: minimal\n2 balls, 1 wall"));
  CHECK(contains(result.output, "duration 4 s"));
}

TEST_CASE("a misspelt key exits with 2, naming line, column and the suggestion", "[fast]") {
  ScratchDirectory scratch;
  std::string text = minimal_scene();
  text.replace(text.find("friction = 0.4"), 8, "fricton");
  const auto file = scratch.write("scene.toml", text);
  const auto result = run_talus("validate '" + file.string() + "'");
  INFO(result.output);
  CHECK(result.exit_code == 2);
  CHECK(contains(result.output, file.string() + ":22:1: error: unknown key 'fricton' in [contact.ball_wall] (did you "
                                                "mean 'friction'?)"));
  CHECK(contains(result.output, "talus: 1 error in "));
}

TEST_CASE("an invalid override exits with 2 and names the override", "[fast]") {
  ScratchDirectory scratch;
  const auto file = scratch.write("scene.toml", minimal_scene());
  const auto result = run_talus("validate '" + file.string() + "' --set contact.ball_wall.friction=-1");
  CHECK(result.exit_code == 2);
  CHECK(contains(result.output, "--set contact.ball_wall.friction=-1: error: contact.ball_wall.friction = -1 must be >= 0"));
}

TEST_CASE("bad arguments exit with 2", "[fast]") {
  CHECK(run_talus("").exit_code == 2);
  CHECK(run_talus("frobnicate").exit_code == 2);
  CHECK(run_talus("validate --no-such-option x.toml").exit_code == 2);
  CHECK(run_talus("run").exit_code == 2);
  const auto threads = run_talus("run scene.toml --threads -3");
  CHECK(threads.exit_code == 2);
  CHECK(contains(threads.output, "expected a non-negative integer, got '-3'"));
  const auto missing = run_talus("validate /nonexistent/scene.toml");
  CHECK(missing.exit_code == 2);
  CHECK(contains(missing.output, "talus: error: config file '/nonexistent/scene.toml' does not exist"));
  CHECK(run_talus("validate").exit_code == 2);
  CHECK(run_talus("report /tmp").exit_code == 2);  // -o is required
}

TEST_CASE("talus run validates first and writes resolved_config.toml", "[fast]") {
  ScratchDirectory scratch;
  const auto file = scratch.write("scene.toml", minimal_scene());
  const auto bad = run_talus("run '" + file.string() + "' --set time.duration=0 -o '" + (scratch.path() / "bad").string() + "'");
  CHECK(bad.exit_code == 2);
  CHECK_FALSE(std::filesystem::exists(scratch.path() / "bad"));

  const auto run_directory = scratch.path() / "runs" / "one";
  const auto result =
      run_talus("run '" + file.string() + "' -o '" + run_directory.string() + "' --threads 1 --set time.duration=0.05");
  INFO(result.output);
  CHECK(result.exit_code != 2);  // 0 once the engine runs the scene; the exit code of run_scene is not ours to test
  const std::string resolved = text_of(run_directory / "resolved_config.toml");
  CHECK(contains(resolved, "directory = \"" + run_directory.string() + "\""));
  CHECK(contains(resolved, "safety_factor = 0.2"));
}

TEST_CASE("talus report puts summaries side by side", "[fast]") {
  ScratchDirectory scratch;
  scratch.write("a/summary.json", R"({"scene": "drop", "balls": 1, "energy": {"kinetic": 1.5, "lost": 0.25}})");
  scratch.write("b/summary.json", R"({"scene": "drop", "balls": 2, "note": "<b>bold</b>"})");
  const auto output = scratch.path() / "out" / "report.html";
  const auto result = run_talus("report '" + (scratch.path() / "a").string() + "' '" + (scratch.path() / "b").string() +
                                "' -o '" + output.string() + "'");
  INFO(result.output);
  REQUIRE(result.exit_code == 0);
  const std::string html = text_of(output);
  CHECK(html.starts_with("<!DOCTYPE html>"));
  CHECK(contains(html, "<tr><th>scene</th><td>drop</td><td>drop</td></tr>"));
  CHECK(contains(html, "<tr class=\"differs\"><th>balls</th><td>1</td><td>2</td></tr>"));
  CHECK(contains(html, "<th>energy.kinetic</th><td>1.5</td><td>\u2014</td>"));  // an em dash: b has no such key
  CHECK(contains(html, "&lt;b&gt;bold&lt;/b&gt;"));
  CHECK_FALSE(contains(html, "<script"));
}

TEST_CASE("talus report on a folder without summary.json exits with 2", "[fast]") {
  ScratchDirectory scratch;
  const auto result = run_talus("report '" + scratch.path().string() + "' -o '" + (scratch.path() / "r.html").string() + "'");
  CHECK(result.exit_code == 2);
  CHECK(contains(result.output, "has no summary.json"));
  scratch.write("broken/summary.json", "{not json");
  const auto broken = run_talus("report '" + (scratch.path() / "broken").string() + "' -o '" +
                                (scratch.path() / "r.html").string() + "'");
  CHECK(broken.exit_code == 2);
  CHECK(contains(broken.output, "invalid JSON"));
}

TEST_CASE("talus bench with an unknown benchmark exits with 2", "[fast]") {
  const auto result = run_talus("bench no_such_benchmark");
  CHECK(result.exit_code == 2);
  CHECK(contains(result.output, "no_such_benchmark"));
}

TEST_CASE("talus bench --law runs a benchmark with the Hertz-Mindlin laws; an unknown law exits with 2", "[fast]") {
  const auto hertz = run_talus("bench slope --law hertz --scale 0.05 --steps 20");
  INFO(hertz.output);
  CHECK(hertz.exit_code == 0);
  CHECK(contains(hertz.output, "contact law: hertz+mindlin+viscous_damping"));
  CHECK(contains(hertz.output, "particle-steps/s: "));
  const auto linear = run_talus("bench slope --scale 0.05 --steps 20");
  CHECK(contains(linear.output, "contact law: linear+coulomb_spring+viscous_damping"));
  const auto unknown = run_talus("bench slope --law hooke");
  INFO(unknown.output);
  CHECK(unknown.exit_code == 2);
  CHECK(contains(unknown.output, "hooke"));
  CHECK(contains(unknown.output, "hertz"));
}

TEST_CASE("talus bench --skin sets the benchmark's neighbour skin and its LIGGGHTS deck's; a skin out of range exits with 2", "[fast]") {
  const auto own = run_talus("bench slope --scale 0.05 --steps 20");
  CHECK(contains(own.output, "skin: 0.1 m"));
  const auto wider = run_talus("bench slope --scale 0.05 --steps 20 --skin 0.25");
  INFO(wider.output);
  CHECK(wider.exit_code == 0);
  CHECK(contains(wider.output, "skin: 0.25 m"));
  ScratchDirectory scratch;
  const auto deck = run_talus("bench slope --scale 0.05 --skin 0.3 --liggghts-deck '" + (scratch.path() / "deck").string() + "'");
  INFO(deck.output);
  REQUIRE(deck.exit_code == 0);
  std::ifstream input(scratch.path() / "deck" / "in.talus");
  std::string line;
  double deck_skin = 0.0;  // m, from "neighbor SKIN bin" (written to 17 digits: the same double)
  while (std::getline(input, line))
    if (line.rfind("neighbor ", 0) == 0) deck_skin = std::stod(line.substr(9));
  CHECK(deck_skin == 0.3);
  for (const char* bad : {"0", "-0.1", "wide"}) {
    const auto refused = run_talus(std::string("bench slope --skin ") + bad);
    INFO(refused.output);
    CHECK(refused.exit_code == 2);
    CHECK(contains(refused.output, "--skin"));
  }
}

TEST_CASE("talus validate reads a [terrain] scene's rasters, and a corrupt DTM exits with 2", "[fast]") {
  ScratchDirectory scratch;
  const std::filesystem::path olinda = std::filesystem::path(TALUS_TEST_DATA_DIR) / "olinda_dem_utm25s.tif";
  std::filesystem::copy_file(olinda, scratch.path() / "dtm.tif");
  const auto file = scratch.write("scene.toml", minimal_scene() + "\n[terrain]\ndtm = \"dtm.tif\"\n\n[water]\nlevel = 0.0\n");
  const auto result = run_talus("validate '" + file.string() + "'");
  INFO(result.output);
  CHECK(result.exit_code == 0);
  // 111 x 111 cells of 90 m; 2055 of them at or below 0 m (the sea).
  CHECK(contains(result.output, "terrain: 111 x 111 cells of 89.99 m x 89.99 m in UTM Zone 25, Southern Hemisphere"));
  CHECK(contains(result.output, "water at 0 m on 2055 cells"));

  std::filesystem::permissions(scratch.path() / "dtm.tif", std::filesystem::perms::owner_write,
                               std::filesystem::perm_options::add);
  std::filesystem::resize_file(scratch.path() / "dtm.tif", 25000);  // of 49922 bytes: cut in the cells
  const auto broken = run_talus("validate '" + file.string() + "'");
  INFO(broken.output);
  CHECK(broken.exit_code == 2);
  CHECK(contains(broken.output, (scratch.path() / "dtm.tif").string()));
  CHECK(contains(broken.output, "truncated"));
}
