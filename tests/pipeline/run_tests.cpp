// End-to-end tests of `talus run` on verification scenes: the run directory's
// files, their content against analytic values, and the refusal of a time
// step over the stable limit.
#include "pipeline/config.hpp"
#include "pipeline/run.hpp"
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

using namespace talus::pipeline;
using talus::pipeline::testing::ScratchDirectory;
using talus::pipeline::testing::json_of;
using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinRel;
using talus::pipeline::testing::csv_rows;

namespace {

// One ball in free fall from 100 m, trajectories every 0.1 s.
std::string free_fall_scene(const std::filesystem::path& run_directory) {
  return R"(
[scene]
name = "free_fall"
[time]
duration = 1.0
dt = 0.001
[output]
directory = ")" + run_directory.string() + R"("
trajectory_interval = 0.1
energy_interval = 0.1
[[material]]
name = "rock"
density = 2650.0
[contact.ball_ball]
normal_stiffness = 1e8
shear_stiffness = 1e8
[contact.ball_wall]
normal_stiffness = 1e8
shear_stiffness = 1e8
[effects.gravity]
acceleration = [0.0, 0.0, -9.81]
[[ball]]
position = [0.0, 0.0, 100.0]
velocity = [2.0, 0.0, 0.0]
radius = 0.5
)";
}

}  // namespace

TEST_CASE("a run writes every output file, none left partial, trajectories on the parabola to 1e-9", "[fast][run]") {
  ScratchDirectory scratch;
  const auto run_directory = scratch.path() / "run";
  const auto scene_file = scratch.write("scene.toml", free_fall_scene(run_directory));
  const SceneConfig config = load_scene_config(scene_file);
  run_scene(config, RunOptions{scene_file.string(), run_directory.string(), 1, {}});

  for (const char* name : {"resolved_config.toml", "run.log", "energy.csv", "trajectories.csv", "removed_balls.csv", "summary.json"})
    CHECK(std::filesystem::exists(run_directory / name));
  for (const auto& entry : std::filesystem::directory_iterator(run_directory))
    CHECK_THAT(entry.path().filename().string(), !ContainsSubstring(".partial"));

  const auto rows = csv_rows(run_directory / "trajectories.csv");
  REQUIRE(rows.size() == 12);  // header + t = 0, 0.1, ..., 1.0
  REQUIRE(rows[0][0] == "time_s");
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const double t = std::stod(rows[r][0]);
    CHECK_THAT(std::stod(rows[r][2]), WithinRel(2.0 * t, 1e-9) || Catch::Matchers::WithinAbs(0.0, 1e-12));
    CHECK_THAT(std::stod(rows[r][4]), WithinRel(100.0 - 0.5 * 9.81 * t * t, 1e-9));
    CHECK_THAT(std::stod(rows[r][7]), WithinRel(-9.81 * t, 1e-9) || Catch::Matchers::WithinAbs(0.0, 1e-12));
    CHECK(rows[r][12] == "0");  // no contacts
  }

  // Free flight: no damping acts, the energy total is constant (paper 2.1).
  const auto energy = csv_rows(run_directory / "energy.csv");
  REQUIRE(energy.size() == 12);
  const double first_total = std::stod(energy[1].back());
  for (std::size_t r = 1; r < energy.size(); ++r) CHECK_THAT(std::stod(energy[r].back()), WithinRel(first_total, 1e-9));

  const auto summary = json_of(run_directory / "summary.json");
  CHECK(summary["ball_count"] == 1);
  CHECK(summary["steps"] == 1000);
  CHECK_THAT(summary["simulated_time_s"].get<double>(), WithinRel(1.0, 1e-9));
  CHECK_THAT(summary["max_ball_speed_m_s"].get<double>(), WithinRel(std::hypot(2.0, 9.81), 1e-3));
}

TEST_CASE("an explicit time step over the stable limit is refused naming the limit", "[fast][run]") {
  ScratchDirectory scratch;
  const auto run_directory = scratch.path() / "run";
  std::string text = free_fall_scene(run_directory);
  text.replace(text.find("dt = 0.001"), 10, "dt = 0.1");
  const auto scene_file = scratch.write("scene.toml", text);
  const SceneConfig config = load_scene_config(scene_file);
  try {
    run_scene(config, RunOptions{scene_file.string(), run_directory.string(), 1, {}});
    FAIL("the run started");
  } catch (const talus::InputError& error) {
    CHECK_THAT(error.what(), ContainsSubstring("time.dt") && ContainsSubstring("stable limit"));
  }
  CHECK_FALSE(std::filesystem::exists(run_directory / "summary.json"));
}

TEST_CASE("a ball leaving the domain is removed and listed in removed_balls.csv", "[fast][run]") {
  ScratchDirectory scratch;
  const auto run_directory = scratch.path() / "run";
  std::string text = free_fall_scene(run_directory);
  text += "[domain]\nmin = [-10.0, -10.0, 96.0]\nmax = [10.0, 10.0, 110.0]\n";
  const auto scene_file = scratch.write("scene.toml", text);
  run_scene(load_scene_config(scene_file), RunOptions{scene_file.string(), run_directory.string(), 1, {}});
  const auto removed = csv_rows(run_directory / "removed_balls.csv");
  REQUIRE(removed.size() == 2);
  CHECK(removed[1][1] == "0");
  CHECK(removed[1].back() == "left the domain");
  // It fell 4 m: t = sqrt(2 * 4 / 9.81) = 0.903 s, removed at the first step below z = 96 m.
  CHECK_THAT(std::stod(removed[1][0]), WithinRel(std::sqrt(8.0 / 9.81), 2e-3));
  const auto summary = json_of(run_directory / "summary.json");
  CHECK(summary["balls_removed"] == 1);
  CHECK(summary["balls_remaining"] == 0);
}
