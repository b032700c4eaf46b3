// The common frame every ingested input is brought to: a projected CRS in
// metres and the terrain's grid in it (reprojected if need be, then clipped to
// the area of interest). Chosen once from the terrain, then used by the
// warping and rasterising steps. Internal to ingest; no GDAL types here.
#pragma once

#include "dem/height_grid.hpp"
#include "ingest/terrain_ingest.hpp"

#include <optional>
#include <string>

namespace talus::ingest::detail {

struct TargetFrame {
  dem::GridGeometry geometry;
  std::string crs_wkt;   // WKT2 (2019), one line
  std::string crs_name;
  CfGridMapping grid_mapping;
};

// The target CRS (request.target_crs, else the terrain's own if projected in
// metres, else the UTM zone of its centre) and the terrain's grid in it,
// clipped to `area_of_interest`. Throws IngestError naming the terrain file
// (or the target CRS text) when the CRS is unusable, cannot be transformed, or
// the area of interest does not overlap the terrain.
TargetFrame choose_target_frame(const std::string& terrain_path, const std::optional<std::string>& target_crs,
                                const std::optional<BoundingBox>& area_of_interest);

}  // namespace talus::ingest::detail
