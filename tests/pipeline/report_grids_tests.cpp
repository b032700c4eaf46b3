// The rasters behind the report's maps against analytic values: Horn's
// hillshade is exact on planes (inside, at the edges and next to holes), the
// deposit thickness conserves the balls' solid volume; and the small pieces
// the report is made of (base64, the CSV reader, the trajectory record
// nearest a time).
#include "pipeline/errors.hpp"
#include "pipeline/gnuplot.hpp"
#include "pipeline/report_data.hpp"
#include "pipeline/report_grids.hpp"
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <fmt/format.h>

#include <cmath>
#include <numbers>

using namespace talus::pipeline;
using namespace talus::pipeline::report;
using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double degree = std::numbers::pi / 180.0;

// z = slope_x x + slope_y y on a width × height grid of cell dx × dy, origin (100, 200).
talus::dem::HeightGrid plane(double slope_x, double slope_y, int width = 6, int height = 5, double dx = 2.0, double dy = 3.0) {
  talus::dem::GridGeometry geometry{100.0, 200.0, dx, dy, width, height};
  auto grid = talus::dem::HeightGrid::filled(geometry, 0.0);
  for (int row = 0; row < height; ++row)
    for (int column = 0; column < width; ++column)
      grid.elevation(column, row) = slope_x * grid.cell_centre_x(column) + slope_y * grid.cell_centre_y(row);
  return grid;
}

// The textbook form (Burrough & McDonnell): cos(zenith) cos(slope) + sin(zenith) sin(slope) cos(azimuth − aspect),
// aspect the downslope direction clockwise from north; an independent expression of the same shade.
double textbook_shade(double slope_x, double slope_y, double azimuth_deg, double altitude_deg) {
  const double zenith = (90.0 - altitude_deg) * degree, slope = std::atan(std::hypot(slope_x, slope_y));
  const double aspect = std::atan2(-slope_x, -slope_y);
  return std::max(0.0, std::cos(zenith) * std::cos(slope) + std::sin(zenith) * std::sin(slope) * std::cos(azimuth_deg * degree - aspect));
}

}  // namespace

TEST_CASE("hillshade of a flat grid is sin(altitude) everywhere", "[fast][report]") {
  const auto shade = hillshade(plane(0.0, 0.0));
  for (const double value : shade) CHECK_THAT(value, WithinAbs(std::sin(45.0 * degree), 1e-12));
}

TEST_CASE("hillshade of a plane matches the textbook formula in every cell, edges and corners included", "[fast][report]") {
  for (const auto& [slope_x, slope_y] : std::vector<std::pair<double, double>>{{0.3, 0.1}, {-0.8, 0.25}, {0.0, -1.2}, {2.0, 2.0}}) {
    for (const auto& light : {LightDirection{}, LightDirection{135.0, 30.0}}) {
      const auto shade = hillshade(plane(slope_x, slope_y), light);
      const double expected = textbook_shade(slope_x, slope_y, light.azimuth_deg, light.altitude_deg);
      INFO("plane " << slope_x << ", " << slope_y << ", light " << light.azimuth_deg << "/" << light.altitude_deg);
      for (const double value : shade) CHECK_THAT(value, WithinAbs(expected, 1e-12));
    }
  }
  // A 45° plane facing the light (falling to the north-west) is lit fully; one facing away at 63° is black.
  for (const double value : hillshade(plane(1.0 / std::sqrt(2.0), -1.0 / std::sqrt(2.0)))) CHECK_THAT(value, WithinAbs(1.0, 1e-12));
  for (const double value : hillshade(plane(-2.0, 2.0))) CHECK(value == 0.0);
}

TEST_CASE("hillshade keeps cells without a value empty and stays exact on a plane next to them", "[fast][report]") {
  auto grid = plane(0.3, 0.1);
  grid.elevation(2, 2) = std::numeric_limits<double>::quiet_NaN();
  grid.elevation(0, 4) = std::numeric_limits<double>::quiet_NaN();
  const auto shade = hillshade(grid);
  const double expected = textbook_shade(0.3, 0.1, 315.0, 45.0);
  for (int row = 0; row < grid.height; ++row) {
    for (int column = 0; column < grid.width; ++column) {
      const double value = shade[grid.index(column, row)];
      if (grid.is_valid(column, row)) CHECK_THAT(value, WithinAbs(expected, 1e-12));
      else CHECK(std::isnan(value));
    }
  }
}

TEST_CASE("Horn's interior estimate: one raised corner cell enters with weight 1 of 8", "[fast][report]") {
  // A symmetric valley z = |x - 15 m| (Horn's dz/dx = dz/dy = 0 at its axis), then one corner raised.
  talus::dem::GridGeometry geometry{0.0, 30.0, 10.0, 10.0, 3, 3};
  auto grid = talus::dem::HeightGrid::filled(geometry, 0.0);
  for (int row = 0; row < 3; ++row)
    for (int column = 0; column < 3; ++column) grid.elevation(column, row) = std::abs(grid.cell_centre_x(column) - 15.0);
  // Only the north-east cell is raised by 8 m: dz/dx = (8 - 0) / (8 * 10) = 0.1, dz/dy = 8 / 80 = 0.1 at the centre.
  grid.elevation(2, 0) += 8.0;
  const double shade = hillshade(grid)[grid.index(1, 1)];
  CHECK_THAT(shade, WithinAbs(textbook_shade(0.1, 0.1, 315.0, 45.0), 1e-12));
}

