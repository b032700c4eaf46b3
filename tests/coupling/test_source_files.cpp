// The source files of the water entry read back: water_entry.nc with
// netcdf-cxx4 (dimensions, coordinates, CRS, units, attributes, values) and
// with GDAL's command-line tools (CRS, geotransform, units, a value found by
// its map coordinates); water_entry.dtopo's header and north-first rows; the
// two CSV files. Three events with hand-computed sums.
#include "coupling/entry_source.hpp"
#include "coupling/source_files.hpp"
#include "coupling_test_support.hpp"
#include "support/scratch_directory.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <netcdf>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

using namespace talus;
using namespace talus::coupling;
using namespace talus::coupling::testing;
using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

const std::string utm_33_north =
    "PROJCS[\"WGS 84 / UTM zone 33N\",GEOGCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS 84\",6378137,298.257223563,"
    "AUTHORITY[\"EPSG\",\"7030\"]],AUTHORITY[\"EPSG\",\"6326\"]],PRIMEM[\"Greenwich\",0,AUTHORITY[\"EPSG\",\"8901\"]],"
    "UNIT[\"degree\",0.0174532925199433,AUTHORITY[\"EPSG\",\"9122\"]],AUTHORITY[\"EPSG\",\"4326\"]],"
    "PROJECTION[\"Transverse_Mercator\"],PARAMETER[\"latitude_of_origin\",0],PARAMETER[\"central_meridian\",15],"
    "PARAMETER[\"scale_factor\",0.9996],PARAMETER[\"false_easting\",500000],PARAMETER[\"false_northing\",0],"
    "UNIT[\"metre\",1,AUTHORITY[\"EPSG\",\"9001\"]],AXIS[\"Easting\",EAST],AXIS[\"Northing\",NORTH],AUTHORITY[\"EPSG\",\"32633\"]]";

constexpr double west = 500000.0, north = 6000100.0, cell = 10.0;  // m; 6 x 4 cells

WaterEntryEvent event(double time, std::int64_t id, double x, double y, double mass, double volume, dem::Vector3 velocity) {
  WaterEntryEvent e;
  e.time = time;
  e.id = id;
  e.position = {x, y, -0.2};
  e.radius = 0.5;
  e.mass = mass;
  e.volume = volume;
  e.velocity = velocity;
  e.spin = {0.1, 0.2, 0.3};
  return e;
}

// Column 1 of the northern row in the first second; column 5 of the southern row twice in the second.
std::vector<WaterEntryEvent> three_events() {
  return {event(0.3, 4, west + 15.0, north - 5.0, 1000.0, 0.4, {2.0, -1.0, -3.0}),
          event(1.7, 9, west + 55.0, north - 39.0, 500.0, 0.2, {1.0, 1.0, -1.0}),
          event(1.9, 2, west + 57.0, north - 31.0, 250.0, 0.1, {3.0, 0.0, -2.0})};
}

EntrySource three_event_source() {
  const auto body = water_body(0.0, 6, 4, cell, west, north);
  return grid_entries(three_events(), source_grid(*body, 0.0), 1.0, 2.0);
}

SourceMetadata metadata() {
  SourceMetadata m;
  m.scenario = "three_events";
  m.config_hash = "0123456789abcdef";
  m.talus_version = "0.1.0";
  m.engine_fingerprint = std::string(64, 'a');
  m.crs_wkt = utm_33_north;
  m.crs_name = "WGS 84 / UTM zone 33N";
  m.grid_mapping_name = "transverse_mercator";
  m.grid_mapping_parameters = {{"longitude_of_central_meridian", 15.0}, {"false_easting", 500000.0}};
  m.water_level = 0.0;
  m.entry_rule = "centre";
  m.after_entry = "remove";
  m.input_files = {"/data/dtm.tif", "/data/detachment.tif"};
  return m;
}

std::string text_attribute(const netCDF::NcVar& variable, const std::string& name) {
  std::string value;
  variable.getAtt(name).getValues(value);
  return value;
}

