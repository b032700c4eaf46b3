// End to end on a small terrain-driven scene: ESRI ASCII grids (terrain and
// detachment, with a .prj CRS) -> ingest -> TIN wall -> packed, settled
// release -> run-out. The released mass must slide downslope; the stage
// cache reuses the mesh and the packing when only run-out parameters change;
// every file of the run directory opens with its own tool.
#include "support/slope_rasters.hpp"
#include "mesh/mesh_io.hpp"
#include "pipeline/config.hpp"
#include "pipeline/run.hpp"
#include "run_directory_checks.hpp"
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

using namespace talus::pipeline;
using talus::pipeline::testing::json_of;
using talus::pipeline::testing::ScratchDirectory;
using talus::pipeline::testing::text_of;

namespace {

using talus::test::utm_33_north_prj;
constexpr int rows = talus::test::slope_rows;
constexpr double cell = talus::test::slope_cell, west = talus::test::slope_west;  // m

// The terrain and detachment grids with their CRS files, in the scratch folder.
void write_slope_rasters(const ScratchDirectory& scratch) {
  scratch.write("terrain.asc", talus::test::slope_grid(false));
  scratch.write("terrain.prj", utm_33_north_prj);
  scratch.write("detachment.asc", talus::test::slope_grid(true));
  scratch.write("detachment.prj", utm_33_north_prj);
}

std::string scene_text(const std::filesystem::path& run_directory) {
  return R"(
[scene]
name = "small_slope"
[time]
duration = 3.0
[output]
directory = ")" + run_directory.string() + R"("
trajectory_interval = 3.0
)" + talus::test::slope_scene_sections(0.3, 0.5);
}

std::vector<std::vector<double>> trajectory_rows(const std::filesystem::path& file) {
  std::ifstream stream(file);
  std::string line;
  std::getline(stream, line);  // header
  std::vector<std::vector<double>> rows_read;
  while (std::getline(stream, line)) {
    std::vector<double> cells;
    std::stringstream cells_stream(line);
    for (std::string value; std::getline(cells_stream, value, ',');) cells.push_back(std::stod(value));
    rows_read.push_back(cells);
  }
  return rows_read;
}

// The settling's time step in the packing's log line ("..., N steps of DT s, ..."), s.
double packing_time_step(const std::string& log_text) {
  std::smatch found;
  REQUIRE(std::regex_search(log_text, found, std::regex(" steps of ([0-9.eE+-]+) s,")));
  return std::stod(found[1].str());
}

}  // namespace

TEST_CASE("a terrain scene is ingested, meshed, packed and its released mass slides downslope", "[fast][run][terrain]") {
  ScratchDirectory scratch;
  write_slope_rasters(scratch);
  const auto run_directory = scratch.path() / "run";
  const auto scene_file = scratch.write("scene.toml", scene_text(run_directory));
  run_scene(load_scene_config(scene_file), RunOptions{scene_file.string(), run_directory.string(), 1, {}});

  const auto summary = json_of(run_directory / "summary.json");
  CHECK(summary["ball_count"] == 12);
  CHECK(std::filesystem::exists(run_directory / "sliding_surface.ply"));
  const auto rows_read = trajectory_rows(run_directory / "trajectories.csv");
  REQUIRE(rows_read.size() == 2 * 12);  // t = 0 and t = 3 s
  double start = 0.0, end = 0.0;
  for (int b = 0; b < 12; ++b) {
    start += rows_read[static_cast<std::size_t>(b)][2] / 12.0;
    end += rows_read[static_cast<std::size_t>(12 + b)][2] / 12.0;
    for (const double value : rows_read[static_cast<std::size_t>(12 + b)]) CHECK(std::isfinite(value));
  }
  // Released on a 50 % sliding plane (26.6°, steeper than the 0.3 wall friction's 16.7°): it moves east.
  CHECK(start > west + 20.0);
  CHECK(start < west + 60.0);
  CHECK(end > start + 1.0);
}

