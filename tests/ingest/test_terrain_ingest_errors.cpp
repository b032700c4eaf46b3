// Every bad input to ingest_terrain gives an IngestError that names the file
// and says what is wrong: missing, corrupt, CRS-less or untransformable
// inputs, nodata holes (with their count and bounding box, and the fill
// option that removes them), a release polygon outside the raster, a
// detachment above the terrain, an area of interest outside the raster.
#include "ingest/terrain_ingest.hpp"
#include "support/scratch_directory.hpp"
#include "synthetic_inputs.hpp"

#include <catch2/catch_test_macros.hpp>
#include <gdal_priv.h>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using talus::ingest::IngestError;
using talus::ingest::IngestRequest;
using talus::ingest::TerrainInputs;
using talus::test::RasterLayout;
using talus::test::ScratchDirectory;
using talus::test::write_geotiff;
using talus::test::write_polygon;

namespace {

const std::string utm_33_north = "EPSG:32633";
// 50 x 40 cells of 2 m: x 500000 to 500100 m, y 5000000 to 5000080 m.
const RasterLayout layout{500000.0, 5000080.0, 2.0, 50, 40, utm_33_north};
const double not_a_number = std::numeric_limits<double>::quiet_NaN();

double plane(double x, double y) { return 100.0 + 0.5 * (x - 500000.0) + 0.2 * (y - 5000000.0); }

std::string ingest_error(const IngestRequest& request) {
  try {
    talus::ingest::ingest_terrain(request);
  } catch (const IngestError& error) {
    return error.what();
  }
  FAIL("no IngestError thrown");
  return {};
}

// Plane with a 4 x 3 block of nodata: columns 10-13 (x 500020 to 500028 m),
// rows 5-7 (y 5000064 to 5000070 m).
double plane_with_hole(double x, double y) {
  const bool in_hole = x > 500020.0 && x < 500028.0 && y > 5000064.0 && y < 5000070.0;
  return in_hole ? not_a_number : plane(x, y);
}

}  // namespace

TEST_CASE("a missing terrain or detachment file is named", "[fast]") {
  const ScratchDirectory directory("ingest-errors");
  IngestRequest request;
  request.terrain = directory.file("absent.tif");
  CHECK_THAT(ingest_error(request), ContainsSubstring("terrain") && ContainsSubstring(request.terrain) &&
                                        ContainsSubstring("no such file"));
  request.terrain = write_geotiff(directory.file("terrain.tif"), layout, plane);
  request.detachment = directory.file("absent_detachment.tif");
  CHECK_THAT(ingest_error(request), ContainsSubstring("detachment") && ContainsSubstring(*request.detachment) &&
                                        ContainsSubstring("no such file"));
  request.detachment.reset();
  request.release_polygon = directory.file("absent.gpkg");
  CHECK_THAT(ingest_error(request), ContainsSubstring(*request.release_polygon) && ContainsSubstring("no such file"));
}

TEST_CASE("a corrupt terrain file or polygon file is named", "[fast]") {
  const ScratchDirectory directory("ingest-errors");
  IngestRequest request;
  request.terrain = directory.file("olinda_cut.tif");
  std::filesystem::copy_file(std::string(TALUS_TEST_DATA_DIR) + "/olinda_dem_utm25s.tif", request.terrain);
  std::filesystem::permissions(request.terrain, std::filesystem::perms::owner_write, std::filesystem::perm_options::add);
  std::filesystem::resize_file(request.terrain, 25000);  // cut inside the cell data (of 49922 bytes)
  CHECK_THAT(ingest_error(request), ContainsSubstring(request.terrain) && ContainsSubstring("truncated"));

  request.terrain = write_geotiff(directory.file("terrain.tif"), layout, plane);
  request.release_polygon = directory.write("release.geojson", "{\"type\": \"FeatureCollection\", \"feat");
  CHECK_THAT(ingest_error(request), ContainsSubstring(*request.release_polygon) && ContainsSubstring("not a vector file"));
}

