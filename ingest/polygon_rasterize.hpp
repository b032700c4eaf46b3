// Burning the polygons of a vector file (any format OGR reads: GeoPackage,
// Shapefile, GeoJSON, ...) onto the common target frame as a cell mask.
// Internal to ingest; no GDAL types here.
#pragma once

#include "ingest/target_frame.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace talus::ingest::detail {

enum class PolygonExtent {
  InsideGrid,    // every polygon must lie within the grid (a release area)
  OverlapsGrid,  // the polygons must meet the grid somewhere (a water limit)
};

// 1 for each cell of `frame` whose centre lies inside a polygon of any layer
// of `path` (polygons reprojected from the layer's CRS to the frame's).
// Throws IngestError naming the file when it is missing or unreadable, has no
// polygon, a polygon is invalid (a self-intersecting ring: GEOS's IsValid),
// a layer has no CRS or one that cannot be transformed, or the polygons break
// `extent` (or cover no cell centre).
std::vector<std::uint8_t> rasterize_polygons(const std::string& description, const std::string& path,
                                             const TargetFrame& frame, PolygonExtent extent);

}  // namespace talus::ingest::detail