TEST_CASE("the packed release is cached: reused when only run-out parameters change, re-packed otherwise", "[fast][run][terrain]") {
  ScratchDirectory scratch;
  write_slope_rasters(scratch);
  const auto scene_file = scratch.write("scene.toml", scene_text(scratch.path() / "first"));
  auto run = [&](const std::string& name, const std::vector<std::string>& overrides) {
    auto all = overrides;
    all.push_back("output.directory=\"" + (scratch.path() / name).string() + "\"");
    run_scene(load_scene_config(scene_file, all), RunOptions{scene_file.string(), (scratch.path() / name).string(), 1, {}});
    return text_of(scratch.path() / name / "run.log");
  };
  using Catch::Matchers::ContainsSubstring;
  const std::string first_log = run("first", {});
  CHECK_THAT(first_log, !ContainsSubstring("reused the packed release"));
  CHECK_THAT(run("friction", {"contact.ball_wall.friction=0.25", "time.duration=1.0"}), ContainsSubstring("reused the packed release"));
  CHECK_THAT(run("radius", {"release.r_max=1.9"}), !ContainsSubstring("reused the packed release"));
  // The packing's time step is its own key: re-packed, with half the default 0.2's step (the log's
  // three digits: within 1 %).
  const std::string finer_log = run("settling_step", {"release.settling_safety_factor=0.1"});
  CHECK_THAT(finer_log, !ContainsSubstring("reused the packed release"));
  CHECK_THAT(packing_time_step(finer_log), Catch::Matchers::WithinRel(0.5 * packing_time_step(first_log), 0.01));
  // The reused balls are the packed ones: identical start positions.
  const auto first = trajectory_rows(scratch.path() / "first" / "trajectories.csv");
  const auto again = trajectory_rows(scratch.path() / "friction" / "trajectories.csv");
  for (std::size_t b = 0; b < 12; ++b)
    for (std::size_t c = 2; c < 5; ++c) CHECK(first[b][c] == again[b][c]);
}

TEST_CASE("terrain.area_of_interest clips the inputs", "[fast][run][terrain]") {
  ScratchDirectory scratch;
  write_slope_rasters(scratch);
  const auto run_directory = scratch.path() / "run";
  std::string text = scene_text(run_directory);
  text += "[terrain.area_of_interest]\nmin_x = 500000.0\nmin_y = 6000000.0\nmax_x = 500150.0\nmax_y = 6000120.0\n";
  const auto scene_file = scratch.write("scene.toml", text);
  run_scene(load_scene_config(scene_file), RunOptions{scene_file.string(), run_directory.string(), 1, {}});
  const std::string log_text = text_of(run_directory / "run.log");
  CHECK_THAT(log_text, Catch::Matchers::ContainsSubstring("30 x 24 cells"));
}

TEST_CASE("the sliding surface keeps full resolution along the shoreline", "[fast][run][terrain]") {
  ScratchDirectory scratch;
  write_slope_rasters(scratch);
  const auto run_directory = scratch.path() / "run";
  // The slope z = 0.3 (240 m - x) crosses 10 m between the centres of columns 40 (dry) and 41 (wet).
  const auto scene_file = scratch.write("scene.toml", scene_text(run_directory) + "[water]\nlevel = 10.0\n");
  run_scene(load_scene_config(scene_file, {"time.duration=0.1"}), RunOptions{scene_file.string(), run_directory.string(), 1, {}});
  const auto surface = talus::mesh::read_triangle_mesh((run_directory / "sliding_surface.ply").string());
  for (const int column : {40, 41}) {
    const double x = west + (column + 0.5) * cell;
    const auto on_column = std::count_if(surface.vertices.begin(), surface.vertices.end(),
                                         [&](const auto& v) { return std::abs(v.x() - x) < 1e-6; });
    CHECK(on_column == rows);  // every cell centre of the column is a vertex
  }
  const double x39 = west + 39.5 * cell;  // inland of the shoreline the plane needs no vertices
  CHECK(std::count_if(surface.vertices.begin(), surface.vertices.end(), [&](const auto& v) { return std::abs(v.x() - x39) < 1e-6; }) < rows);
}

TEST_CASE("a terrain scene without a detachment is refused naming the key", "[fast][run][terrain]") {
  ScratchDirectory scratch;
  scratch.write("terrain.asc", talus::test::slope_grid(false));
  scratch.write("terrain.prj", utm_33_north_prj);
  std::string text = scene_text(scratch.path() / "run");
  text.replace(text.find("detachment = \"detachment.asc\"\n"), 30, "");
  const auto scene_file = scratch.write("scene.toml", text);
  try {
    run_scene(load_scene_config(scene_file), RunOptions{scene_file.string(), (scratch.path() / "run").string(), 1, {}});
    FAIL("the run started");
  } catch (const talus::InputError& error) {
    CHECK_THAT(error.what(), Catch::Matchers::ContainsSubstring("terrain.detachment"));
  }
}

