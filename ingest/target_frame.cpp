// Choosing the one metric frame of a scene (see target_frame.hpp): parses or
// derives the target CRS, reprojects the terrain's extent into it with GDAL's
// suggested warp output (same cell count across, square cells), and snaps the
// area of interest to whole cells of that grid, so that every later input is
// resampled onto exactly these cells.
#include "ingest/target_frame.hpp"

#include "ingest/gdal_support.hpp"

#include <cpl_conv.h>
#include <gdal_alg.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <memory>

namespace talus::ingest {

int utm_epsg_code(double longitude, double latitude) {
  const double wrapped = longitude - 360.0 * std::floor((longitude + 180.0) / 360.0);  // in [-180, 180)
  const int zone = std::clamp(1 + static_cast<int>(std::floor((wrapped + 180.0) / 6.0)), 1, 60);
  return (latitude >= 0.0 ? 32600 : 32700) + zone;
}

namespace detail {
namespace {

const std::string terrain_description = "terrain raster file";

std::string wkt_of(const OGRSpatialReference& crs) {
  char* text = nullptr;
  const char* const options[] = {"FORMAT=WKT2_2019", "MULTILINE=NO", nullptr};
  const OGRErr result = crs.exportToWkt(&text, options);
  std::string wkt = (result == OGRERR_NONE && text != nullptr) ? text : "";
  CPLFree(text);
  return wkt;
}

std::string name_of(const OGRSpatialReference& crs) { return crs.GetName() != nullptr ? crs.GetName() : "unnamed"; }

// CF-1.8 Appendix F attributes of a Transverse Mercator CRS (every UTM zone);
// no name for other projections.
CfGridMapping cf_grid_mapping_of(const OGRSpatialReference& crs) {
  CfGridMapping mapping;
  const char* projection = crs.GetAttrValue("PROJECTION");
  if (projection == nullptr || std::string(projection) != SRS_PT_TRANSVERSE_MERCATOR) return mapping;
  mapping.name = "transverse_mercator";
  mapping.parameters = {{"scale_factor_at_central_meridian", crs.GetNormProjParm(SRS_PP_SCALE_FACTOR, 1.0)},
                        {"longitude_of_central_meridian", crs.GetNormProjParm(SRS_PP_CENTRAL_MERIDIAN, 0.0)},
                        {"latitude_of_projection_origin", crs.GetNormProjParm(SRS_PP_LATITUDE_OF_ORIGIN, 0.0)},
                        {"false_easting", crs.GetNormProjParm(SRS_PP_FALSE_EASTING, 0.0)},
                        {"false_northing", crs.GetNormProjParm(SRS_PP_FALSE_NORTHING, 0.0)},
                        {"semi_major_axis", crs.GetSemiMajor()},
                        {"inverse_flattening", crs.GetInvFlattening()},
                        {"longitude_of_prime_meridian", crs.GetPrimeMeridian()}};
  return mapping;
}

bool is_metric_projected(const OGRSpatialReference& crs) {
  return crs.IsProjected() && std::abs(crs.GetLinearUnits() - 1.0) < 1e-12;
}

OGRSpatialReference parse_target_crs(const std::string& text) {
  const bool digits_only = !text.empty() && std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); });
  const std::string user_input = digits_only ? "EPSG:" + text : text;
  OGRSpatialReference crs;
  crs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  if (crs.SetFromUserInput(user_input.c_str()) != OGRERR_NONE) {
    throw IngestError(fmt::format("target CRS '{}': not a CRS GDAL understands{}", text, gdal_message()));
  }
  if (!is_metric_projected(crs)) {
    throw IngestError(fmt::format("target CRS '{}' ({}): must be a projected CRS in metres", text, name_of(crs)));
  }
  return crs;
}

// Longitude and latitude (degrees, WGS 84) of the terrain's centre cell.
std::pair<double, double> centre_longitude_latitude(const std::string& path, GDALDataset& terrain,
                                                    const OGRSpatialReference& terrain_crs) {
  double transform[6] = {};
  terrain.GetGeoTransform(transform);
  const double column = 0.5 * terrain.GetRasterXSize();
  const double row = 0.5 * terrain.GetRasterYSize();
  double x = transform[0] + column * transform[1] + row * transform[2];
  double y = transform[3] + column * transform[4] + row * transform[5];
  OGRSpatialReference wgs84;
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  wgs84.importFromEPSG(4326);
  std::unique_ptr<OGRCoordinateTransformation> to_wgs84(OGRCreateCoordinateTransformation(&terrain_crs, &wgs84));
  if (!to_wgs84 || !to_wgs84->Transform(1, &x, &y)) {
    fail(terrain_description, path,
         fmt::format("its CRS '{}' cannot be transformed to WGS 84 longitude/latitude to choose a UTM zone "
                     "(set the target CRS explicitly){}", name_of(terrain_crs), gdal_message()));
  }
  return {x, y};
}

OGRSpatialReference default_target_crs(const std::string& path, GDALDataset& terrain,
                                       const OGRSpatialReference& terrain_crs) {
  if (is_metric_projected(terrain_crs)) return terrain_crs;
  const auto [longitude, latitude] = centre_longitude_latitude(path, terrain, terrain_crs);
  OGRSpatialReference utm;
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  utm.importFromEPSG(utm_epsg_code(longitude, latitude));
  return utm;
}