TEST_CASE("inputs without a CRS are named", "[fast]") {
  const ScratchDirectory directory("ingest-errors");
  RasterLayout no_crs = layout;
  no_crs.crs.clear();
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("no_crs.tif"), no_crs, plane);
  CHECK_THAT(ingest_error(request), ContainsSubstring(request.terrain) && ContainsSubstring("no coordinate reference system"));

  request.terrain = write_geotiff(directory.file("terrain.tif"), layout, plane);
  request.release_polygon = write_polygon(directory.file("release.shp"), "ESRI Shapefile", "",
                                          talus::test::rectangle(500010.0, 5000010.0, 500050.0, 5000050.0));
  CHECK_THAT(ingest_error(request), ContainsSubstring(*request.release_polygon) &&
                                        ContainsSubstring("no coordinate reference system"));
}

TEST_CASE("CRSs that cannot be transformed into each other are refused", "[fast]") {
  const ScratchDirectory directory("ingest-errors");
  // An engineering (local site) CRS has no relation to any geodetic CRS.
  RasterLayout site_grid = layout;
  site_grid.crs = "LOCAL_CS[\"quarry site grid\",UNIT[\"metre\",1],AXIS[\"Easting\",EAST],AXIS[\"Northing\",NORTH]]";
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("terrain.tif"), layout, plane);
  request.detachment = write_geotiff(directory.file("detachment_site.tif"), site_grid, plane);
  CHECK_THAT(ingest_error(request), ContainsSubstring(*request.detachment) && ContainsSubstring("cannot be transformed"));

  request.terrain = *request.detachment;  // the site-grid raster as the terrain
  request.detachment.reset();
  request.target_crs = "EPSG:32633";
  CHECK_THAT(ingest_error(request), ContainsSubstring(request.terrain) && ContainsSubstring("cannot be transformed"));
  request.target_crs = "EPSG:4326";  // geographic: not allowed as the target
  CHECK_THAT(ingest_error(request), ContainsSubstring("EPSG:4326") && ContainsSubstring("projected CRS in metres"));
}

TEST_CASE("nodata holes are refused with their count and bounding box, or filled on request", "[fast]") {
  const ScratchDirectory directory("ingest-errors");
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("holes.tif"), layout, plane_with_hole);
  CHECK_THAT(ingest_error(request),
             ContainsSubstring(request.terrain) && ContainsSubstring("12 nodata cells") &&
                 ContainsSubstring("x 500020.000 to 500028.000 m, y 5000064.000 to 5000070.000 m"));

  request.fill_nodata = true;
  const TerrainInputs inputs = talus::ingest::ingest_terrain(request);
  CHECK(inputs.filled_cell_count == 12);
  CHECK(inputs.terrain.valid_cell_count() == 2000);
  // Inverse-distance fill of a plane stays within the plane's values on the
  // hole's rim (columns 9-14, rows 4-8: 122.1 to 128.7 m); at cell (12, 6),
  // centre x 500025, y 5000067 m, the plane is 125.9 m.
  const double centre = inputs.terrain.elevation(12, 6);
  CHECK(centre > 122.1);
  CHECK(centre < 128.7);
  CHECK_THAT(centre, WithinAbs(plane(500025.0, 5000067.0), 2.0));

  // The same holes in the detachment: named as the detachment's.
  request.fill_nodata = false;
  request.detachment = request.terrain;
  request.terrain = write_geotiff(directory.file("terrain.tif"), layout, plane);
  CHECK_THAT(ingest_error(request), ContainsSubstring("detachment raster file '" + *request.detachment) &&
                                        ContainsSubstring("12 nodata cells"));
}

TEST_CASE("a release polygon outside the raster is refused", "[fast]") {
  const ScratchDirectory directory("ingest-errors");
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("terrain.tif"), layout, plane);
  request.release_polygon = write_polygon(directory.file("far.gpkg"), "GPKG", utm_33_north,
                                          talus::test::rectangle(600000.0, 5000010.0, 600050.0, 5000050.0));
  CHECK_THAT(ingest_error(request), ContainsSubstring(*request.release_polygon) && ContainsSubstring("lie outside"));
  request.release_polygon = write_polygon(directory.file("straddling.gpkg"), "GPKG", utm_33_north,
                                          talus::test::rectangle(500080.0, 5000010.0, 500150.0, 5000050.0));
  CHECK_THAT(ingest_error(request), ContainsSubstring(*request.release_polygon) && ContainsSubstring("partly outside"));
}