std::string text_attribute(const netCDF::NcGroup& group, const std::string& name) {
  std::string value;
  group.getAtt(name).getValues(value);
  return value;
}

std::vector<double> values(const netCDF::NcVar& variable, std::size_t count) {
  std::vector<double> data(count);
  variable.getVar(data.data());
  return data;
}

std::string command_output(const std::string& command) {
  std::string output;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buffer{};
  while (const std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
  CHECK(pclose(pipe) == 0);
  return output;
}

std::vector<std::string> lines_of(const std::filesystem::path& file) {
  std::ifstream stream(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(stream, line);) lines.push_back(line);
  return lines;
}

}  // namespace

TEST_CASE("water_entry.nc reads back with netcdf-cxx4: CF dimensions, coordinates, CRS, units, values", "[fast][netcdf]") {
  talus::test::ScratchDirectory scratch("netcdf");
  const auto file = std::filesystem::path(scratch.file("water_entry.nc"));
  write_source_netcdf(file, three_event_source(), three_events(), metadata());
  CHECK(!std::filesystem::exists(partial_path(file)));

  netCDF::NcFile nc(file.string(), netCDF::NcFile::read);
  CHECK(text_attribute(nc, "Conventions") == "CF-1.8");
  CHECK(text_attribute(nc, "scenario") == "three_events");
  CHECK(text_attribute(nc, "config_hash") == "0123456789abcdef");
  CHECK(text_attribute(nc, "talus_version") == "0.1.0");
  CHECK(text_attribute(nc, "talus_engine_fingerprint") == std::string(64, 'a'));
  CHECK(text_attribute(nc, "entry_rule") == "centre");
  CHECK(text_attribute(nc, "bonded") == "false");
  CHECK(text_attribute(nc, "input_files") == "/data/dtm.tif; /data/detachment.tif");
  double level = -1.0;
  nc.getAtt("water_level").getValues(&level);
  CHECK(level == 0.0);

  CHECK(nc.getDim("time").isUnlimited());
  CHECK(nc.getDim("time").getSize() == 2);
  CHECK(nc.getDim("y").getSize() == 4);
  CHECK(nc.getDim("x").getSize() == 6);
  const auto x = values(nc.getVar("x"), 6), y = values(nc.getVar("y"), 4);
  CHECK(x[0] == west + 5.0);
  CHECK(x[5] == west + 55.0);
  CHECK(y[0] == north - 5.0);  // north first, as the rows are stored
  CHECK(y[3] == north - 35.0);
  CHECK(text_attribute(nc.getVar("x"), "standard_name") == "projection_x_coordinate");
  CHECK(text_attribute(nc.getVar("y"), "standard_name") == "projection_y_coordinate");
  CHECK(text_attribute(nc.getVar("x"), "units") == "m");
  CHECK(text_attribute(nc.getVar("crs"), "crs_wkt") == utm_33_north);
  CHECK(text_attribute(nc.getVar("crs"), "grid_mapping_name") == "transverse_mercator");
  double meridian = 0.0;
  nc.getVar("crs").getAtt("longitude_of_central_meridian").getValues(&meridian);
  CHECK(meridian == 15.0);
  CHECK(text_attribute(nc.getVar("time"), "units") == "s");
  CHECK(text_attribute(nc.getVar("time"), "bounds") == "time_bnds");
  CHECK(values(nc.getVar("time"), 2) == std::vector<double>{0.5, 1.5});
  CHECK(values(nc.getVar("time_bnds"), 4) == std::vector<double>{0.0, 1.0, 1.0, 2.0});

  const std::map<std::string, std::string> units = {
      {"entry_mass", "kg"},           {"entry_volume", "m3"},         {"entry_mass_flux", "kg m-2 s-1"},
      {"entry_momentum_x", "kg m s-1"}, {"entry_velocity_z", "m s-1"}, {"entry_rate", "kg s-1"}};
  for (const auto& [name, unit] : units) {
    INFO(name);
    CHECK(text_attribute(nc.getVar(name), "units") == unit);
  }
  CHECK(text_attribute(nc.getVar("entry_mass_flux"), "grid_mapping") == "crs");
  const auto at = [](std::size_t k, std::size_t row, std::size_t column) { return (k * 4 + row) * 6 + column; };
  const auto mass = values(nc.getVar("entry_mass"), 48), flux = values(nc.getVar("entry_mass_flux"), 48);
  const auto momentum_x = values(nc.getVar("entry_momentum_x"), 48), velocity_x = values(nc.getVar("entry_velocity_x"), 48);
  CHECK(mass[at(0, 0, 1)] == 1000.0);
  CHECK(mass[at(1, 3, 5)] == 750.0);
  double total = 0.0;
  for (const double m : mass) total += m;
  CHECK(total == 1750.0);
  CHECK_THAT(flux[at(1, 3, 5)], WithinRel(750.0 / (100.0 * 1.0), 1e-15));   // kg / (m² s)
  CHECK(momentum_x[at(1, 3, 5)] == 500.0 * 1.0 + 250.0 * 3.0);
  CHECK_THAT(velocity_x[at(1, 3, 5)], WithinRel(1250.0 / 750.0, 1e-15));
  CHECK(std::isnan(velocity_x[at(0, 2, 2)]));  // no entry there: the fill value
  CHECK(values(nc.getVar("cumulative_entry_mass"), 2) == std::vector<double>{1000.0, 1750.0});
  CHECK(values(nc.getVar("entry_rate"), 2) == std::vector<double>{1000.0, 750.0});

  const netCDF::NcGroup events = nc.getGroup("events");
  CHECK(text_attribute(events, "featureType") == "point");
  CHECK(events.getDim("event").getSize() == 3);
  CHECK(values(events.getVar("mass"), 3) == std::vector<double>{1000.0, 500.0, 250.0});
  CHECK(values(events.getVar("x"), 3)[1] == west + 55.0);
  CHECK(text_attribute(events.getVar("mass"), "coordinates") == "time y x z");
  std::vector<long long> ids(3);
  events.getVar("ball_id").getVar(ids.data());
  CHECK(ids == std::vector<long long>{4, 9, 2});
}

