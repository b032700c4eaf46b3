// `talus run` with and without a water body, end to end on a small terrain
// scene (ESRI ASCII rasters with a .prj CRS): a 30 % slope running into a
// lake at 50 m. With [water] and [effects.water] the run writes the source
// files, and the mass entered is the same in the events, the engine's removed
// balls, the NetCDF grid, the series and summary.json; without a water body
// nothing of the coupling is constructed or written, and run.log says so.
#include "support/slope_rasters.hpp"
#include "dem/effects.hpp"
#include "mesh/mesh_io.hpp"
#include "pipeline/config.hpp"
#include "pipeline/run.hpp"
#include "support/file_text.hpp"
#include "support/json_file.hpp"
#include "support/scratch_directory.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <netcdf>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>

using namespace talus;
using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

using talus::test::json_of;
using talus::test::text_of;
using talus::test::utm_33_north_prj;

std::string scene_text(const std::string& run_directory, const std::string& water) {
  return R"(
[scene]
name = "lake_slope"
[time]
duration = 12.0
[output]
directory = ")" + run_directory + R"("
energy_interval = 0.0
)" + talus::test::slope_scene_sections(0.2, std::nullopt) + water;
}

std::filesystem::path run(const talus::test::ScratchDirectory& scratch, const std::string& water,
                          const std::vector<std::string>& overrides = {}) {
  scratch.write("terrain.asc", talus::test::slope_grid(false));
  scratch.write("terrain.prj", utm_33_north_prj);
  scratch.write("detachment.asc", talus::test::slope_grid(true));
  scratch.write("detachment.prj", utm_33_north_prj);
  const std::filesystem::path directory = scratch.file("run");
  const std::string scene = scratch.write("scene.toml", scene_text(directory.string(), water));
  pipeline::run_scene(pipeline::load_scene_config(scene, overrides), pipeline::RunOptions{scene, directory.string(), 1, {}});
  return directory;
}

// The CSV file's rows of cells, header dropped.
std::vector<std::vector<std::string>> data_rows(const std::filesystem::path& file) {
  std::vector<std::vector<std::string>> rows = talus::test::csv_rows(file);
  if (!rows.empty()) rows.erase(rows.begin());
  return rows;
}

}  // namespace

TEST_CASE("a terrain run into a lake writes the source, and every account of the entered mass agrees", "[fast][coupled_run]") {
  talus::test::ScratchDirectory scratch("coupled-run");
  const long entries = dem::effect_construction_count("water_entry"), forces = dem::effect_construction_count("water_forces");
  const auto directory = run(scratch, "[water]\nlevel = 50.0\n[effects.water]\ncell_size = 20.0\noutput_interval = 0.5\ndtopo = true\n");
  CHECK(dem::effect_construction_count("water_entry") == entries + 1);
  CHECK(dem::effect_construction_count("water_forces") == forces);  // after_entry = "remove": no under-water forces
  for (const char* name : {"water_entry.nc", "water_entry.dtopo", "water_entry_events.csv", "water_entry_series.csv"}) {
    INFO(name);
    CHECK(std::filesystem::exists(directory / name));
    CHECK(!std::filesystem::exists(directory / (std::string(name) + ".partial")));
  }

  double event_mass = 0.0, event_volume = 0.0, first_time = 1e300;
  const auto events = data_rows(directory / "water_entry_events.csv");
  for (const auto& e : events) {
    event_mass += std::stod(e[6]);
    event_volume += std::stod(e[7]);
    first_time = std::min(first_time, std::stod(e[0]));
    CHECK(std::stod(e[4]) <= 50.0 + 1e-9);  // the centre at or below the level (entry rule "centre")
    CHECK_THAT(std::stod(e[7]), WithinRel(std::stod(e[6]) / 2650.0, 1e-12));  // solid volume = mass / rock density
  }
  // The whole release reaches the lake within 12 s (about 9 to 10.5 s), and the solid
  // volume entered is the release volume the ingest measured, 7200 m³ (8 x 8 cells of
  // 25 m² at 1 to 8 m thickness): the balls carry the rock's mass, not their own volume.
  REQUIRE(events.size() == 12);
  CHECK_THAT(event_volume, WithinRel(7200.0, 1e-12));
  double removed_mass = 0.0;
  std::size_t removed_count = 0;
  for (const auto& r : data_rows(directory / "removed_balls.csv"))
    if (r[10] == "water") {
      removed_mass += std::stod(r[9]);
      ++removed_count;
    }
  CHECK(removed_count == events.size());
  CHECK_THAT(removed_mass, WithinRel(event_mass, 1e-12));

  const auto summary = json_of(directory / "summary.json");
  CHECK_THAT(summary["entered_mass_kg"].get<double>(), WithinRel(event_mass, 1e-12));
  CHECK_THAT(summary["entered_volume_m3"].get<double>(), WithinRel(event_volume, 1e-12));
  CHECK_THAT(summary["first_entry_time_s"].get<double>(), WithinRel(first_time, 1e-12));
  const auto series = data_rows(directory / "water_entry_series.csv");
  double peak = 0.0;
  for (const auto& s : series) peak = std::max(peak, std::stod(s[3]));
  CHECK_THAT(summary["peak_entry_rate_kg_s"].get<double>(), WithinRel(peak, 1e-12));
  CHECK_THAT(std::stod(series.back()[1]), WithinRel(event_mass, 1e-12));
  const double end = summary["simulated_time_s"].get<double>();
  CHECK(series.size() == 1 + static_cast<std::size_t>(std::ceil(end / 0.5 - 1e-9)));  // t = 0 and each interval's end

  netCDF::NcFile nc((directory / "water_entry.nc").string(), netCDF::NcFile::read);
  const std::size_t count = nc.getDim("time").getSize() * nc.getDim("y").getSize() * nc.getDim("x").getSize();
  std::vector<double> mass(count);
  nc.getVar("entry_mass").getVar(mass.data());
  double grid_mass = 0.0;
  for (const double m : mass) grid_mass += m;
  CHECK_THAT(grid_mass, WithinRel(event_mass, 1e-12));
  std::string rule, mapping;
  nc.getAtt("entry_rule").getValues(rule);
  CHECK(rule == "centre");
  // The ingest CRS (UTM zone 33N from the .prj files) as a CF grid mapping.
  nc.getVar("crs").getAtt("grid_mapping_name").getValues(mapping);
  CHECK(mapping == "transverse_mercator");
  double meridian = 0.0, scale = 0.0;
  nc.getVar("crs").getAtt("longitude_of_central_meridian").getValues(&meridian);
  nc.getVar("crs").getAtt("scale_factor_at_central_meridian").getValues(&scale);
  CHECK(meridian == 15.0);
  CHECK(scale == 0.9996);
  CHECK_THAT(text_of(directory / "run.log"), ContainsSubstring("water entry: level 50 m"));
}

