// The run directory of `talus run` beyond the energy series: the HDF5
// snapshots and their XDMF index (free-fall positions to 1e-9, a varying
// ball count, times equal in both files, h5dump reads them), final_balls.csv,
// the stop criterion (a ball resting on a floor stops the run after
// stop.rest_time; balls leaving the domain stop it when none is left) and the
// progress report (live line on a terminal, interval lines otherwise).
#include "pipeline/config.hpp"
#include "pipeline/run.hpp"
#include "pipeline/run_progress.hpp"
#include "run_directory_checks.hpp"
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

using namespace talus::pipeline;
using namespace talus::pipeline::testing;
using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// Contact parameters and a 0.5 m rock ball (1387 kg) in a scene of `duration` s, dt = 1 ms.
std::string scene_head(const std::filesystem::path& run_directory, double duration, const std::string& output_extra) {
  return R"(
[scene]
name = "outputs"
[time]
duration = )" + std::to_string(duration) + R"(
dt = 0.001
[output]
directory = ")" + run_directory.string() + R"("
energy_interval = 0.1
)" + output_extra + R"(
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
)";
}

}  // namespace

TEST_CASE("snapshots and trajectories list balls in id order when the engine sorts them in memory", "[fast][run][snapshots]") {
  // Six balls falling freely, added against the Morton order (ball 0 at the far corner), re-sorted
  // at every neighbour rebuild: every snapshot and every trajectory block lists ids 0..5, each with its
  // own free-fall position (exact to 1e-9 under velocity Verlet).
  ScratchDirectory scratch;
  const auto run_directory = scratch.path() / "run";
  std::string text = scene_head(run_directory, 1.0, "snapshot_interval = 0.25\ntrajectory_interval = 0.25");
  text += "[neighbour]\nskin = 0.1\nsort_interval = 1\n";
  for (int id = 0; id < 6; ++id)
    text += "[[ball]]\nposition = [" + std::to_string(10.0 - 2.0 * id) + ", " + std::to_string(10.0 - 2.0 * id) + ", 100.0]\nradius = 0.5\n";
  const auto scene_file = scratch.write("scene.toml", text);
  run_scene(load_scene_config(scene_file), RunOptions{scene_file.string(), run_directory.string(), 1, {}});
  const auto h5 = run_directory / "snapshots.h5";
  const std::vector<double> times = h5_doubles(h5, "/time_s");
  REQUIRE(times.size() == 5);
  const std::vector<double> ids{0, 1, 2, 3, 4, 5};
  for (std::size_t s = 0; s < times.size(); ++s) {
    const std::string group = "/snapshot_00000" + std::to_string(s);
    CHECK(h5_doubles(h5, group + "/id") == ids);
    const auto positions = h5_doubles(h5, group + "/position");
    REQUIRE(positions.size() == 18);
    for (std::size_t id = 0; id < 6; ++id) {
      CHECK(positions[3 * id] == 10.0 - 2.0 * static_cast<double>(id));
      CHECK_THAT(positions[3 * id + 2], WithinRel(100.0 - 0.5 * 9.81 * times[s] * times[s], 1e-9));
    }
  }
  const auto trajectories = read_consistent_csv(run_directory / "trajectories.csv");
  REQUIRE(trajectories.size() == 1 + 5 * 6);  // header, 6 balls at 0, 0.25, ..., 1 s
  for (std::size_t row = 1; row < trajectories.size(); ++row) CHECK(trajectories[row][1] == std::to_string((row - 1) % 6));
}

