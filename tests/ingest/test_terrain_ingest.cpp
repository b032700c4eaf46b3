// ingest_terrain on inputs whose answers are known analytically: planes, a
// wedge between two planes, a cone and a V-valley written here as GeoTIFFs
// (with release polygons in GeoPackage, GeoJSON and Shapefile), a DTM in
// geographic coordinates reprojected to UTM, and the real coastal DTM of
// Olinda with its shoreline. Tolerances are stated beside each check.
#include "ingest/terrain_ingest.hpp"
#include "support/scratch_directory.hpp"
#include "synthetic_inputs.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cmath>
#include <numbers>

using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using talus::ingest::IngestRequest;
using talus::ingest::TerrainInputs;
using talus::test::RasterLayout;
using talus::test::ScratchDirectory;
using talus::test::write_geotiff;
using talus::test::write_polygon;

namespace {

const std::string utm_33_north = "EPSG:32633";
// 200 x 150 cells of 2 m: x 500000 to 500400 m, y 5000000 to 5000300 m.
const RasterLayout slope_layout{500000.0, 5000300.0, 2.0, 200, 150, utm_33_north};

// Local coordinates of the slope rasters, m: u east of the west edge, v north of the south edge.
double u_of(double x) { return x - 500000.0; }
double v_of(double y) { return y - 5000000.0; }

double terrain_plane(double x, double y) { return 100.0 + 0.5 * u_of(x) + 0.1 * v_of(y); }
double detachment_plane(double x, double y) { return 90.0 + 0.4 * u_of(x) + 0.05 * v_of(y); }

std::string polygon_file_name(const std::string& driver) {
  if (driver == "GPKG") return "release.gpkg";
  if (driver == "GeoJSON") return "release.geojson";
  return "release.shp";
}

}  // namespace

TEST_CASE("the wedge between two planes inside a rectangular release polygon has the analytic volume", "[fast]") {
  const ScratchDirectory directory("ingest");
  const std::string driver = GENERATE(std::string("GPKG"), std::string("GeoJSON"), std::string("ESRI Shapefile"));
  INFO("polygon driver " << driver);
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("terrain.tif"), slope_layout, terrain_plane);
  request.detachment = write_geotiff(directory.file("detachment.tif"), slope_layout, detachment_plane);
  // Rectangle u 50.7 to 250.7 m, v 40.3 to 200.3 m: edges between cell centres.
  request.release_polygon = write_polygon(directory.file(polygon_file_name(driver)), driver, utm_33_north,
                                          talus::test::rectangle(500050.7, 5000040.3, 500250.7, 5000200.3));
  const TerrainInputs inputs = talus::ingest::ingest_terrain(request);

  // Same CRS: the terrain's own grid, cell values exact (Float32 storage: 1e-4 m).
  CHECK(inputs.terrain.width == 200);
  CHECK(inputs.terrain.height == 150);
  CHECK(inputs.terrain.dx == 2.0);
  CHECK_THAT(inputs.terrain.elevation(10, 20), WithinAbs(terrain_plane(500021.0, 5000259.0), 1e-4));
  CHECK_THAT(inputs.crs_name, ContainsSubstring("UTM zone 33N"));

  // Thickness t = 10 + 0.1 u + 0.05 v is linear, so its integral over the
  // rectangle (200 m x 160 m) is area × t(centroid u 150.7, v 120.3).
  const double area = 200.0 * 160.0;                              // m²
  const double analytic_volume = area * (10.0 + 0.1 * 150.7 + 0.05 * 120.3);  // 994720 m³
  REQUIRE(inputs.release.has_value());
  CHECK(inputs.release->cell_count == 8000);  // 100 x 80 cell centres inside
  CHECK_THAT(inputs.release->area, WithinRel(area, 1e-12));
  CHECK_THAT(inputs.release->volume, WithinRel(analytic_volume, 0.005));
  // Exactly, the cell-centre rule takes centres u 51 ... 249, v 41 ... 199
  // (centroid u 150, v 120): 8000 cells × 4 m² × 31 m = 992000 m³ (-0.27 %).
  CHECK_THAT(inputs.release->volume, WithinRel(992000.0, 1e-6));
  CHECK_THAT(inputs.release->minimum_thickness, WithinAbs(10.0 + 0.1 * 51.0 + 0.05 * 41.0, 1e-3));
  CHECK_THAT(inputs.release->maximum_thickness, WithinAbs(10.0 + 0.1 * 249.0 + 0.05 * 199.0, 1e-3));
  CHECK_THAT(inputs.release->mean_thickness, WithinRel(inputs.release->volume / area, 1e-12));
}