TEST_CASE("deposit thickness: the balls' solid volume per cell over the cell area, volume conserved", "[fast][report]") {
  const std::vector<double> x = {0.5, 1.5, 3.2, -0.5}, y = {0.5, 0.4, -1.1, 2.5}, radius = {0.5, 0.25, 1.0, 0.5};
  const double cell = deposit_cell_size(radius);
  CHECK(cell == 2.0);
  const DepositGrid grid = deposit_thickness(x, y, radius, cell);
  // Aligned to multiples of 2 m: x from -2 to 4, y from -2 to 4.
  CHECK(grid.origin_x == -2.0);
  CHECK(grid.origin_y == 4.0);
  CHECK(grid.width == 3);
  CHECK(grid.height == 3);
  const auto volume = [](double r) { return 4.0 / 3.0 * std::numbers::pi * r * r * r; };
  // The first two balls share the cell [0, 2] × [0, 2] (column 1, row 1).
  CHECK_THAT(grid.thickness[grid.index(1, 1)], WithinRel((volume(0.5) + volume(0.25)) / 4.0, 1e-12));
  CHECK_THAT(grid.thickness[grid.index(2, 2)], WithinRel(volume(1.0) / 4.0, 1e-12));
  CHECK_THAT(grid.thickness[grid.index(0, 0)], WithinRel(volume(0.5) / 4.0, 1e-12));
  double total = 0.0;
  for (const double value : grid.thickness) total += value * grid.cell_area();
  CHECK_THAT(total, WithinRel(volume(0.5) * 2 + volume(0.25) + volume(1.0), 1e-12));
}

TEST_CASE("base64 encodes the RFC 4648 test vectors", "[fast][report]") {
  CHECK(base64_encode("") == "");
  CHECK(base64_encode("f") == "Zg==");
  CHECK(base64_encode("fo") == "Zm8=");
  CHECK(base64_encode("foo") == "Zm9v");
  CHECK(base64_encode("foob") == "Zm9vYg==");
  CHECK(base64_encode("fooba") == "Zm9vYmE=");
  CHECK(base64_encode("foobar") == "Zm9vYmFy");
  CHECK(base64_encode(std::string("\xff\x00\x80", 3)) == "/wCA");
}

TEST_CASE("the report's CSV reader names file, line and column of bad input", "[fast][report]") {
  talus::pipeline::testing::ScratchDirectory scratch;
  const auto good = scratch.write("good.csv", "time_s,state,x_m\n0.5,rest,1.25\n1,water,\n");
  const auto table = read_csv_table(good, {"time_s"}, {"state"});
  REQUIRE(table.row_count == 2);
  CHECK(table.column("x_m")[0] == 1.25);
  CHECK(std::isnan(table.column("x_m")[1]));
  CHECK(table.text("state")[1] == "water");
  const auto failure = [](const std::filesystem::path& file, const std::vector<std::string>& required) {
    try {
      read_csv_table(file, required, {"state"});
    } catch (const talus::InputError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(failure(good, {"time_s", "mass_kg"}), ContainsSubstring(good.string() + ":1: no column 'mass_kg'"));
  const auto short_row = scratch.write("short.csv", "time_s,x_m\n0,1\n2\n");
  CHECK_THAT(failure(short_row, {}), ContainsSubstring(short_row.string() + ":3: 1 cells, the header has 2"));
  const auto text_cell = scratch.write("text.csv", "time_s,x_m\n0,one\n");
  CHECK_THAT(failure(text_cell, {}), ContainsSubstring(text_cell.string() + ":2: column 'x_m' holds 'one', not a number"));
}

TEST_CASE("the trajectory record nearest a time holds every ball of that record", "[fast][report]") {
  talus::pipeline::testing::ScratchDirectory scratch;
  std::string text = "time_s,id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,spin_x_rad_s,spin_y_rad_s,spin_z_rad_s,radius_m,contacts\n";
  for (const double time : {0.0, 0.5, 1.0, 1.5})
    for (int ball = 0; ball < 3; ++ball) text += fmt::format("{},{},{},{},0,0,0,0,0,0,0,{},0\n", time, ball, 10 * time + ball, -ball, 0.1 * (ball + 1));
  const auto file = scratch.write("trajectories.csv", text);
  const auto record = trajectory_record_nearest(file, 1.1);
  REQUIRE(record);
  CHECK(record->time == 1.0);
  REQUIRE(record->x.size() == 3);
  CHECK(record->x[2] == 12.0);
  CHECK(record->y[1] == -1.0);
  CHECK(record->radius[2] == 0.30000000000000004);
  CHECK(trajectory_record_nearest(file, 99.0)->time == 1.5);
}