TEST_CASE("snapshots.h5 holds one group per output time, snapshots.xdmf names its datasets", "[fast][run][snapshots]") {
  ScratchDirectory scratch;
  const auto run_directory = scratch.path() / "run";
  // Ball 0 falls freely from 100 m; ball 1 flies east at 20 m/s and leaves the domain (x > 10 m) at t = 0.5 s.
  std::string text = scene_head(run_directory, 1.0, "snapshot_interval = 0.25");
  text += "[domain]\nmin = [-10.0, -10.0, 0.0]\nmax = [10.0, 10.0, 200.0]\n";
  text += "[[ball]]\nposition = [0.0, 0.0, 100.0]\nradius = 0.5\n[[ball]]\nposition = [0.0, 5.0, 100.0]\nvelocity = [20.0, 0.0, 0.0]\nradius = 0.5\n";
  const auto scene_file = scratch.write("scene.toml", text);
  run_scene(load_scene_config(scene_file), RunOptions{scene_file.string(), run_directory.string(), 1, {}});

  const auto h5 = run_directory / "snapshots.h5", xdmf = run_directory / "snapshots.xdmf";
  REQUIRE(std::filesystem::exists(h5));
  CHECK_FALSE(std::filesystem::exists(run_directory / "snapshots.h5.partial"));
  CHECK(h5dump_exit_code(h5) == 0);
  const auto problems = xdmf_problems(xdmf);
  for (const auto& problem : problems) INFO(problem);
  CHECK(problems.empty());
  const std::vector<double> times = h5_doubles(h5, "/time_s");
  REQUIRE(times.size() == 5);  // 0, 0.25, 0.5, 0.75, 1
  const auto shown = xdmf_times(xdmf);
  REQUIRE(shown.size() == times.size());
  std::size_t previous_count = 3;
  for (std::size_t s = 0; s < times.size(); ++s) {
    CHECK_THAT(times[s], WithinAbs(0.25 * static_cast<double>(s), 1e-9));
    CHECK(shown[s] == times[s]);  // 17 significant digits: the same double
    std::vector<unsigned long long> dims;
    const auto positions = h5_doubles(h5, "/snapshot_00000" + std::to_string(s) + "/position", &dims);
    REQUIRE(dims.size() == 2);
    CHECK(dims[1] == 3);
    CHECK(dims[0] <= previous_count);  // balls only leave
    previous_count = dims[0];
    // Ball 0 is first (ids in order): free fall, exact under velocity Verlet.
    CHECK_THAT(positions[2], WithinRel(100.0 - 0.5 * 9.81 * times[s] * times[s], 1e-9));
  }
  CHECK(h5_doubles(h5, "/snapshot_000000/position").size() == 6);
  CHECK(h5_doubles(h5, "/snapshot_000004/position").size() == 3);
  CHECK(h5_doubles(h5, "/snapshot_000004/radius") == std::vector<double>{0.5});

  const auto final_balls = read_consistent_csv(run_directory / "final_balls.csv");
  REQUIRE(final_balls.size() == 3);
  CHECK(final_balls[0] == std::vector<std::string>{"id", "x_m", "y_m", "z_m", "radius_m", "mass_kg", "state"});
  CHECK(final_balls[1][6] == "moving");
  CHECK(final_balls[2][6] == "removed");
  CHECK_THAT(std::stod(final_balls[2][1]), WithinAbs(10.0, 0.05));  // removed within two steps of crossing x = 10 m
  const auto summary = json_of(run_directory / "summary.json");
  CHECK(summary["stop_reason"] == "duration");
  CHECK(summary["snapshot_count"] == 5);
  CHECK(summary["runout_duration_95_s"].is_null());  // ball 0 never stops
}

TEST_CASE("a run stops once every ball has rested for stop.rest_time", "[fast][run][stop]") {
  ScratchDirectory scratch;
  const auto run_directory = scratch.path() / "run";
  // A ball placed on a floor sinks by m g / k = 1.4e-4 m, swinging at most g / omega = 0.037 m/s < 0.05 m/s: at rest from t = 0.
  std::string text = scene_head(run_directory, 10.0, "") + "[stop]\nrest_time = 0.3\n";
  text += "[[wall]]\ntype = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n";
  text += "[[ball]]\nposition = [0.0, 0.0, 0.5]\nradius = 0.5\n";
  const auto scene_file = scratch.write("scene.toml", text);
  run_scene(load_scene_config(scene_file), RunOptions{scene_file.string(), run_directory.string(), 1, {}});
  const auto summary = json_of(run_directory / "summary.json");
  CHECK(summary["stop_reason"] == "all_at_rest");
  CHECK_THAT(summary["simulated_time_s"].get<double>(), WithinAbs(0.3, 0.001 + 1e-9));
  CHECK(summary["runout_duration_95_s"] == 0.0);
  CHECK(summary["runout_duration_100_s"] == 0.0);
  CHECK(summary["max_ball_speed_m_s"].get<double>() < 0.05);
  CHECK(summary["balls_at_rest"] == 1);
  CHECK(summary["deposit_area_m2"] == 1.0);  // one cell of the largest diameter, 1 m
  CHECK(summary["travel_angle_mass_centre_deg"].is_null());  // it did not travel
  CHECK_THAT(text_of(run_directory / "run.log"), ContainsSubstring("(all_at_rest)"));
  CHECK(read_consistent_csv(run_directory / "final_balls.csv")[1][6] == "rest");

  // With when_settled = false the same scene runs to its duration.
  run_scene(load_scene_config(scene_file, {"stop.when_settled=false", "time.duration=0.5"}),
            RunOptions{scene_file.string(), run_directory.string(), 1, {}});
  const auto full = json_of(run_directory / "summary.json");
  CHECK(full["stop_reason"] == "duration");
  CHECK_THAT(full["simulated_time_s"].get<double>(), WithinAbs(0.5, 1e-9));
}

