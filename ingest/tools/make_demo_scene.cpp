// Generator of the demo scene's inputs shipped in configs/demo/ (run it again
// to reproduce them; the files are committed so the demo needs no build of
// this tool):
//
//   cmake --build build --target talus_make_demo_scene
//   build/talus_make_demo_scene configs/demo
//
// A synthetic fjord side in the manner of Åknes (paper section 3), in
// WGS 84 / UTM zone 32N (EPSG:32632), 10 m cells, 200 x 110 cells (2 km east
// by 1.1 km north), Float32 GeoTIFFs (DEFLATE):
//   terrain.tif     a 35° slope (tan = 0.70) facing east from 875 m down to
//                   the shoreline (0 m) at 1250 m, a shallow channel (25 m
//                   deep, 130 m wide) down its middle, gentle undulations
//                   (6 m); under water a 37° slope to the fjord floor at
//                   -150 m, which rises again towards the far shore (east).
//   detachment.tif  the terrain, except under the unstable mass: from 100 m
//                   to 800 m east and 390 m to 710 m north it lies up to 100 m
//                   below the terrain (deepest at the head scarp, daylighting
//                   at the toe: a 29° sliding plane), thinning to the flanks
//                   as 1 - (distance from the axis / 160 m)^4.
//                   Volume about 9 million m³ (Åknes: 5 to 8 million).
//   release.geojson the release polygon: that rectangle.
// The water body (still, at 0 m) is declared in configs/demo.toml.
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

constexpr int epsg = 32632;
constexpr double cell = 10.0;                       // m
constexpr int columns = 200, rows = 110;
constexpr double west = 380000.0, north = 6921100.0;  // m, UTM 32N: the grid's north-west corner
constexpr double south = north - rows * cell;
constexpr double pi = 3.14159265358979323846;

// The release block in local metres (east of the west edge, north of the south edge).
constexpr double release_east_min = 100.0, release_east_max = 800.0;
constexpr double release_north_min = 390.0, release_north_max = 710.0;
constexpr double release_depth = 100.0;  // m, at the head scarp, on the block's axis

constexpr double shoreline = 1250.0;  // m east of the west edge

// Terrain elevation (m) at local coordinates u (east) and v (north), m.
double terrain(double u, double v) {
  if (u < shoreline) {
    const double fade = std::min(1.0, (shoreline - u) / 200.0);  // the shoreline stays straight
    const double channel = 25.0 * std::exp(-std::pow((v - 550.0) / 130.0, 2)) * fade;
    const double undulation = 6.0 * std::sin(2.0 * pi * u / 230.0) * std::cos(2.0 * pi * v / 310.0) * fade;
    return 0.70 * (shoreline - u) - channel + undulation;
  }
  const double floor_start = shoreline + 200.0;
  if (u < floor_start) return -0.75 * (u - shoreline);  // down to -150 m
  return -150.0 + 0.35 * std::max(0.0, u - 1600.0);  // the fjord floor, rising to the far shore
}

bool in_release(double u, double v) {
  return u >= release_east_min && u <= release_east_max && v >= release_north_min && v <= release_north_max;
}

// Detachment elevation (m): the terrain less the release thickness.
double detachment(double u, double v) {
  if (!in_release(u, v)) return terrain(u, v);
  const double along = (release_east_max - u) / (release_east_max - release_east_min);        // 1 at the head, 0 at the toe
  const double across = (v - 0.5 * (release_north_min + release_north_max)) / (0.5 * (release_north_max - release_north_min));
  return terrain(u, v) - release_depth * along * (1.0 - std::pow(across, 4));
}

void write_raster(const std::filesystem::path& path, double (*elevation)(double, double)) {
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  char** options = nullptr;
  options = CSLSetNameValue(options, "COMPRESS", "DEFLATE");
  options = CSLSetNameValue(options, "PREDICTOR", "3");
  GDALDatasetUniquePtr dataset(driver->Create(path.c_str(), columns, rows, 1, GDT_Float32, options));
  CSLDestroy(options);
  if (!dataset) throw std::runtime_error("cannot create " + path.string());
  double transform[6] = {west, cell, 0.0, north, 0.0, -cell};
  dataset->SetGeoTransform(transform);
  OGRSpatialReference crs;
  crs.importFromEPSG(epsg);
  dataset->SetSpatialRef(&crs);
  std::vector<float> cells(static_cast<std::size_t>(columns) * rows);
  for (int row = 0; row < rows; ++row)
    for (int column = 0; column < columns; ++column) {
      const double u = (column + 0.5) * cell, v = (rows - row - 0.5) * cell;  // cell centre
      cells[static_cast<std::size_t>(row) * columns + column] = static_cast<float>(elevation(u, v));
    }
  if (dataset->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, columns, rows, cells.data(), columns, rows, GDT_Float32, 0, 0, nullptr) !=
      CE_None)
    throw std::runtime_error("cannot write " + path.string());
}

// GeoJSON (2008 form, with a named CRS that GDAL reads) of the release rectangle.
void write_release_polygon(const std::filesystem::path& path) {
  const double x0 = west + release_east_min, x1 = west + release_east_max;
  const double y0 = south + release_north_min, y1 = south + release_north_max;
  std::ofstream out(path);
  char ring[512];
  std::snprintf(ring, sizeof ring, "[[%.1f, %.1f], [%.1f, %.1f], [%.1f, %.1f], [%.1f, %.1f], [%.1f, %.1f]]", x0, y0, x1, y0, x1, y1, x0,
                y1, x0, y0);
  out << "{\n  \"type\": \"FeatureCollection\",\n"
      << "  \"crs\": {\"type\": \"name\", \"properties\": {\"name\": \"urn:ogc:def:crs:EPSG::" << epsg << "\"}},\n"
      << "  \"features\": [{\"type\": \"Feature\", \"properties\": {\"name\": \"release\"},\n"
      << "    \"geometry\": {\"type\": \"Polygon\", \"coordinates\": [" << ring << "]}}]\n}\n";
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTPUT_DIRECTORY   (writes terrain.tif, detachment.tif, release.geojson)\n", argv[0]);
    return 2;
  }
  try {
    GDALAllRegister();
    const std::filesystem::path directory = argv[1];
    std::filesystem::create_directories(directory);
    write_raster(directory / "terrain.tif", terrain);
    write_raster(directory / "detachment.tif", detachment);
    write_release_polygon(directory / "release.geojson");
  } catch (const std::exception& error) {
    std::fprintf(stderr, "talus_make_demo_scene: %s\n", error.what());
    return 1;
  }
  return 0;
}
