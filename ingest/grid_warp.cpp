// warp_to_frame and fill_nodata_cells with GDAL (see grid_warp.hpp). A source
// already on the frame's cells (same CRS, cell size, whole-cell offset) is
// copied; any other is warped with the GDALWarp utility API into a MEM
// dataset of Float64 cells with NaN as nodata, and its footprint found by
// mapping each target cell centre back into the source's pixel space with
// GDAL's projection transformer.
#include "ingest/grid_warp.hpp"

#include "ingest/gdal_support.hpp"

#include <cpl_string.h>
#include <gdal_alg.h>
#include <gdal_priv.h>
#include <gdal_utils.h>
#include <ogr_spatialref.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <utility>

namespace talus::ingest::detail {
namespace {

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

std::string crs_name(const OGRSpatialReference* crs) {
  return crs != nullptr && crs->GetName() != nullptr ? crs->GetName() : "unnamed";
}

GDALDatasetUniquePtr open_source(const std::string& description, const std::string& path, const TargetFrame& frame) {
  GDALDatasetUniquePtr source(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!source) fail(description, path, "cannot be opened as a raster" + gdal_message());
  const OGRSpatialReference* source_crs = source->GetSpatialRef();
  if (source_crs == nullptr || source_crs->IsEmpty()) fail(description, path, "has no coordinate reference system (CRS)");
  OGRSpatialReference target_crs;
  target_crs.importFromWkt(frame.crs_wkt.c_str());
  std::unique_ptr<OGRCoordinateTransformation> transformation(
      OGRCreateCoordinateTransformation(source_crs, &target_crs));
  if (!transformation) {
    fail(description, path, fmt::format("its CRS '{}' cannot be transformed to the target CRS '{}'{}",
                                        crs_name(source_crs), frame.crs_name, gdal_message()));
  }
  return source;
}

// gdalwarp arguments: the frame's CRS, extent and size, Float64, NaN nodata,
// and the exact transformer for every cell (-et 0; gdalwarp's default
// approximates it to 1/8 cell, which shifts a 2 m cell's value by 0.25 m),
// and the classical 2 x 2 bilinear kernel at every scale (XSCALE = YSCALE =
// 1): GDAL widens the kernel when the target cells are larger than the
// source's, which biases a plane's values by ~0.1 cell; so a much finer input
// is point-sampled, not averaged.
CPLStringList warp_arguments(const TargetFrame& frame, Resampling resampling) {
  const dem::GridGeometry& grid = frame.geometry;
  CPLStringList arguments;
  for (const std::string& argument :
       {std::string("-of"), std::string("MEM"), std::string("-ot"), std::string("Float64"), std::string("-t_srs"),
        frame.crs_wkt, std::string("-te"), fmt::format("{:.17g}", grid.origin_x),
        fmt::format("{:.17g}", grid.south_edge()), fmt::format("{:.17g}", grid.east_edge()),
        fmt::format("{:.17g}", grid.origin_y), std::string("-ts"), std::to_string(grid.width),
        std::to_string(grid.height), std::string("-r"),
        std::string(resampling == Resampling::Bilinear ? "bilinear" : "near"), std::string("-dstnodata"),
        std::string("nan"), std::string("-et"), std::string("0"),
        std::string("-wo"), std::string("XSCALE=1"), std::string("-wo"), std::string("YSCALE=1")}) {
    arguments.AddString(argument.c_str());
  }
  return arguments;
}

GDALDatasetUniquePtr warp(const std::string& description, const std::string& path, GDALDataset& source,
                          const TargetFrame& frame, Resampling resampling) {
  CPLStringList arguments = warp_arguments(frame, resampling);
  GDALWarpAppOptions* options = GDALWarpAppOptionsNew(arguments.List(), nullptr);
  if (options == nullptr) fail(description, path, "GDAL warp options rejected" + gdal_message());
  GDALDatasetH source_handle = GDALDataset::ToHandle(&source);
  int usage_error = 0;
  CPLErrorReset();
  GDALDatasetH warped = GDALWarp("", nullptr, 1, &source_handle, options, &usage_error);
  GDALWarpAppOptionsFree(options);
  GDALDatasetUniquePtr result(GDALDataset::FromHandle(warped));
  if (!result || CPLGetLastErrorType() >= CE_Failure) {
    fail(description, path, "cannot be resampled onto the target grid (corrupt or unreadable cells?)" + gdal_message());
  }
  return result;
}

std::vector<double> read_band(const std::string& description, const std::string& path, GDALDataset& dataset) {
  std::vector<double> cells(static_cast<std::size_t>(dataset.GetRasterXSize()) *
                            static_cast<std::size_t>(dataset.GetRasterYSize()));
  const CPLErr result = dataset.GetRasterBand(1)->RasterIO(
      GF_Read, 0, 0, dataset.GetRasterXSize(), dataset.GetRasterYSize(), cells.data(), dataset.GetRasterXSize(),
      dataset.GetRasterYSize(), GDT_Float64, 0, 0, nullptr);
  if (result != CE_None) fail(description, path, "resampled cells cannot be read" + gdal_message());
  return cells;
}

// 1 for each target cell whose centre maps inside the source raster.
std::vector<std::uint8_t> source_footprint(const std::string& description, const std::string& path,
                                           GDALDataset& source, GDALDataset& warped) {
  void* transformer = GDALCreateGenImgProjTransformer2(GDALDataset::ToHandle(&source),
                                                       GDALDataset::ToHandle(&warped), nullptr);
  if (transformer == nullptr) fail(description, path, "no transformation to the target grid" + gdal_message());
  const int width = warped.GetRasterXSize();
  const int height = warped.GetRasterYSize();
  std::vector<std::uint8_t> covered(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
  std::vector<double> x(width), y(width), z(width);
  std::vector<int> success(width);
  for (int row = 0; row < height; ++row) {
    for (int column = 0; column < width; ++column) {
      x[column] = column + 0.5;
      y[column] = row + 0.5;
      z[column] = 0.0;
    }
    GDALGenImgProjTransform(transformer, TRUE, width, x.data(), y.data(), z.data(), success.data());
    for (int column = 0; column < width; ++column) {
      const bool inside = success[column] != 0 && x[column] >= 0.0 && x[column] <= source.GetRasterXSize() &&
                          y[column] >= 0.0 && y[column] <= source.GetRasterYSize();
      covered[static_cast<std::size_t>(row) * width + column] = inside ? 1 : 0;
    }
  }
  GDALDestroyGenImgProjTransformer(transformer);
  return covered;
}

// The frame's grid as a whole-cell window (column, row of its first cell) of
// the source's grid, when the source is north-up, in the frame's CRS and has
// the frame's cell size: then cells are copied, not resampled, so values
// (a shoreline's exact 0 m, say) survive bit for bit.
std::optional<std::pair<int, int>> aligned_window(GDALDataset& source, const TargetFrame& frame) {
  double transform[6] = {};
  source.GetGeoTransform(transform);
  const dem::GridGeometry& grid = frame.geometry;
  OGRSpatialReference target_crs;
  target_crs.importFromWkt(frame.crs_wkt.c_str());
  const bool same_cells = transform[2] == 0.0 && transform[4] == 0.0 &&
                          std::abs(transform[1] - grid.dx) <= 1e-9 * grid.dx &&
                          std::abs(-transform[5] - grid.dy) <= 1e-9 * grid.dy;
  if (!same_cells || !source.GetSpatialRef()->IsSame(&target_crs)) return std::nullopt;
  const double column = (grid.origin_x - transform[0]) / grid.dx;
  const double row = (transform[3] - grid.origin_y) / grid.dy;
  if (std::abs(column - std::round(column)) > 1e-6 || std::abs(row - std::round(row)) > 1e-6) return std::nullopt;
  return std::pair<int, int>{static_cast<int>(std::lround(column)), static_cast<int>(std::lround(row))};
}

bool is_nodata(double value, GDALRasterBand& band) {
  int has_nodata = 0;
  const double nodata = band.GetNoDataValue(&has_nodata);
  if (std::isnan(value) || has_nodata == 0) return std::isnan(value);
  if (band.GetRasterDataType() == GDT_Float32 && std::abs(nodata) <= std::numeric_limits<float>::max()) {
    return static_cast<float>(value) == static_cast<float>(nodata);
  }
  return value == nodata;
}

WarpedRaster copy_window(const std::string& description, const std::string& path, GDALDataset& source,
                         const TargetFrame& frame, std::pair<int, int> first_cell) {
  WarpedRaster result;
  result.grid = dem::HeightGrid::filled(frame.geometry);
  result.covered.assign(frame.geometry.cell_count(), 0);
  const int first_column = std::max(0, first_cell.first);
  const int first_row = std::max(0, first_cell.second);
  const int end_column = std::min(source.GetRasterXSize(), first_cell.first + frame.geometry.width);
  const int end_row = std::min(source.GetRasterYSize(), first_cell.second + frame.geometry.height);
  if (first_column >= end_column || first_row >= end_row) return result;
  const int columns = end_column - first_column;
  const int rows = end_row - first_row;
  std::vector<double> cells(static_cast<std::size_t>(columns) * rows);
  GDALRasterBand& band = *source.GetRasterBand(1);
  if (band.RasterIO(GF_Read, first_column, first_row, columns, rows, cells.data(), columns, rows, GDT_Float64, 0, 0,
                    nullptr) != CE_None) {
    fail(description, path, "cells cannot be read (corrupt or truncated)" + gdal_message());
  }
  for (int row = 0; row < rows; ++row) {
    for (int column = 0; column < columns; ++column) {
      const double value = cells[static_cast<std::size_t>(row) * columns + column];
      const std::size_t cell = frame.geometry.index(first_column - first_cell.first + column,
                                                    first_row - first_cell.second + row);
      result.grid.elevations[cell] = is_nodata(value, band) ? not_a_number : value;
      result.covered[cell] = 1;
    }
  }
  return result;
}

}  // namespace

WarpedRaster warp_to_frame(const std::string& description, const std::string& path, const TargetFrame& frame,
                           Resampling resampling) {
  register_gdal_drivers_once();
  const QuietGdalErrors quiet;
  GDALDatasetUniquePtr source = open_source(description, path, frame);
  if (const auto window = aligned_window(*source, frame)) return copy_window(description, path, *source, frame, *window);
  GDALDatasetUniquePtr warped = warp(description, path, *source, frame, resampling);
  WarpedRaster result;
  static_cast<dem::GridGeometry&>(result.grid) = frame.geometry;
  result.grid.elevations = read_band(description, path, *warped);
  result.covered = source_footprint(description, path, *source, *warped);
  return result;
}

std::int64_t fill_nodata_cells(dem::HeightGrid& grid, const std::vector<std::uint8_t>& fill_area) {
  register_gdal_drivers_once();
  const QuietGdalErrors quiet;
  GDALDriver* memory_driver = GetGDALDriverManager()->GetDriverByName("MEM");
  GDALDatasetUniquePtr dataset(memory_driver->Create("", grid.width, grid.height, 1, GDT_Float64, nullptr));
  GDALRasterBand* band = dataset->GetRasterBand(1);
  band->SetNoDataValue(not_a_number);
  if (band->RasterIO(GF_Write, 0, 0, grid.width, grid.height, grid.elevations.data(), grid.width, grid.height,
                     GDT_Float64, 0, 0, nullptr) != CE_None ||
      GDALFillNodata(band, nullptr, std::max(grid.width, grid.height), 0, 0, nullptr, nullptr, nullptr) != CE_None) {
    throw IngestError("filling nodata cells failed" + gdal_message());
  }
  std::vector<double> filled(grid.elevations.size());
  if (band->RasterIO(GF_Read, 0, 0, grid.width, grid.height, filled.data(), grid.width, grid.height, GDT_Float64, 0,
                     0, nullptr) != CE_None) {
    throw IngestError("reading filled nodata cells failed" + gdal_message());
  }
  std::int64_t count = 0;
  for (std::size_t cell = 0; cell < filled.size(); ++cell) {
    if (fill_area[cell] == 0 || !std::isnan(grid.elevations[cell]) || std::isnan(filled[cell])) continue;
    grid.elevations[cell] = filled[cell];
    ++count;
  }
  return count;
}

}  // namespace talus::ingest::detail