TEST_CASE("a release derived by threshold is the wedge where the detachment dips below the terrain", "[fast]") {
  const ScratchDirectory directory("ingest");
  // Terrain 100 + 0.5 u, detachment 80 + 0.6 u: thickness 20 - 0.1 u, zero at
  // u = 200 m. The wedge across the raster's 300 m: 300 × ½ × 20 × 200 m³.
  const auto terrain = [](double x, double) { return 100.0 + 0.5 * u_of(x); };
  const auto detachment = [](double x, double) { return 80.0 + 0.6 * u_of(x); };
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("terrain.tif"), slope_layout, terrain);
  request.detachment = write_geotiff(directory.file("detachment.tif"), slope_layout, detachment);
  request.release_threshold = 0.15;  // m: release where u < 198.5 m
  const TerrainInputs inputs = talus::ingest::ingest_terrain(request);

  const double wedge_volume = 300.0 * 0.5 * 20.0 * 200.0;  // 600000 m³
  REQUIRE(inputs.release.has_value());
  CHECK(inputs.release->cell_count == 99 * 150);  // columns with centre u = 1 ... 197 m
  CHECK_THAT(inputs.release->volume, WithinRel(wedge_volume, 0.005));
  CHECK(inputs.release_mask[inputs.terrain.index(98, 0)] == 1);
  CHECK(inputs.release_mask[inputs.terrain.index(99, 0)] == 0);
}

TEST_CASE("a cone over a flat detachment holds the cone's volume", "[fast]") {
  const ScratchDirectory directory("ingest");
  // Cone of radius 100 m and height 50 m centred at u 200, v 150: π R² H / 3.
  const auto cone = [](double x, double y) {
    const double radius = std::hypot(u_of(x) - 200.0, v_of(y) - 150.0);
    return 10.0 + std::max(0.0, 50.0 - 0.5 * radius);
  };
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("cone.tif"), slope_layout, cone);
  request.detachment = write_geotiff(directory.file("base.tif"), slope_layout, [](double, double) { return 10.0; });
  request.release_threshold = 0.0;
  const TerrainInputs inputs = talus::ingest::ingest_terrain(request);
  const double cone_volume = std::numbers::pi * 100.0 * 100.0 * 50.0 / 3.0;  // 523599 m³
  REQUIRE(inputs.release.has_value());
  CHECK_THAT(inputs.release->volume, WithinRel(cone_volume, 0.005));
  CHECK_THAT(inputs.release->maximum_thickness, WithinAbs(50.0, 1.0));  // apex between cell centres: within 1 m
}

TEST_CASE("a detachment in another CRS is reprojected onto the terrain's grid", "[fast]") {
  const ScratchDirectory directory("ingest");
  // The detachment plane written in WGS 84 longitude/latitude around the slope
  // (0.00002° ≈ 1.5-2.2 m cells), its values computed from UTM coordinates.
  const std::string wgs84 = "EPSG:4326";
  const auto corner = talus::test::transform_point(utm_33_north, wgs84, 499990.0, 5000310.0);
  const RasterLayout lonlat_layout{corner[0], corner[1], 0.00002, 300, 170, wgs84};
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("terrain.tif"), slope_layout, terrain_plane);
  request.detachment = write_geotiff(directory.file("detachment_lonlat.tif"), lonlat_layout,
                                     talus::test::in_other_crs(wgs84, utm_33_north, detachment_plane));
  request.release_polygon = write_polygon(directory.file("release.gpkg"), "GPKG", utm_33_north,
                                          talus::test::rectangle(500050.7, 5000040.3, 500250.7, 5000200.3));
  const TerrainInputs inputs = talus::ingest::ingest_terrain(request);
  REQUIRE(inputs.detachment.has_value());
  // Bilinear resampling of a plane is exact up to Float32 storage (~1e-5 m).
  CHECK_THAT(inputs.detachment->elevation(100, 75), WithinAbs(detachment_plane(500201.0, 5000149.0), 1e-3));
  CHECK_THAT(inputs.release->volume, WithinRel(200.0 * 160.0 * (10.0 + 0.1 * 150.7 + 0.05 * 120.3), 0.005));
}

