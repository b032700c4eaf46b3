// rasterize_polygons with OGR and GDALRasterizeGeometries (see
// polygon_rasterize.hpp): reads every polygonal feature of every layer,
// reprojects it into the target CRS, checks its extent against the grid, and
// burns 1 into a MEM Byte dataset with the cell-centre rule (ALL_TOUCHED off).
#include "ingest/polygon_rasterize.hpp"

#include "ingest/gdal_support.hpp"

#include <gdal_alg.h>
#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <memory>

namespace talus::ingest::detail {
namespace {

using GeometryList = std::vector<std::unique_ptr<OGRGeometry>>;

GDALDatasetUniquePtr open_vector(const std::string& description, const std::string& path) {
  std::error_code error;
  if (path.rfind("/vsi", 0) != 0 && !std::filesystem::exists(path, error)) fail(description, path, "no such file");
  GDALDatasetUniquePtr dataset(GDALDataset::Open(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY));
  if (!dataset) fail(description, path, "not a vector file OGR can open (corrupt or unknown format)" + gdal_message());
  return dataset;
}

// The layer's polygons, transformed into the target CRS.
void collect_layer_polygons(const std::string& description, const std::string& path, OGRLayer& layer,
                            const OGRSpatialReference& target_crs, GeometryList& polygons) {
  const OGRSpatialReference* layer_crs = layer.GetSpatialRef();
  if (layer_crs == nullptr || layer_crs->IsEmpty()) {
    fail(description, path, fmt::format("layer '{}' has no coordinate reference system (CRS)", layer.GetName()));
  }
  OGRSpatialReference source_crs(*layer_crs);
  source_crs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> transformation(
      OGRCreateCoordinateTransformation(&source_crs, &target_crs));
  if (!transformation) {
    fail(description, path, fmt::format("the CRS '{}' of layer '{}' cannot be transformed to the target CRS{}",
                                        source_crs.GetName(), layer.GetName(), gdal_message()));
  }
  layer.ResetReading();
  for (auto& feature : layer) {
    const OGRGeometry* geometry = feature->GetGeometryRef();
    if (geometry == nullptr) continue;
    const OGRwkbGeometryType type = wkbFlatten(geometry->getGeometryType());
    if (type != wkbPolygon && type != wkbMultiPolygon) continue;
    if (!geometry->IsValid()) {  // GEOS: a self-intersecting ring would burn an arbitrary area
      fail(description, path, fmt::format("feature {} of layer '{}' is not a valid polygon (self-intersecting ring or "
                                          "other invalid geometry){}", feature->GetFID(), layer.GetName(), gdal_message()));
    }
    std::unique_ptr<OGRGeometry> copy(geometry->clone());
    if (copy->transform(transformation.get()) != OGRERR_NONE) {
      fail(description, path, "a polygon cannot be transformed to the target CRS" + gdal_message());
    }
    polygons.push_back(std::move(copy));
  }
}

void check_extent(const std::string& description, const std::string& path, const GeometryList& polygons,
                  const dem::GridGeometry& grid, PolygonExtent extent) {
  OGREnvelope envelope;
  for (const auto& polygon : polygons) {
    OGREnvelope one;
    polygon->getEnvelope(&one);
    envelope.Merge(one);
  }
  const bool inside = envelope.MinX >= grid.origin_x && envelope.MaxX <= grid.east_edge() &&
                      envelope.MinY >= grid.south_edge() && envelope.MaxY <= grid.origin_y;
  const bool overlaps = envelope.MaxX > grid.origin_x && envelope.MinX < grid.east_edge() &&
                        envelope.MaxY > grid.south_edge() && envelope.MinY < grid.origin_y;
  if ((extent == PolygonExtent::InsideGrid && !inside) || !overlaps) {
    fail(description, path,
         fmt::format("its polygons (x {:.3f} to {:.3f} m, y {:.3f} to {:.3f} m) lie {} the terrain raster "
                     "(x {:.3f} to {:.3f} m, y {:.3f} to {:.3f} m, target CRS, after the area of interest)",
                     envelope.MinX, envelope.MaxX, envelope.MinY, envelope.MaxY, overlaps ? "partly outside" : "outside",
                     grid.origin_x, grid.east_edge(), grid.south_edge(), grid.origin_y));
  }
}

std::vector<std::uint8_t> burn(const std::string& description, const std::string& path, const GeometryList& polygons,
                               const TargetFrame& frame) {
  const dem::GridGeometry& grid = frame.geometry;
  GDALDriver* memory_driver = GetGDALDriverManager()->GetDriverByName("MEM");
  GDALDatasetUniquePtr mask(memory_driver->Create("", grid.width, grid.height, 1, GDT_Byte, nullptr));
  double transform[6] = {grid.origin_x, grid.dx, 0.0, grid.origin_y, 0.0, -grid.dy};
  mask->SetGeoTransform(transform);
  std::vector<OGRGeometryH> handles;
  for (const auto& polygon : polygons) handles.push_back(OGRGeometry::ToHandle(polygon.get()));
  int band = 1;
  const std::vector<double> burn_values(handles.size(), 1.0);
  const CPLErr result =
      GDALRasterizeGeometries(GDALDataset::ToHandle(mask.get()), 1, &band, static_cast<int>(handles.size()),
                              handles.data(), nullptr, nullptr, burn_values.data(), nullptr, nullptr, nullptr);
  std::vector<std::uint8_t> cells(grid.cell_count(), 0);
  if (result != CE_None ||
      mask->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, grid.width, grid.height, cells.data(), grid.width, grid.height,
                                       GDT_Byte, 0, 0, nullptr) != CE_None) {
    fail(description, path, "its polygons cannot be rasterised" + gdal_message());
  }
  if (std::none_of(cells.begin(), cells.end(), [](std::uint8_t cell) { return cell != 0; })) {
    fail(description, path, "its polygons contain no cell centre of the terrain grid (too small or outside)");
  }
  return cells;
}

}  // namespace

std::vector<std::uint8_t> rasterize_polygons(const std::string& description, const std::string& path,
                                             const TargetFrame& frame, PolygonExtent extent) {
  register_gdal_drivers_once();
  const QuietGdalErrors quiet;
  GDALDatasetUniquePtr dataset = open_vector(description, path);
  OGRSpatialReference target_crs;
  target_crs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  target_crs.importFromWkt(frame.crs_wkt.c_str());
  GeometryList polygons;
  for (OGRLayer* layer : dataset->GetLayers()) {
    collect_layer_polygons(description, path, *layer, target_crs, polygons);
  }
  if (polygons.empty()) fail(description, path, "holds no polygon");
  check_extent(description, path, polygons, frame.geometry, extent);
  return burn(description, path, polygons, frame);
}

}  // namespace talus::ingest::detail
