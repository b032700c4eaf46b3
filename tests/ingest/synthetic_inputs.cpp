// GDAL/OGR writers behind synthetic_inputs.hpp. Rasters are built in memory
// and copied to GeoTIFF, so every test input is a real file GDAL reads back.
#include "synthetic_inputs.hpp"

#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <cmath>
#include <memory>
#include <stdexcept>

namespace talus::test {
namespace {

OGRSpatialReference crs_from(const std::string& text) {
  OGRSpatialReference crs;
  crs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  if (crs.SetFromUserInput(text.c_str()) != OGRERR_NONE) throw std::runtime_error("test: bad CRS " + text);
  return crs;
}

}  // namespace

std::string write_geotiff(const std::string& path, const RasterLayout& layout, const CellFunction& value,
                          bool nodata) {
  GDALAllRegister();
  constexpr double nodata_value = -9999.0;
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDatasetUniquePtr dataset(driver->Create(path.c_str(), layout.width, layout.height, 1, GDT_Float32, nullptr));
  if (!dataset) throw std::runtime_error("test: cannot create " + path);
  double transform[6] = {layout.origin_x, layout.cell_size, 0.0, layout.origin_y, 0.0, -layout.cell_size};
  dataset->SetGeoTransform(transform);
  if (!layout.crs.empty()) {
    const OGRSpatialReference crs = crs_from(layout.crs);
    dataset->SetSpatialRef(&crs);
  }
  std::vector<float> cells(static_cast<std::size_t>(layout.width) * layout.height);
  for (int row = 0; row < layout.height; ++row) {
    for (int column = 0; column < layout.width; ++column) {
      const double x = layout.origin_x + (column + 0.5) * layout.cell_size;
      const double y = layout.origin_y - (row + 0.5) * layout.cell_size;
      const double cell = value(x, y);
      cells[static_cast<std::size_t>(row) * layout.width + column] =
          static_cast<float>(std::isnan(cell) ? nodata_value : cell);
    }
  }
  GDALRasterBand* band = dataset->GetRasterBand(1);
  if (nodata) band->SetNoDataValue(nodata_value);
  if (band->RasterIO(GF_Write, 0, 0, layout.width, layout.height, cells.data(), layout.width, layout.height,
                     GDT_Float32, 0, 0, nullptr) != CE_None) {
    throw std::runtime_error("test: cannot write " + path);
  }
  return path;
}

std::string write_polygon(const std::string& path, const std::string& driver_name, const std::string& crs,
                          const std::vector<std::array<double, 2>>& corners) {
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName(driver_name.c_str());
  GDALDatasetUniquePtr dataset(driver->Create(path.c_str(), 0, 0, 0, GDT_Unknown, nullptr));
  if (!dataset) throw std::runtime_error("test: cannot create " + path);
  std::optional<OGRSpatialReference> layer_crs;
  if (!crs.empty()) layer_crs = crs_from(crs);
  OGRLayer* layer = dataset->CreateLayer("area", layer_crs ? &*layer_crs : nullptr, wkbPolygon, nullptr);
  OGRLinearRing ring;
  for (const auto& corner : corners) ring.addPoint(corner[0], corner[1]);
  ring.closeRings();
  OGRPolygon polygon;
  polygon.addRing(&ring);
  auto feature = std::make_unique<OGRFeature>(layer->GetLayerDefn());
  feature->SetGeometry(&polygon);
  if (layer->CreateFeature(feature.get()) != OGRERR_NONE) throw std::runtime_error("test: cannot write " + path);
  return path;
}

std::vector<std::array<double, 2>> rectangle(double min_x, double min_y, double max_x, double max_y) {
  return {{min_x, min_y}, {max_x, min_y}, {max_x, max_y}, {min_x, max_y}};
}

std::array<double, 2> transform_point(const std::string& from, const std::string& to, double x, double y) {
  const OGRSpatialReference source = crs_from(from);
  const OGRSpatialReference target = crs_from(to);
  std::unique_ptr<OGRCoordinateTransformation> transformation(OGRCreateCoordinateTransformation(&source, &target));
  if (!transformation || !transformation->Transform(1, &x, &y)) throw std::runtime_error("test: cannot transform");
  return {x, y};
}

CellFunction in_other_crs(const std::string& raster_crs, const std::string& value_crs, CellFunction value) {
  const OGRSpatialReference source = crs_from(raster_crs);
  const OGRSpatialReference target = crs_from(value_crs);
  std::shared_ptr<OGRCoordinateTransformation> transformation(OGRCreateCoordinateTransformation(&source, &target));
  if (!transformation) throw std::runtime_error("test: cannot transform");
  return [transformation, value](double x, double y) {
    if (!transformation->Transform(1, &x, &y)) throw std::runtime_error("test: cannot transform");
    return value(x, y);
  };
}

}  // namespace talus::test