TEST_CASE("an area of interest clips the grid to whole cells", "[fast]") {
  const ScratchDirectory directory("ingest");
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("terrain.tif"), slope_layout, terrain_plane);
  // x 500101 to 500199 m, y 5000050.5 to 5000149 m: cells x 500100-500200, y 5000050-5000150.
  request.area_of_interest = talus::ingest::BoundingBox{500101.0, 5000050.5, 500199.0, 5000149.0};
  const TerrainInputs inputs = talus::ingest::ingest_terrain(request);
  CHECK(inputs.terrain.origin_x == 500100.0);
  CHECK(inputs.terrain.origin_y == 5000150.0);
  CHECK(inputs.terrain.width == 50);
  CHECK(inputs.terrain.height == 50);
  CHECK(inputs.terrain.valid_cell_count() == 2500);
  CHECK_THAT(inputs.terrain.elevation(0, 0), WithinAbs(terrain_plane(500101.0, 5000149.0), 1e-4));
  CHECK_THAT(inputs.terrain.elevation(49, 49), WithinAbs(terrain_plane(500199.0, 5000051.0), 1e-4));
}

TEST_CASE("a DTM in geographic coordinates is reprojected to its UTM zone and keeps distances", "[fast]") {
  const ScratchDirectory directory("ingest");
  // V-valley along the parallel 8° S: elevation 1000 m per degree of latitude
  // away from it, on 0.001° cells over longitude -35.1 to -34.9 (UTM zone 25 S).
  const RasterLayout lonlat_layout{-35.1, -7.9, 0.001, 200, 200, "EPSG:4326"};
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("valley_lonlat.tif"), lonlat_layout,
                                  [](double, double latitude) { return 1000.0 * std::abs(latitude + 8.0); });
  const TerrainInputs inputs = talus::ingest::ingest_terrain(request);
  CHECK_THAT(inputs.crs_name, ContainsSubstring("UTM zone 25S"));
  CHECK_THAT(inputs.terrain.dx, WithinRel(110.6, 0.02));  // 0.001° ≈ 110.6 m

  // The 50 m contours lie 0.05° north and south of the floor: 0.1° of meridian
  // apart, 11059.58 m on WGS 84 at 8° S (111132.954 − 559.822 cos 2φ + 1.175
  // cos 4φ m per degree), times the UTM scale factor 0.9996 (1 + (Δλ cos φ)²/2)
  // at 2° from the central meridian (1.000197). Found along the middle column
  // by linear interpolation between cell centres.
  const int column = inputs.terrain.width / 2;
  std::vector<double> crossings;
  for (int row = 0; row + 1 < inputs.terrain.height; ++row) {
    const double upper = inputs.terrain.elevation(column, row) - 50.0;
    const double lower = inputs.terrain.elevation(column, row + 1) - 50.0;
    if (std::isnan(upper) || std::isnan(lower) || (upper > 0.0) == (lower > 0.0)) continue;
    const double fraction = upper / (upper - lower);
    crossings.push_back(inputs.terrain.cell_centre_y(row) - fraction * inputs.terrain.dy);
  }
  REQUIRE(crossings.size() == 2);
  const double latitude = -8.0 * std::numbers::pi / 180.0;
  const double longitude_offset = 2.0 * std::numbers::pi / 180.0;
  const double scale_factor = 0.9996 * (1.0 + std::pow(longitude_offset * std::cos(latitude), 2) / 2.0);
  const double meridian_arc = 0.1 * (111132.954 - 559.822 * std::cos(2 * latitude) + 1.175 * std::cos(4 * latitude));
  CHECK_THAT(crossings[0] - crossings[1], WithinRel(meridian_arc * scale_factor, 0.001));
}

