// What a terrain raster (DEM/DTM) file holds, read with GDAL without loading
// it into the engine: size, georeferencing, CRS, nodata. `talus validate`
// uses this to check terrain inputs before a run. GDAL stays inside
// raster_probe.cpp; this header needs nothing beyond the standard library.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace talus::ingest {

// Any failure to read a raster input. The message always names the file.
class IngestError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// GDAL's affine geotransform: map x = origin_x + column * cell_width +
// row * row_rotation, map y = origin_y + column * column_rotation +
// row * cell_height, where (column, row) are cell-corner coordinates. Values
// are in CRS units (metres for a metric projected CRS).
struct GeoTransform {
  double origin_x = 0.0;         // map x of the upper-left corner of the raster
  double origin_y = 0.0;         // map y of the upper-left corner of the raster
  double cell_width = 0.0;       // x step per column (GDAL coefficient 1)
  double row_rotation = 0.0;     // x step per row (coefficient 2), 0 for north-up
  double column_rotation = 0.0;  // y step per column (coefficient 4), 0 for north-up
  double cell_height = 0.0;      // y step per row (coefficient 5), negative for north-up

  bool is_north_up() const { return row_rotation == 0.0 && column_rotation == 0.0; }
};

struct RasterInfo {
  std::string path;
  std::string driver;  // GDAL short driver name, e.g. "GTiff", "AAIGrid"
  int width = 0;       // columns
  int height = 0;      // rows
  int band_count = 0;
  GeoTransform geotransform;

  std::string crs_wkt;   // WKT2 (2019), one line
  std::string crs_name;  // e.g. "UTM Zone 25, Southern Hemisphere"
  bool is_projected = false;
  bool is_geographic = false;
  // Unit of the projected CRS's axes; empty and 0 for a geographic CRS.
  std::string linear_unit_name;       // e.g. "metre", "US survey foot"
  double metres_per_linear_unit = 0.0;

  // Band 1. A cell is nodata when it equals the nodata value (compared in the
  // band's own data type) or is NaN.
  std::optional<double> nodata_value;
  std::int64_t nodata_cell_count = 0;
  std::optional<double> minimum_value;  // over valid cells; empty if none is valid
  std::string value_unit;               // band 1's declared unit ("m", "ft", ...); empty if undeclared
  std::optional<double> maximum_value;
};

// Opens `path` with GDAL and reads band 1 once (to count nodata cells and
// find the value range). Throws IngestError naming the file when it does not
// exist, GDAL cannot open it as a raster or read its cells (corrupt or
// truncated), it has no band, no geotransform, or no CRS.
RasterInfo probe_raster(const std::string& path);

}  // namespace talus::ingest