TEST_CASE("a detachment above the terrain inside the release area is refused beyond the tolerance", "[fast]") {
  const ScratchDirectory directory("ingest-errors");
  // Detachment 5 m below the terrain, except 0.5 m above it in columns 20-21
  // (x 500040 to 500044 m), rows 10-11 (y 5000056 to 5000060 m).
  const auto bulging = [](double x, double y) {
    const bool bulge = x > 500040.0 && x < 500044.0 && y > 5000056.0 && y < 5000060.0;
    return plane(x, y) + (bulge ? 0.5 : -5.0);
  };
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("terrain.tif"), layout, plane);
  request.detachment = write_geotiff(directory.file("bulging.tif"), layout, bulging);
  request.release_polygon = write_polygon(directory.file("release.gpkg"), "GPKG", utm_33_north,
                                          talus::test::rectangle(500010.0, 5000010.0, 500070.0, 5000070.0));
  CHECK_THAT(ingest_error(request), ContainsSubstring(*request.detachment) && ContainsSubstring("above the terrain") &&
                                        ContainsSubstring("in 4 release cells") && ContainsSubstring("0.500 m") &&
                                        ContainsSubstring("x 500040.000 to 500044.000 m, y 5000056.000 to 5000060.000 m"));

  // 5 mm above, within the 10 mm tolerance: accepted, counted as zero thickness.
  const auto touching = [](double x, double y) {
    const bool bulge = x > 500040.0 && x < 500044.0 && y > 5000056.0 && y < 5000060.0;
    return plane(x, y) + (bulge ? 0.005 : -5.0);
  };
  request.detachment = write_geotiff(directory.file("touching.tif"), layout, touching);
  const TerrainInputs inputs = talus::ingest::ingest_terrain(request);
  REQUIRE(inputs.release.has_value());
  CHECK(inputs.release->cell_count == 900);  // 30 x 30 cells
  CHECK_THAT(inputs.release->minimum_thickness, WithinAbs(-0.005, 1e-4));
  CHECK_THAT(inputs.release->volume, WithinAbs(896 * 5.0 * 4.0, 0.5));  // m³, 4 m² cells
}

TEST_CASE("an area of interest outside the raster is refused", "[fast]") {
  const ScratchDirectory directory("ingest-errors");
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("terrain.tif"), layout, plane);
  request.area_of_interest = talus::ingest::BoundingBox{400000.0, 5000000.0, 400100.0, 5000100.0};
  CHECK_THAT(ingest_error(request), ContainsSubstring(request.terrain) && ContainsSubstring("area of interest") &&
                                        ContainsSubstring("lies outside the raster"));
  request.area_of_interest = talus::ingest::BoundingBox{500050.0, 5000000.0, 500010.0, 5000100.0};
  CHECK_THAT(ingest_error(request), ContainsSubstring("minimum must be below maximum"));
}

TEST_CASE("a derived release with no cell above the threshold is refused", "[fast]") {
  const ScratchDirectory directory("ingest-errors");
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("terrain.tif"), layout, plane);
  request.detachment = write_geotiff(directory.file("same.tif"), layout, plane);
  CHECK_THAT(ingest_error(request), ContainsSubstring(*request.detachment) && ContainsSubstring("no release area"));
}

TEST_CASE("holes in a reprojected raster are found inside its footprint and filled on request", "[fast]") {
  const ScratchDirectory directory("ingest-errors");
  // 100 x 100 cells of 0.001° (about 110 m) in WGS 84 around 8° S 35° W, with
  // nodata over 0.005° x 0.005° (about 550 m square) at its centre.
  const RasterLayout lonlat_layout{-35.05, -7.95, 0.001, 100, 100, "EPSG:4326"};
  const auto hill = [](double longitude, double latitude) {
    const bool hole = std::abs(longitude + 35.0) < 0.0025 && std::abs(latitude + 8.0) < 0.0025;
    return hole ? not_a_number : 100.0 + 1000.0 * (longitude + 35.0);
  };
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("hill_lonlat.tif"), lonlat_layout, hill);
  const std::string message = ingest_error(request);
  CHECK_THAT(message, ContainsSubstring(request.terrain) && ContainsSubstring("nodata cells (holes)"));
  // The holes' box (target CRS, UTM 25 S) holds the hole's centre, 35° W 8° S,
  // and spans 4 to 7 cells of ~110 m each way.
  double min_x = 0.0, max_x = 0.0, min_y = 0.0, max_y = 0.0;
  const std::size_t box = message.find("within x ");
  REQUIRE(box != std::string::npos);
  REQUIRE(std::sscanf(message.c_str() + box, "within x %lf to %lf m, y %lf to %lf m", &min_x, &max_x, &min_y,
                      &max_y) == 4);
  const auto centre = talus::test::transform_point("EPSG:4326", "EPSG:32725", -35.0, -8.0);
  CHECK((min_x < centre[0] && centre[0] < max_x && min_y < centre[1] && centre[1] < max_y));
  CHECK((max_x - min_x > 440.0 && max_x - min_x < 770.0));
  CHECK((max_y - min_y > 440.0 && max_y - min_y < 770.0));

  request.fill_nodata = true;
  const TerrainInputs inputs = talus::ingest::ingest_terrain(request);
  CHECK(inputs.filled_cell_count >= 16);  // the hole, ~5 x 5 cells, less what bilinear weights bridge
  CHECK(inputs.filled_cell_count <= 49);
  // After filling, nodata is left only on the grid's rim, outside the rotated footprint.
  const auto& grid = inputs.terrain;
  for (int row = 2; row < grid.height - 2; ++row) {
    for (int column = 2; column < grid.width - 2; ++column) CHECK(grid.is_valid(column, row));
  }
}