TEST_CASE("a run stops when every ball has left the domain", "[fast][run][stop]") {
  ScratchDirectory scratch;
  const auto run_directory = scratch.path() / "run";
  std::string text = scene_head(run_directory, 10.0, "");
  text += "[domain]\nmin = [-10.0, -10.0, 96.0]\nmax = [10.0, 10.0, 110.0]\n[[ball]]\nposition = [0.0, 0.0, 100.0]\nradius = 0.5\n";
  const auto scene_file = scratch.write("scene.toml", text);
  run_scene(load_scene_config(scene_file), RunOptions{scene_file.string(), run_directory.string(), 1, {}});
  const auto summary = json_of(run_directory / "summary.json");
  CHECK(summary["stop_reason"] == "all_removed");
  // Below z = 96 m after falling 4 m: t = sqrt(8 / g) = 0.903 s, removed within two steps.
  CHECK_THAT(summary["simulated_time_s"].get<double>(), WithinAbs(std::sqrt(8.0 / 9.81), 0.0025));
  CHECK_THAT(summary["runout_duration_100_s"].get<double>(), WithinAbs(std::sqrt(8.0 / 9.81), 0.0025));
  CHECK(read_consistent_csv(run_directory / "final_balls.csv")[1][6] == "removed");
}

TEST_CASE("progress: a live line on a terminal, a log line every 10 % otherwise", "[fast][run][progress]") {
  CHECK(ProgressReporter::text(12.5, 50.0, 4210.4, 30.6) == "t = 12.5 s of 50 s (25.0 %), 4210 steps/s, ETA 31 s");
  std::FILE* terminal = std::tmpfile();
  REQUIRE(terminal != nullptr);
  ProgressReporter live(10.0, true, nullptr, terminal);
  std::this_thread::sleep_for(std::chrono::milliseconds(550));
  live.update(1.0, 100);  // 10 %: a log line is due (no logger here) and the live line is drawn
  live.finish();
  std::rewind(terminal);
  char buffer[256] = {};
  const std::size_t length = std::fread(buffer, 1, sizeof buffer - 1, terminal);
  std::fclose(terminal);
  const std::string drawn(buffer, length);
  CHECK(drawn.starts_with("\rt = 1 s of 10 s (10.0 %)"));
  CHECK_THAT(drawn, ContainsSubstring("steps/s, ETA"));
  CHECK(drawn.ends_with("\n"));

  ProgressReporter quiet(10.0, false, nullptr);
  for (int step = 1; step <= 1000; ++step) quiet.update(0.01 * step, static_cast<std::uint64_t>(step));
  CHECK(quiet.log_lines() == 10);  // at 10 %, 20 %, ..., 100 %
}

TEST_CASE("off a terminal, talus run logs progress lines and no live line", "[fast][run][progress]") {
  ScratchDirectory scratch;
  const auto run_directory = scratch.path() / "run";
  std::string text = scene_head(run_directory, 1.0, "") + "[[ball]]\nposition = [0.0, 0.0, 100.0]\nradius = 0.5\n";
  const auto scene_file = scratch.write("scene.toml", text);
  const auto result = run_talus("run '" + scene_file.string() + "' --threads 1");
  INFO(result.output);
  CHECK(result.exit_code == 0);
  CHECK(result.output.find('\r') == std::string::npos);
  CHECK_THAT(result.output, ContainsSubstring("t = 0.5 s of 1 s (50.0 %)"));
  CHECK_THAT(text_of(run_directory / "run.log"), ContainsSubstring("t = 1 s of 1 s (100.0 %)"));
}