TEST_CASE("gdalinfo reads water_entry.nc's CRS, geotransform, units and attributes", "[fast][netcdf]") {
  talus::test::ScratchDirectory scratch("gdalinfo");
  const auto file = std::filesystem::path(scratch.file("water_entry.nc"));
  write_source_netcdf(file, three_event_source(), three_events(), metadata());
  const std::string dataset = "'NETCDF:\"" + file.string() + "\":entry_mass_flux'";
  const auto info = nlohmann::json::parse(command_output("gdalinfo -json -mm " + dataset));
  CHECK(info["size"] == nlohmann::json::array({6, 4}));
  const std::vector<double> transform = info["geoTransform"];
  const std::vector<double> expected = {west, cell, 0.0, north, 0.0, -cell};
  for (std::size_t i = 0; i < 6; ++i) CHECK_THAT(transform[i], WithinAbs(expected[i], 1e-6));
  CHECK_THAT(info["coordinateSystem"]["wkt"].get<std::string>(), ContainsSubstring("UTM zone 33N"));
  CHECK(info["bands"].size() == 2);  // one per output interval
  CHECK(info["bands"][1]["unit"] == "kg m-2 s-1");
  CHECK_THAT(info["bands"][1]["computedMax"].get<double>(), WithinRel(7.5, 1e-12));
  CHECK(info["metadata"][""]["NC_GLOBAL#Conventions"] == "CF-1.8");
  CHECK(info["metadata"][""]["NC_GLOBAL#scenario"] == "three_events");
  // A value found by its map coordinates: GDAL's rows run north to south as written.
  const std::string value = command_output("gdallocationinfo -valonly -b 2 -geoloc " + dataset + " 500055 6000065");
  CHECK_THAT(std::stod(value), WithinRel(7.5, 1e-12));
  const std::string north_value = command_output("gdallocationinfo -valonly -b 1 -geoloc " + dataset + " 500015 6000095");
  CHECK_THAT(std::stod(north_value), WithinRel(10.0, 1e-12));
}

