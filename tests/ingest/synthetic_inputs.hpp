// Writers of small synthetic ingest inputs for the tests: GeoTIFF rasters
// whose cells are a function of the map coordinates of their centres, and
// polygon files (GeoPackage, GeoJSON, Shapefile) with one rectangle. The GDAL
// calls live in synthetic_inputs.cpp; this header uses standard types only.
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace talus::test {

// A north-up raster: upper-left corner, cell size (m or degrees, the CRS's
// unit), size, CRS (anything SetFromUserInput takes; empty: none written).
struct RasterLayout {
  double origin_x = 0.0;
  double origin_y = 0.0;
  double cell_size = 1.0;
  int width = 0;
  int height = 0;
  std::string crs;
};

// Value of a cell from its centre's map coordinates; NaN means nodata.
using CellFunction = std::function<double(double x, double y)>;

// Writes a Float32 GeoTIFF (nodata -9999 when `nodata`) and returns `path`.
std::string write_geotiff(const std::string& path, const RasterLayout& layout, const CellFunction& value,
                          bool nodata = true);

// Writes the polygon with the outer ring `corners` (closed automatically) to
// `path` with the OGR driver `driver` ("GPKG", "GeoJSON", "ESRI Shapefile");
// `crs` empty: the layer has no CRS.
std::string write_polygon(const std::string& path, const std::string& driver, const std::string& crs,
                          const std::vector<std::array<double, 2>>& corners);

// The rectangle [min_x, max_x] × [min_y, max_y] as a ring.
std::vector<std::array<double, 2>> rectangle(double min_x, double min_y, double max_x, double max_y);

// (x, y) in CRS `from` transformed to CRS `to` (traditional x = east order).
std::array<double, 2> transform_point(const std::string& from, const std::string& to, double x, double y);

// `value` (a function of coordinates in `value_crs`) as a function of
// coordinates in `raster_crs`, for writing a raster in another CRS.
CellFunction in_other_crs(const std::string& raster_crs, const std::string& value_crs, CellFunction value);

}  // namespace talus::test
