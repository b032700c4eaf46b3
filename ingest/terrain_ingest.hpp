// The ingest stage's main entry point: reads the rasters and polygons a
// run-out scene names (terrain DTM, detachment surface, release area, water
// body) in any format GDAL/OGR reads, brings them onto ONE north-up grid in one
// projected CRS in metres (the terrain's grid, reprojected and clipped to the
// area of interest), checks them, and derives what the later stages need: the
// release mask, its thickness and volume, and the water mask. GDAL stays in
// the .cpp files; this header needs only the standard library and Eigen.
#pragma once

#include "dem/height_grid.hpp"
#include "ingest/raster_probe.hpp"  // IngestError

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace talus::ingest {

// Axis-aligned rectangle in the target CRS, metres.
struct BoundingBox {
  double min_x = 0.0;
  double min_y = 0.0;
  double max_x = 0.0;
  double max_y = 0.0;
};

// Still water: a level, optionally limited to a polygon or to the nonzero
// cells of a mask raster, over the terrain or over a bathymetry raster.
struct WaterRequest {
  double level = 0.0;                        // m, elevation of the water surface
  std::optional<std::string> mask_polygon;   // vector file (any OGR format)
  std::optional<std::string> mask_raster;    // raster file: nonzero cells may be wet
  std::optional<std::string> bathymetry;     // raster file: bed elevation (m) where valid
};

struct IngestRequest {
  std::string terrain;                          // DTM raster file (required)
  std::optional<std::string> detachment;        // raster file: sliding surface under the mass
  std::optional<std::string> release_polygon;   // vector file; absent: derived from the detachment
  std::optional<WaterRequest> water;
  // Target CRS as anything OGR's SetFromUserInput takes ("EPSG:32725", WKT,
  // PROJ string). Must be projected in metres. Absent: the terrain's own CRS if
  // projected in metres, else the UTM zone (WGS 84) of the terrain's centre.
  std::optional<std::string> target_crs;
  std::optional<BoundingBox> area_of_interest;  // in the target CRS; clips every input
  bool fill_nodata = false;                     // fill holes with GDAL's FillNodata instead of failing
  // Derived release (no polygon): cells where the detachment lies more than
  // this below the terrain, m.
  double release_threshold = 0.1;
  // Inside the release area, a detachment above the terrain by more than this
  // is an error, m; smaller negative thicknesses count as zero.
  double negative_thickness_tolerance = 0.01;
};

// Thickness (terrain minus detachment) over the release cells.
struct ReleaseStatistics {
  std::int64_t cell_count = 0;
  double area = 0.0;               // m², cell_count × cell area
  double volume = 0.0;             // m³, Σ max(thickness, 0) × cell area
  double minimum_thickness = 0.0;  // m (may be slightly negative, within the tolerance)
  double maximum_thickness = 0.0;  // m
  double mean_thickness = 0.0;     // m, volume / area
};

// The target CRS as a CF-1.8 grid mapping (CF Appendix F), for the
// projections CF names that Talus translates (transverse_mercator, so every
// UTM zone); name empty for others, which files then describe by WKT only.
struct CfGridMapping {
  std::string name;                                      // grid_mapping_name
  std::vector<std::pair<std::string, double>> parameters;  // degrees and metres, CF attribute names
};

struct TerrainInputs {
  std::string crs_wkt;   // target CRS, WKT2 (2019), one line
  std::string crs_name;  // e.g. "WGS 84 / UTM zone 25S"
  CfGridMapping crs_grid_mapping;
  // The terrain on the common grid; every other grid and mask below has its
  // geometry. NaN only outside the terrain's footprint (a reprojected raster's
  // corners), never inside it.
  dem::HeightGrid terrain;
  std::optional<dem::HeightGrid> detachment;
  std::vector<std::uint8_t> release_mask;  // 1 = release cell; empty without a release area
  std::optional<ReleaseStatistics> release;  // needs a detachment and a release area

  std::optional<double> water_level;       // m
  std::optional<dem::HeightGrid> bathymetry;  // as read (NaN where it has no value)
  // The bed under the water: bathymetry where valid, else terrain. Set with water.
  std::optional<dem::HeightGrid> water_bed;
  std::vector<std::uint8_t> water_mask;    // 1 = bed at or below the level (and inside the limit)

  std::int64_t filled_cell_count = 0;      // nodata cells filled (fill_nodata), all rasters
};

// Reads and checks every input of `request`. Throws IngestError naming the
// offending file: missing, unreadable or corrupt; no CRS; CRSs that cannot be
// transformed; nodata holes inside the area used (with their count and
// bounding box in target coordinates) unless fill_nodata; area of interest
// outside the terrain; release polygon outside the grid; detachment above the
// terrain inside the release area beyond the tolerance; a water level above
// every terrain cell (names the terrain file and its highest elevation).
TerrainInputs ingest_terrain(const IngestRequest& request);

// The WGS 84 / UTM zone EPSG code for a point: 326zz north of the equator
// (latitude >= 0), 327zz south, zz = 1 + floor((longitude + 180) / 6) in
// 1..60 (no Norway/Svalbard exceptions). Degrees.
int utm_epsg_code(double longitude, double latitude);

}  // namespace talus::ingest
