// probe_raster against a real DTM with known metadata (tests/data) and
// against small rasters written here: ESRI ASCII grids (with and without a
// .prj CRS file) whose every cell is known, and broken copies of the real
// GeoTIFF. Every refusal must name the file.
#include "ingest/raster_probe.hpp"
#include "support/scratch_directory.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <filesystem>
#include <fstream>
#include <functional>
#include <utility>

using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using talus::ingest::IngestError;
using talus::ingest::probe_raster;
using talus::ingest::RasterInfo;
using talus::test::ScratchDirectory;

namespace {

const std::string olinda_path = std::string(TALUS_TEST_DATA_DIR) + "/olinda_dem_utm25s.tif";

// ESRI WKT of WGS 84 / UTM zone 25 S (EPSG:32725), as a .prj file holds it.
const std::string utm_25_south_prj =
    "PROJCS[\"WGS_1984_UTM_Zone_25S\",GEOGCS[\"GCS_WGS_1984\",DATUM[\"D_WGS_1984\","
    "SPHEROID[\"WGS_1984\",6378137.0,298.257223563]],PRIMEM[\"Greenwich\",0.0],"
    "UNIT[\"Degree\",0.0174532925199433]],PROJECTION[\"Transverse_Mercator\"],"
    "PARAMETER[\"False_Easting\",500000.0],PARAMETER[\"False_Northing\",10000000.0],"
    "PARAMETER[\"Central_Meridian\",-33.0],PARAMETER[\"Scale_Factor\",0.9996],"
    "PARAMETER[\"Latitude_Of_Origin\",0.0],UNIT[\"Meter\",1.0]]";

const std::string wgs84_geographic_prj =
    "GEOGCS[\"GCS_WGS_1984\",DATUM[\"D_WGS_1984\",SPHEROID[\"WGS_1984\",6378137.0,298.257223563]],"
    "PRIMEM[\"Greenwich\",0.0],UNIT[\"Degree\",0.0174532925199433]]";

// 4 columns x 3 rows of 10 m cells (Float32, as one value has a decimal
// point), lower-left corner (500000 m, 9000000 m): 3 of its 12 cells are
// nodata; valid values range 1.5 to 11.25.
std::string grid_with_nodata(const std::string& nodata = "-9999") {
  return "ncols 4\nnrows 3\nxllcorner 500000\nyllcorner 9000000\ncellsize 10\nNODATA_value " +
         nodata + "\n1.5 2 " + nodata + " 4\n5 " + nodata + " 7 8\n9 10 11.25 " + nodata + "\n";
}

std::string ingest_error_message(const std::string& path) {
  try {
    probe_raster(path);
  } catch (const IngestError& error) {
    return error.what();
  }
  FAIL("no IngestError thrown for " << path);
  return {};
}

// Copy of the Olinda GeoTIFF cut to its first `size` bytes.
std::string truncated_olinda_copy(const ScratchDirectory& directory, std::uintmax_t size) {
  const std::string path = directory.file("olinda_cut_" + std::to_string(size) + ".tif");
  std::filesystem::copy_file(olinda_path, path);
  std::filesystem::permissions(path, std::filesystem::perms::owner_write, std::filesystem::perm_options::add);
  std::filesystem::resize_file(path, size);
  return path;
}

}  // namespace

TEST_CASE("the Olinda DTM probes as 111 x 111 cells of ~90 m in UTM zone 25 S", "[fast]") {
  const RasterInfo info = probe_raster(olinda_path);
  CHECK(info.driver == "GTiff");
  CHECK(info.width == 111);
  CHECK(info.height == 111);
  CHECK(info.band_count == 1);

  // Geotransform as stored in the file (gdalinfo), to 1e-6 m; the nominal
  // 90 m cell is 89.994067349 m, within 0.006 m of 90.
  CHECK(info.geotransform.is_north_up());
  CHECK_THAT(info.geotransform.cell_width, WithinAbs(89.994067349451157, 1e-6));
  CHECK_THAT(info.geotransform.cell_height, WithinAbs(-89.994067349451157, 1e-6));
  CHECK_THAT(info.geotransform.cell_width, WithinAbs(90.0, 0.006));
  CHECK_THAT(info.geotransform.origin_x, WithinAbs(288776.250000803, 1e-6));
  CHECK_THAT(info.geotransform.origin_y, WithinAbs(9120760.750028737, 1e-6));

  CHECK(info.is_projected);
  CHECK_FALSE(info.is_geographic);
  CHECK(info.crs_name == "UTM Zone 25, Southern Hemisphere");
  CHECK_THAT(info.crs_wkt, ContainsSubstring("UTM Zone 25, Southern Hemisphere") &&
                               ContainsSubstring("GRS80") &&
                               ContainsSubstring("\"Longitude of natural origin\",-33") &&
                               ContainsSubstring("\"False northing\",10000000"));
  CHECK(info.linear_unit_name == "metre");
  CHECK(info.metres_per_linear_unit == 1.0);

  // No nodata value; elevations -1 m (sea) to 88 m (gdalinfo -stats).
  CHECK_FALSE(info.nodata_value.has_value());
  CHECK(info.nodata_cell_count == 0);
  REQUIRE(info.minimum_value.has_value());
  REQUIRE(info.maximum_value.has_value());
  CHECK_THAT(*info.minimum_value, WithinAbs(-1.0, 1e-6));
  CHECK_THAT(*info.maximum_value, WithinAbs(88.0, 1e-6));
}