TEST_CASE("a DTM whose elevations are declared in feet is refused naming the file and the unit", "[fast]") {
  const ScratchDirectory directory("ingest-units");
  const std::string terrain = write_geotiff(directory.file("terrain_ft.tif"), layout, plane);
  {
    GDALAllRegister();
    GDALDataset* dataset = static_cast<GDALDataset*>(GDALOpen(terrain.c_str(), GA_Update));
    REQUIRE(dataset != nullptr);
    dataset->GetRasterBand(1)->SetUnitType("ft");
    GDALClose(dataset);
  }
  IngestRequest request;
  request.terrain = terrain;
  const std::string message = ingest_error(request);
  CHECK_THAT(message, ContainsSubstring("terrain_ft.tif") && ContainsSubstring("'ft'") && ContainsSubstring("metres"));

  const std::string in_metres = write_geotiff(directory.file("terrain_m.tif"), layout, plane);
  {
    GDALDataset* dataset = static_cast<GDALDataset*>(GDALOpen(in_metres.c_str(), GA_Update));
    dataset->GetRasterBand(1)->SetUnitType("metre");
    GDALClose(dataset);
  }
  request.terrain = in_metres;
  CHECK_NOTHROW(talus::ingest::ingest_terrain(request));
}

TEST_CASE("a self-intersecting release polygon is refused naming the file and the feature", "[fast]") {
  const ScratchDirectory directory("ingest-errors");
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("terrain.tif"), layout, plane);
  // A bow tie: its edges cross at (500040, 5000040).
  const std::vector<std::array<double, 2>> bow_tie{
      {500020.0, 5000020.0}, {500060.0, 5000060.0}, {500060.0, 5000020.0}, {500020.0, 5000060.0}, {500020.0, 5000020.0}};
  request.release_polygon = write_polygon(directory.file("bow_tie.gpkg"), "GPKG", utm_33_north, bow_tie);
  CHECK_THAT(ingest_error(request), ContainsSubstring(*request.release_polygon) && ContainsSubstring("feature 1") &&
                                        ContainsSubstring("not a valid polygon"));
  // The same corners in order make a valid square, accepted.
  request.release_polygon = write_polygon(directory.file("square.gpkg"), "GPKG", utm_33_north,
                                          talus::test::rectangle(500020.0, 5000020.0, 500060.0, 5000060.0));
  CHECK_NOTHROW(talus::ingest::ingest_terrain(request));
}

TEST_CASE("a water level above every terrain cell is refused with the highest elevation", "[fast]") {
  const ScratchDirectory directory("ingest-errors");
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("terrain.tif"), layout, plane);
  // The plane's highest cell centre: x 500099, y 5000079 m, 100 + 0.5 * 99 + 0.2 * 79 = 165.3 m.
  request.water.emplace().level = 165.4;  // m
  CHECK_THAT(ingest_error(request), ContainsSubstring(request.terrain) && ContainsSubstring("above every cell") &&
                                        ContainsSubstring("165.300 m"));
  request.water->level = 165.2;  // m: one cell stays dry
  const TerrainInputs inputs = talus::ingest::ingest_terrain(request);
  std::size_t wet = 0;
  for (const auto cell : inputs.water_mask) wet += cell;
  CHECK(wet == 1999);
}