TEST_CASE("with after_entry = \"continue\" the entered balls stay in the run under buoyancy and drag", "[fast][coupled_run]") {
  talus::test::ScratchDirectory scratch("continue-run");
  const long forces = dem::effect_construction_count("water_forces");
  const auto directory =
      run(scratch, "[water]\nlevel = 50.0\n[effects.water]\nafter_entry = \"continue\"\ndrag_coefficient = 0.8\n");
  CHECK(dem::effect_construction_count("water_forces") == forces + 1);
  const auto events = data_rows(directory / "water_entry_events.csv");
  CHECK(!events.empty());
  for (const auto& r : data_rows(directory / "removed_balls.csv")) CHECK(r[10] != "water");
  const auto summary = json_of(directory / "summary.json");
  CHECK(summary["balls_removed"] == 0);
  CHECK(summary["effects"] == nlohmann::json::array({"gravity", "water_entry", "water_forces"}));
  CHECK(!std::filesystem::exists(directory / "water_entry.dtopo"));  // dtopo = false by default
  CHECK_THAT(text_of(directory / "run.log"), ContainsSubstring("after entry continue"));
}

TEST_CASE("a terrain scene without a water body constructs no coupling, writes no source and says so", "[fast][coupled_run]") {
  talus::test::ScratchDirectory scratch("dry-run");
  const long entries = dem::effect_construction_count("water_entry"), forces = dem::effect_construction_count("water_forces");
  const auto directory = run(scratch, "", {"time.duration=0.5"});
  CHECK(dem::effect_construction_count("water_entry") == entries);
  CHECK(dem::effect_construction_count("water_forces") == forces);
  for (const char* name : {"water_entry.nc", "water_entry.dtopo", "water_entry_events.csv", "water_entry_series.csv"}) {
    INFO(name);
    CHECK(!std::filesystem::exists(directory / name));
  }
  CHECK_THAT(text_of(directory / "run.log"), ContainsSubstring("no water body: no coupling effect is constructed and no tsunami "
                                                               "source is written"));
  CHECK(!json_of(directory / "summary.json").contains("entered_mass_kg"));
}

TEST_CASE("[effects.water] is refused without a water body, and its keys are checked", "[fast][coupled_run]") {
  const std::string balls = R"(
[time]
duration = 1.0
[[material]]
name = "rock"
density = 2650.0
[contact.ball_ball]
normal_stiffness = 1e8
shear_stiffness = 1e8
[[ball]]
position = [0.0, 0.0, 1.0]
radius = 0.5
)";
  auto message = [](const std::string& text) -> std::string {
    try {
      pipeline::parse_scene_config(text, "scene.toml");
    } catch (const pipeline::ConfigError& error) {
      return error.what();
    }
    return "loaded";
  };
  CHECK_THAT(message(balls + "[effects.water]\n"), ContainsSubstring("[effects.water] needs a [terrain] scene with a [water] body"));
  CHECK_THAT(message(balls + "[effects.water]\nentry_rule = \"bottom\"\n"), ContainsSubstring("lowest_point"));
  CHECK_THAT(message(balls + "[effects.water]\ndrag_coefficient = 0.5\n"), ContainsSubstring("after_entry"));
  CHECK_THAT(message(balls + "[effects.water]\noutput_interval = 0.0\n"), ContainsSubstring("output_interval"));
}

TEST_CASE("under the water the sliding surface is the bathymetry raster where [water] gives one", "[fast][coupled_run]") {
  talus::test::ScratchDirectory scratch("bathymetry");
  scratch.write("bathymetry.asc", talus::test::slope_grid(false, -5.0));  // the bed 5 m below the DTM
  scratch.write("bathymetry.prj", utm_33_north_prj);
  const auto directory = run(scratch, "[water]\nlevel = 40.0\nbathymetry = \"bathymetry.asc\"\n", {"time.duration=0.1"});
  const auto surface = talus::mesh::read_triangle_mesh((directory / "sliding_surface.ply").string());
  double lowest = 1e300;
  for (const auto& vertex : surface.vertices) lowest = std::min(lowest, vertex.z());
  // The lowest cell centre: the DTM's 0.3 x 2.5 m = 0.75 m at the east edge, 5 m lower in the bathymetry.
  CHECK_THAT(lowest, WithinAbs(0.75 - 5.0, 1e-6));
}