TEST_CASE("bonds are made at the release of a terrain scene, at every contact of the settled mass", "[fast][run][terrain][bonds]") {
  ScratchDirectory scratch;
  write_slope_rasters(scratch);
  const auto run_directory = scratch.path() / "run";
  const double gap = 0.01;  // m
  const auto scene_file = scratch.write("scene.toml", scene_text(run_directory) + "[effects.bonds]\ngap_tolerance = 0.01\n"
                                                                                  "[effects.bonds.contact]\ntensile_strength = 1e9\n"
                                                                                  "shear_strength = 1e9\n");
  run_scene(load_scene_config(scene_file), RunOptions{scene_file.string(), run_directory.string(), 1, {}});
  const auto rows_read = trajectory_rows(run_directory / "trajectories.csv");
  REQUIRE(rows_read.size() == 2 * 12);
  // The pairs of the settled release (t = 0) within the gap tolerance, counted from the trajectories.
  std::size_t pairs = 0;
  double worst = 0.0;  // change of a bonded pair's distance by t = 3 s, m
  for (std::size_t a = 0; a < 12; ++a)
    for (std::size_t b = a + 1; b < 12; ++b) {
      auto distance = [&](std::size_t offset) {
        const auto &p = rows_read[offset + a], &q = rows_read[offset + b];
        return std::hypot(p[2] - q[2], p[3] - q[3], p[4] - q[4]);
      };
      const double radii = rows_read[a][11] + rows_read[b][11];
      if (distance(0) - radii > gap + 1e-9 * radii) continue;
      ++pairs;
      worst = std::max(worst, std::abs(distance(12) - distance(0)));
    }
  const auto summary = json_of(run_directory / "summary.json");
  INFO(pairs << " pairs in contact at the release; bonded pairs' distances changed by up to " << worst << " m");
  CHECK(pairs > 0);
  CHECK(summary.at("intact_bonds_start") == pairs);
  CHECK(summary.at("intact_bonds_end") == pairs);  // 1 GN: none breaks in this small slide
  CHECK(worst < 0.01 * 1.5);                       // it slides as one block: elastic strains only
  double start = 0.0, end = 0.0;
  for (std::size_t b = 0; b < 12; ++b) {
    start += rows_read[b][2] / 12.0;
    end += rows_read[12 + b][2] / 12.0;
  }
  CHECK(end > start + 1.0);  // and it still slides out
}

namespace {

std::string log_of(const std::filesystem::path& run_directory) {
  return text_of(run_directory / "run.log");
}

}  // namespace

TEST_CASE("the sliding-surface mesh is cached: reused for a new friction, re-meshed for a new DTM or tolerance",
          "[fast][run][terrain][cache]") {
  ScratchDirectory scratch;
  write_slope_rasters(scratch);
  const auto scene_file = scratch.write("scene.toml", scene_text(scratch.path() / "first"));
  auto run = [&](const std::string& name, std::vector<std::string> overrides) {
    overrides.push_back("output.directory=\"" + (scratch.path() / name).string() + "\"");
    overrides.push_back("time.duration=0.2");
    run_scene(load_scene_config(scene_file, overrides), RunOptions{scene_file.string(), (scratch.path() / name).string(), 1, {}});
    return log_of(scratch.path() / name);
  };
  using Catch::Matchers::ContainsSubstring;
  const std::string first = run("first", {});
  CHECK_THAT(first, !ContainsSubstring("reused the mesh") && ContainsSubstring("sliding surface: TIN"));
  CHECK_THAT(run("friction", {"contact.ball_wall.friction=0.25"}),
             ContainsSubstring("reused the mesh") && ContainsSubstring("reused the packed release"));
  // The reused mesh is the meshed one, vertex for vertex.
  const auto meshed = talus::mesh::read_triangle_mesh((scratch.path() / "first" / "sliding_surface.ply").string());
  const auto reused = talus::mesh::read_triangle_mesh((scratch.path() / "friction" / "sliding_surface.ply").string());
  REQUIRE(meshed.vertices.size() == reused.vertices.size());
  CHECK(meshed.triangles == reused.triangles);
  for (std::size_t v = 0; v < meshed.vertices.size(); ++v) CHECK(meshed.vertices[v] == reused.vertices[v]);
  // A new tolerance re-meshes; the packing does not depend on it.
  CHECK_THAT(run("tolerance", {"terrain.mesh_tolerance=0.05"}),
             !ContainsSubstring("reused the mesh") && ContainsSubstring("reused the packed release"));
  // A new DTM (the slope 1 m higher) re-meshes and re-packs.
  scratch.write("terrain.asc", talus::test::slope_grid(false, 1.0));
  scratch.write("detachment.asc", talus::test::slope_grid(true, 1.0));
  CHECK_THAT(run("dtm", {}), !ContainsSubstring("reused the mesh") && !ContainsSubstring("reused the packed release"));
  CHECK_THAT(run("dtm_again", {}), ContainsSubstring("reused the mesh") && ContainsSubstring("reused the packed release"));
}