TEST_CASE("water_entry.dtopo has GeoClaw's nine-line header and its rows north first", "[fast][dtopo]") {
  talus::test::ScratchDirectory scratch("dtopo");
  const auto file = std::filesystem::path(scratch.file("water_entry.dtopo"));
  write_source_dtopo(file, three_event_source());
  const auto lines = lines_of(file);
  REQUIRE(lines.size() == 9 + 3 * 4);  // header, then mt = 3 frames (t = 0, 1, 2 s) of my = 4 rows
  const std::vector<std::pair<std::string, double>> header = {{"mx", 6},          {"my", 4},       {"mt", 3},
                                                              {"xlower", west + 5}, {"ylower", north - 35}, {"t0", 0},
                                                              {"dx", cell},       {"dy", cell},    {"dt", 1.0}};
  for (std::size_t i = 0; i < header.size(); ++i) {
    std::istringstream line(lines[i]);
    double value = 0.0;
    std::string name;
    line >> value >> name;
    CHECK(name == header[i].first);
    CHECK_THAT(value, WithinAbs(header[i].second, 1e-6));
  }
  auto row = [&](std::size_t frame, std::size_t r) {
    std::istringstream line(lines[9 + frame * 4 + r]);
    std::vector<double> cells;
    for (double v; line >> v;) cells.push_back(v);
    REQUIRE(cells.size() == 6);
    return cells;
  };
  for (std::size_t r = 0; r < 4; ++r)
    for (const double v : row(0, r)) CHECK(v == 0.0);  // nothing has entered at t0
  // Cumulative thickness Σ volume / cell area (m): 0.4 m³ / 100 m² in the north row by t = 1 s,
  // then also 0.3 m³ / 100 m² in the south row (the last of the frame) by t = 2 s.
  CHECK_THAT(row(1, 0)[1], WithinRel(0.004, 1e-9));
  CHECK(row(1, 3)[5] == 0.0);
  CHECK_THAT(row(2, 0)[1], WithinRel(0.004, 1e-9));
  CHECK_THAT(row(2, 3)[5], WithinRel(0.003, 1e-9));
  double sum = 0.0;
  for (std::size_t r = 0; r < 4; ++r)
    for (const double v : row(2, r)) sum += v * cell * cell;
  CHECK_THAT(sum, WithinRel(0.7, 1e-9));  // m³: every event's volume
}

TEST_CASE("the event and series CSV files follow the run-directory contract", "[fast][csv]") {
  talus::test::ScratchDirectory scratch("csv");
  write_events_csv(std::filesystem::path(scratch.file("water_entry_events.csv")), three_events());
  write_series_csv(std::filesystem::path(scratch.file("water_entry_series.csv")), three_event_source());
  const auto events = lines_of(std::filesystem::path(scratch.file("water_entry_events.csv")));
  REQUIRE(events.size() == 4);
  CHECK(events[0] == "time_s,id,x_m,y_m,z_m,radius_m,mass_kg,volume_m3,vx_m_s,vy_m_s,vz_m_s,spin_x_rad_s,spin_y_rad_s,spin_z_rad_s");
  CHECK(events[2] == "1.7,9,500055,6000061,-0.20000000000000001,0.5,500,0.20000000000000001,1,1,-1,0.10000000000000001,"
                     "0.20000000000000001,0.29999999999999999");
  const auto series = lines_of(std::filesystem::path(scratch.file("water_entry_series.csv")));
  REQUIRE(series.size() == 4);
  CHECK(series[0] == "time_s,cumulative_mass_kg,cumulative_volume_m3,entry_rate_kg_s");
  CHECK(series[1] == "0,0,0,0");
  CHECK(series[2] == "1,1000,0.40000000000000002,1000");
  CHECK(series[3] == "2,1750,0.70000000000000007,750");
}