dem::GridGeometry geometry_from(const double transform[6], int width, int height) {
  dem::GridGeometry geometry;
  geometry.origin_x = transform[0];
  geometry.origin_y = transform[3];
  geometry.dx = transform[1];
  geometry.dy = -transform[5];
  geometry.width = width;
  geometry.height = height;
  return geometry;
}

// The terrain's grid in the target CRS: its own when already there and
// north-up, else GDAL's suggested warp output.
dem::GridGeometry terrain_grid(const std::string& path, GDALDataset& terrain, const OGRSpatialReference& terrain_crs,
                               const OGRSpatialReference& target_crs, const std::string& target_wkt) {
  double transform[6] = {};
  terrain.GetGeoTransform(transform);
  if (terrain_crs.IsSame(&target_crs) && transform[2] == 0.0 && transform[4] == 0.0 && transform[5] < 0.0) {
    return geometry_from(transform, terrain.GetRasterXSize(), terrain.GetRasterYSize());
  }
  const std::string destination = "DST_SRS=" + target_wkt;
  const char* const options[] = {destination.c_str(), nullptr};
  CPLErrorReset();
  void* transformer = GDALCreateGenImgProjTransformer2(GDALDataset::ToHandle(&terrain), nullptr,
                                                       const_cast<char**>(options));
  if (transformer == nullptr) {
    fail(terrain_description, path, fmt::format("its CRS '{}' cannot be transformed to the target CRS '{}'{}",
                                                name_of(terrain_crs), name_of(target_crs), gdal_message()));
  }
  int width = 0;
  int height = 0;
  double suggested[6] = {};
  const CPLErr result = GDALSuggestedWarpOutput(GDALDataset::ToHandle(&terrain), GDALGenImgProjTransform,
                                                transformer, suggested, &width, &height);
  GDALDestroyGenImgProjTransformer(transformer);
  if (result != CE_None || width <= 0 || height <= 0) {
    fail(terrain_description, path, fmt::format("its extent cannot be reprojected to the target CRS '{}'{}",
                                                name_of(target_crs), gdal_message()));
  }
  return geometry_from(suggested, width, height);
}

std::string extent_text(double min_x, double min_y, double max_x, double max_y) {
  return fmt::format("x {:.3f} to {:.3f} m, y {:.3f} to {:.3f} m", min_x, max_x, min_y, max_y);
}

// The whole cells of `grid` that meet `box` (a cell is kept when the box
// covers any of it beyond 1e-9 cells).
dem::GridGeometry clip_to_area(const std::string& path, const dem::GridGeometry& grid, const BoundingBox& box) {
  if (!(box.min_x < box.max_x && box.min_y < box.max_y)) {
    throw IngestError(fmt::format("area of interest {}: minimum must be below maximum",
                                  extent_text(box.min_x, box.min_y, box.max_x, box.max_y)));
  }
  constexpr double slack = 1e-9;  // cells
  const int first_column = std::max(0, static_cast<int>(std::floor((box.min_x - grid.origin_x) / grid.dx + slack)));
  const int end_column = std::min(grid.width, static_cast<int>(std::ceil((box.max_x - grid.origin_x) / grid.dx - slack)));
  const int first_row = std::max(0, static_cast<int>(std::floor((grid.origin_y - box.max_y) / grid.dy + slack)));
  const int end_row = std::min(grid.height, static_cast<int>(std::ceil((grid.origin_y - box.min_y) / grid.dy - slack)));
  if (first_column >= end_column || first_row >= end_row) {
    fail(terrain_description, path,
         fmt::format("the area of interest ({}) lies outside the raster ({}, target CRS)",
                     extent_text(box.min_x, box.min_y, box.max_x, box.max_y),
                     extent_text(grid.origin_x, grid.south_edge(), grid.east_edge(), grid.origin_y)));
  }
  dem::GridGeometry clipped = grid;
  clipped.origin_x = grid.origin_x + first_column * grid.dx;
  clipped.origin_y = grid.origin_y - first_row * grid.dy;
  clipped.width = end_column - first_column;
  clipped.height = end_row - first_row;
  return clipped;
}

}  // namespace

TargetFrame choose_target_frame(const std::string& terrain_path, const std::optional<std::string>& target_crs,
                                const std::optional<BoundingBox>& area_of_interest) {
  register_gdal_drivers_once();
  const QuietGdalErrors quiet;
  GDALDatasetUniquePtr terrain(GDALDataset::Open(terrain_path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!terrain) fail(terrain_description, terrain_path, "cannot be opened" + gdal_message());
  const OGRSpatialReference* stored_crs = terrain->GetSpatialRef();
  if (stored_crs == nullptr || stored_crs->IsEmpty()) {
    fail(terrain_description, terrain_path, "has no coordinate reference system (CRS)");
  }
  OGRSpatialReference terrain_crs(*stored_crs);
  terrain_crs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);

  const OGRSpatialReference crs =
      target_crs ? parse_target_crs(*target_crs) : default_target_crs(terrain_path, *terrain, terrain_crs);
  TargetFrame frame;
  frame.crs_wkt = wkt_of(crs);
  frame.crs_name = name_of(crs);
  frame.grid_mapping = cf_grid_mapping_of(crs);
  frame.geometry = terrain_grid(terrain_path, *terrain, terrain_crs, crs, frame.crs_wkt);
  if (area_of_interest) frame.geometry = clip_to_area(terrain_path, frame.geometry, *area_of_interest);
  return frame;
}

}  // namespace detail
}  // namespace talus::ingest