TEST_CASE("a tiny terrain scene runs end to end and every file of its run directory opens with its own tool",
          "[fast][run][terrain][files]") {
  ScratchDirectory scratch;
  write_slope_rasters(scratch);
  const auto run_directory = scratch.path() / "run";
  const auto scene_file = scratch.write("scene.toml", scene_text(run_directory) + "[water]\nlevel = 10.0\n"
                                                     "[effects.water]\ndtopo = true\n"
                                                     "[effects.bonds]\n[effects.bonds.contact]\ntensile_strength = 1e5\n"
                                                     "shear_strength = 1e5\n");
  const auto start = std::chrono::steady_clock::now();
  const auto result = talus::pipeline::testing::run_talus("run '" + scene_file.string() + "' --threads 1 --set output.snapshot_interval=0.5");
  INFO(result.output);
  REQUIRE(result.exit_code == 0);
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(60));

  using namespace talus::pipeline::testing;
  std::set<std::string> checked;
  // resolved_config.toml: a valid scene of its own.
  CHECK(load_scene_config(run_directory / "resolved_config.toml").release->ball_count == 12);
  CHECK_THAT(log_of(run_directory), Catch::Matchers::ContainsSubstring("stopped at t = "));
  const auto summary = json_of(run_directory / "summary.json");
  for (const char* key : {"ball_count", "steps", "time_step_s", "simulated_time_s", "wall_time_s", "runout_duration_95_s",
                          "runout_duration_100_s", "max_ball_speed_m_s", "travel_angle_mass_centre_deg",
                          "travel_angle_farthest_5pct_deg", "deposit_area_m2", "deposit_cell_size_m", "stop_reason"}) {
    INFO(key);
    CHECK(summary.contains(key));
  }
  CHECK(summary["travel_angle_mass_centre_deg"].get<double>() > 0.0);  // it moved down the slope
  CHECK(summary["travel_angle_mass_centre_deg"].get<double>() < 90.0);
  for (const char* csv : {"energy.csv", "trajectories.csv", "removed_balls.csv", "final_balls.csv", "water_entry_events.csv",
                          "water_entry_series.csv", "bond_breaks.csv", "bonds_intact.csv"}) {
    INFO(csv);
    read_consistent_csv(run_directory / csv);
  }
  // Mass is neither lost nor made: final_balls.csv holds every ball, their mass the total.
  const auto final_balls = read_consistent_csv(run_directory / "final_balls.csv");
  REQUIRE(final_balls.size() == 13);
  double mass = 0.0;
  for (std::size_t r = 1; r < final_balls.size(); ++r) mass += std::stod(final_balls[r][5]);
  CHECK_THAT(mass, Catch::Matchers::WithinRel(summary["total_mass_kg"].get<double>(), 1e-12));
  CHECK(talus::mesh::read_triangle_mesh((run_directory / "sliding_surface.ply").string()).triangle_count() > 0);
  CHECK(h5dump_exit_code(run_directory / "snapshots.h5") == 0);
  const std::string ncdump = "ncdump -h '" + (run_directory / "water_entry.nc").string() + "' > /dev/null 2>&1";
  CHECK(std::system(ncdump.c_str()) == 0);
  std::ifstream dtopo(run_directory / "water_entry.dtopo");  // GeoClaw dtopo type 3: nine "value name" header lines
  std::string name[3];
  int mx = 0, my = 0, mt = 0;
  dtopo >> mx >> name[0] >> my >> name[1] >> mt >> name[2];
  CHECK((name[0] == "mx" && name[1] == "my" && name[2] == "mt"));
  CHECK((mx > 0 && my > 0 && mt > 0));
  CHECK(xdmf_problems(run_directory / "snapshots.xdmf").empty());
  CHECK(h5_doubles(run_directory / "snapshots.h5", "/time_s") == xdmf_times(run_directory / "snapshots.xdmf"));
  const std::set<std::string> known{"resolved_config.toml", "run.log", "summary.json", "energy.csv", "trajectories.csv",
                                    "removed_balls.csv", "final_balls.csv", "sliding_surface.ply", "snapshots.h5",
                                    "snapshots.xdmf", "water_entry.nc", "water_entry.dtopo", "water_entry_events.csv",
                                    "water_entry_series.csv", "bond_breaks.csv", "bonds_intact.csv"};
  for (const auto& entry : std::filesystem::directory_iterator(run_directory)) {
    INFO("a run-directory file no check opens: " << entry.path().filename().string());
    CHECK(known.count(entry.path().filename().string()) == 1);
  }
}