TEST_CASE("the Olinda DTM ingests on its own grid and its shoreline at 0 m faces the sea to the east", "[fast]") {
  IngestRequest request;
  request.terrain = std::string(TALUS_TEST_DATA_DIR) + "/olinda_dem_utm25s.tif";
  request.water.emplace().level = 0.0;  // m
  const TerrainInputs inputs = talus::ingest::ingest_terrain(request);
  const auto& grid = inputs.terrain;
  CHECK(grid.width == 111);
  CHECK(grid.height == 111);
  CHECK_THAT(grid.dx, WithinAbs(89.994067349451157, 1e-9));
  CHECK_THAT(grid.origin_x, WithinAbs(288776.250000803, 1e-6));
  CHECK(grid.valid_cell_count() == 12321);
  // On its own grid the cells are copied, not resampled: the first two cells
  // of row 0 are 38 and 49 m (gdal_translate -of AAIGrid).
  CHECK(grid.elevation(0, 0) == 38.0);
  CHECK(grid.elevation(1, 0) == 49.0);

  // Shoreline cells: wet (elevation <= 0 m) with a dry 4-neighbour.
  std::int64_t wet = 0, shoreline = 0;
  double wet_x = 0.0, dry_x = 0.0;
  for (int row = 0; row < grid.height; ++row) {
    for (int column = 0; column < grid.width; ++column) {
      const bool is_wet = inputs.water_mask[grid.index(column, row)] != 0;
      CHECK(is_wet == (grid.elevation(column, row) <= 0.0));
      (is_wet ? wet_x : dry_x) += grid.cell_centre_x(column);
      if (!is_wet) continue;
      ++wet;
      const int neighbours[4][2] = {{column - 1, row}, {column + 1, row}, {column, row - 1}, {column, row + 1}};
      for (const auto& [c, r] : neighbours) {
        if (grid.contains_cell(c, r) && inputs.water_mask[grid.index(c, r)] == 0) {
          ++shoreline;
          break;
        }
      }
    }
  }
  const std::int64_t dry = 12321 - wet;
  CHECK(wet == 2055);  // cells <= 0 m, counted in the AAIGrid export with awk
  CHECK(shoreline > 20);  // a coastline across the tile, not a few puddles
  // The sea is east: the mean x of wet cells lies east of the mean x of dry cells.
  CHECK(wet_x / wet > dry_x / dry + 1000.0);
  // The westernmost column is all land, the easternmost mostly sea.
  std::int64_t west_wet = 0, east_wet = 0;
  for (int row = 0; row < grid.height; ++row) {
    west_wet += inputs.water_mask[grid.index(0, row)];
    east_wet += inputs.water_mask[grid.index(grid.width - 1, row)];
  }
  CHECK(west_wet == 0);
  CHECK(east_wet > grid.height / 2);
}

TEST_CASE("a water body can be limited by a polygon and lie over a bathymetry raster", "[fast]") {
  const ScratchDirectory directory("ingest");
  // Terrain rises east at 0.5 (0 m at u = 100 m); the bathymetry lowers the bed
  // by 5 m. Level 10 m: wet where bed <= 10 m, i.e. u <= 30 m over the
  // bathymetry, but only inside the polygon u < 100 m (v < 150 m).
  const auto terrain = [](double x, double) { return 0.5 * (u_of(x) - 100.0) + 50.0; };
  IngestRequest request;
  request.terrain = write_geotiff(directory.file("terrain.tif"), slope_layout, terrain);
  talus::ingest::WaterRequest water;
  water.level = 10.0;  // m
  water.bathymetry = write_geotiff(directory.file("bathymetry.tif"), slope_layout,
                                   [&](double x, double y) { return terrain(x, y) - 5.0; });
  water.mask_polygon = write_polygon(directory.file("lake.geojson"), "GeoJSON", utm_33_north,
                                     talus::test::rectangle(499000.0, 4999000.0, 500100.0, 5000150.0));
  request.water = water;
  const TerrainInputs inputs = talus::ingest::ingest_terrain(request);
  // Bed 0.5 u - 5 <= 10 m for u <= 30 m: columns 0-14; polygon: rows 75-149.
  std::int64_t wet = 0;
  for (const auto cell : inputs.water_mask) wet += cell;
  CHECK(wet == 15 * 75);
  CHECK(inputs.water_mask[inputs.terrain.index(14, 149)] == 1);
  CHECK(inputs.water_mask[inputs.terrain.index(15, 149)] == 0);
  CHECK(inputs.water_mask[inputs.terrain.index(0, 74)] == 0);
  CHECK_THAT(inputs.water_bed->elevation(0, 0), WithinAbs(terrain(500001.0, 0.0) - 5.0, 1e-4));
}

TEST_CASE("UTM zones follow longitude and hemisphere", "[fast]") {
  CHECK(talus::ingest::utm_epsg_code(-34.85, -8.0) == 32725);  // Olinda
  CHECK(talus::ingest::utm_epsg_code(15.0, 47.0) == 32633);
  CHECK(talus::ingest::utm_epsg_code(-180.0, 10.0) == 32601);
  CHECK(talus::ingest::utm_epsg_code(179.99, -10.0) == 32760);
  CHECK(talus::ingest::utm_epsg_code(0.0, 0.0) == 32631);
}
