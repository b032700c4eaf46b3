// probe_raster with GDAL: opens a terrain raster, reads its georeferencing
// and CRS, and scans band 1 once for nodata cells and the value range. A scan
// of every cell is what finds a truncated or corrupt file that still opens
// (the header survives, the data does not), which is the point of a probe
// run by `talus validate` before hours of simulation. GDAL's own messages are
// captured (not printed) and appended to the IngestError, which names the file.
#include "ingest/raster_probe.hpp"

#include "ingest/gdal_support.hpp"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <type_traits>
#include <vector>

namespace talus::ingest {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  detail::fail("raster file", path, reason);
}

using detail::gdal_message;

bool is_gdal_virtual_path(const std::string& path) { return path.rfind("/vsi", 0) == 0; }

GDALDatasetUniquePtr open_raster(const std::string& path) {
  if (!is_gdal_virtual_path(path)) {
    std::error_code error;
    if (!std::filesystem::exists(path, error)) fail(path, "no such file");
    if (std::filesystem::is_directory(path, error)) fail(path, "is a directory, not a raster file");
  }
  GDALDatasetUniquePtr dataset(GDALDataset::Open(
      path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY | GDAL_OF_VERBOSE_ERROR));
  if (!dataset) fail(path, "not a raster GDAL can open (corrupt, truncated or unknown format)" + gdal_message());
  if (dataset->GetRasterCount() < 1) fail(path, "has no raster band");
  return dataset;
}

GeoTransform read_geotransform(const std::string& path, GDALDataset& dataset) {
  double coefficients[6] = {};
  if (dataset.GetGeoTransform(coefficients) != CE_None) {
    fail(path, "has no geotransform (cell size and position unknown)");
  }
  GeoTransform geotransform;
  geotransform.origin_x = coefficients[0];
  geotransform.cell_width = coefficients[1];
  geotransform.row_rotation = coefficients[2];
  geotransform.origin_y = coefficients[3];
  geotransform.column_rotation = coefficients[4];
  geotransform.cell_height = coefficients[5];
  return geotransform;
}

void read_crs(const std::string& path, GDALDataset& dataset, RasterInfo& info) {
  const OGRSpatialReference* crs = dataset.GetSpatialRef();
  if (crs == nullptr || crs->IsEmpty()) fail(path, "has no coordinate reference system (CRS)");
  char* wkt = nullptr;
  const char* const options[] = {"FORMAT=WKT2_2019", "MULTILINE=NO", nullptr};
  if (crs->exportToWkt(&wkt, options) != OGRERR_NONE || wkt == nullptr) {
    CPLFree(wkt);
    fail(path, "its CRS cannot be written as WKT" + gdal_message());
  }
  info.crs_wkt = wkt;
  CPLFree(wkt);
  info.crs_name = crs->GetName() != nullptr ? crs->GetName() : "";
  info.is_projected = crs->IsProjected() != 0;
  info.is_geographic = crs->IsGeographic() != 0;
  if (info.is_projected) {
    const char* unit_name = nullptr;
    info.metres_per_linear_unit = crs->GetLinearUnits(&unit_name);
    info.linear_unit_name = unit_name != nullptr ? unit_name : "";
  }
}

// Running count of nodata cells and range of valid ones.
struct BandScan {
  std::int64_t nodata_cells = 0;
  double minimum = HUGE_VAL;
  double maximum = -HUGE_VAL;

  template <typename Value>
  void add(const std::vector<Value>& values, const std::optional<double>& nodata) {
    // A nodata value outside the band type's range matches no cell (and
    // converting it would be undefined behaviour).
    const bool has_comparable_nodata =
        nodata && !std::isnan(*nodata) &&
        std::abs(*nodata) <= static_cast<double>(std::numeric_limits<Value>::max());
    const Value nodata_as_band_type = has_comparable_nodata ? static_cast<Value>(*nodata) : Value{};
    for (const Value value : values) {
      if (std::isnan(value) || (has_comparable_nodata && value == nodata_as_band_type)) {
        ++nodata_cells;
        continue;
      }
      minimum = std::min(minimum, static_cast<double>(value));
      maximum = std::max(maximum, static_cast<double>(value));
    }
  }
};

// Reads band 1 in strips of whole rows (one block high, so each block is
// decoded once) as float for Float32 bands, so that a Float32 nodata value
// compares exactly, and as double otherwise.
template <typename Value>
BandScan scan_band(const std::string& path, GDALRasterBand& band, const std::optional<double>& nodata) {
  const int width = band.GetXSize();
  const int height = band.GetYSize();
  int block_width = 0;
  int block_height = 0;
  band.GetBlockSize(&block_width, &block_height);
  const int strip_rows = std::clamp(block_height, 1, 1024);
  const GDALDataType buffer_type = std::is_same_v<Value, float> ? GDT_Float32 : GDT_Float64;
  std::vector<Value> strip;
  BandScan scan;
  for (int first_row = 0; first_row < height; first_row += strip_rows) {
    const int rows = std::min(strip_rows, height - first_row);
    strip.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(rows));
    CPLErrorReset();
    const CPLErr result = band.RasterIO(GF_Read, 0, first_row, width, rows, strip.data(), width, rows,
                                        buffer_type, 0, 0, nullptr);
    if (result != CE_None || CPLGetLastErrorType() >= CE_Failure) {
      fail(path, fmt::format("cells of band 1 cannot be read from row {} (corrupt or truncated){}",
                             first_row, gdal_message()));
    }
    scan.add(strip, nodata);
  }
  return scan;
}

void read_band_one(const std::string& path, GDALDataset& dataset, RasterInfo& info) {
  GDALRasterBand* band = dataset.GetRasterBand(1);
  if (band == nullptr) fail(path, "band 1 cannot be opened" + gdal_message());
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  if (has_nodata != 0) info.nodata_value = nodata;
  if (const char* unit = band->GetUnitType(); unit != nullptr) info.value_unit = unit;
  const BandScan scan = band->GetRasterDataType() == GDT_Float32
                            ? scan_band<float>(path, *band, info.nodata_value)
                            : scan_band<double>(path, *band, info.nodata_value);
  info.nodata_cell_count = scan.nodata_cells;
  if (scan.minimum <= scan.maximum) {
    info.minimum_value = scan.minimum;
    info.maximum_value = scan.maximum;
  }
}

}  // namespace

RasterInfo probe_raster(const std::string& path) {
  detail::register_gdal_drivers_once();
  const detail::QuietGdalErrors quiet;
  GDALDatasetUniquePtr dataset = open_raster(path);

  RasterInfo info;
  info.path = path;
  info.driver = dataset->GetDriver() != nullptr ? dataset->GetDriver()->GetDescription() : "";
  info.width = dataset->GetRasterXSize();
  info.height = dataset->GetRasterYSize();
  info.band_count = dataset->GetRasterCount();
  info.geotransform = read_geotransform(path, *dataset);
  read_crs(path, *dataset, info);
  read_band_one(path, *dataset, info);
  return info;
}

}  // namespace talus::ingest