TEST_CASE("nodata cells of a grid are counted and left out of the value range", "[fast]") {
  const ScratchDirectory directory("raster-probe");
  // -9999 and the lowest float (a common GeoTIFF nodata, which must match
  // the Float32 cells exactly although it is stored as a double).
  const auto [nodata_text, nodata] =
      GENERATE(std::pair<std::string, double>{"-9999", -9999.0},
               std::pair<std::string, double>{"-3.4028234663852886e+38", -3.4028234663852886e+38});
  INFO("nodata " << nodata_text);
  const std::string path = directory.write("slope.asc", grid_with_nodata(nodata_text));
  directory.write("slope.prj", utm_25_south_prj);

  const RasterInfo info = probe_raster(path);
  CHECK(info.driver == "AAIGrid");
  CHECK(info.width == 4);
  CHECK(info.height == 3);
  REQUIRE(info.nodata_value.has_value());
  CHECK(*info.nodata_value == nodata);
  CHECK(info.nodata_cell_count == 3);
  CHECK_THAT(*info.minimum_value, WithinAbs(1.5, 1e-6));
  CHECK_THAT(*info.maximum_value, WithinAbs(11.25, 1e-6));
  // Upper-left corner = lower-left corner + 3 rows of 10 m.
  CHECK_THAT(info.geotransform.origin_x, WithinAbs(500000.0, 1e-9));
  CHECK_THAT(info.geotransform.origin_y, WithinAbs(9000030.0, 1e-9));
  CHECK_THAT(info.geotransform.cell_width, WithinAbs(10.0, 1e-12));
  CHECK_THAT(info.geotransform.cell_height, WithinAbs(-10.0, 1e-12));
  CHECK(info.is_projected);
  CHECK_THAT(info.crs_wkt, ContainsSubstring("UTM zone 25S"));
  CHECK(info.metres_per_linear_unit == 1.0);
}

TEST_CASE("integer grids count nodata too", "[fast]") {
  const ScratchDirectory directory("raster-probe");
  const std::string path = directory.write("integer.asc",
                                           "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 5\n"
                                           "NODATA_value -1\n-1 -1 3\n4 -1 6\n");
  directory.write("integer.prj", utm_25_south_prj);
  const RasterInfo info = probe_raster(path);
  CHECK(info.nodata_cell_count == 3);
  CHECK(*info.minimum_value == 3.0);
  CHECK(*info.maximum_value == 6.0);
}

TEST_CASE("a geographic CRS is reported as geographic, without a linear unit", "[fast]") {
  const ScratchDirectory directory("raster-probe");
  const std::string path = directory.write("lonlat.asc",
                                           "ncols 2\nnrows 2\nxllcorner -35\nyllcorner -8\n"
                                           "cellsize 0.001\n1 2\n3 4\n");
  directory.write("lonlat.prj", wgs84_geographic_prj);
  const RasterInfo info = probe_raster(path);
  CHECK(info.is_geographic);
  CHECK_FALSE(info.is_projected);
  CHECK(info.linear_unit_name.empty());
  CHECK_FALSE(info.nodata_value.has_value());
  CHECK(info.nodata_cell_count == 0);
}

TEST_CASE("a raster without a CRS is refused, naming the file", "[fast]") {
  const ScratchDirectory directory("raster-probe");
  const std::string path = directory.write("no_crs.asc", grid_with_nodata());  // no .prj beside it
  CHECK_THAT(ingest_error_message(path), ContainsSubstring(path) && ContainsSubstring("no coordinate reference system"));
}

TEST_CASE("a truncated GeoTIFF is refused, naming the file", "[fast]") {
  const ScratchDirectory directory("raster-probe");
  // 49922 bytes in full, its directory (header) at byte 8. Cut inside the
  // cell data, it still opens but its cells cannot be read; cut inside the
  // header, it does not open.
  const std::string cut_in_data = truncated_olinda_copy(directory, 25000);
  CHECK_THAT(ingest_error_message(cut_in_data),
             ContainsSubstring(cut_in_data) && ContainsSubstring("cells of band 1 cannot be read") &&
                 ContainsSubstring("truncated"));
  const std::string cut_in_header = truncated_olinda_copy(directory, 100);
  CHECK_THAT(ingest_error_message(cut_in_header),
             ContainsSubstring(cut_in_header) && ContainsSubstring("not a raster GDAL can open"));
}

TEST_CASE("missing files and non-rasters are refused, naming the file", "[fast]") {
  const ScratchDirectory directory("raster-probe");
  const std::string missing = directory.file("absent.tif");
  CHECK_THAT(ingest_error_message(missing), ContainsSubstring(missing) && ContainsSubstring("no such file"));
  const std::string text = directory.write("notes.tif", "this is not a GeoTIFF\n");
  CHECK_THAT(ingest_error_message(text), ContainsSubstring(text) && ContainsSubstring("not a raster GDAL can open"));
}
