// The run-directory files of the water entry (see /work contract and issue 5),
// each written under "<name>.partial" and renamed when complete:
//   water_entry.nc           CF-1.8 NetCDF-4: the gridded source, the series
//                            and the events (group "events", a CF point feature)
//   water_entry.dtopo        GeoClaw dtopo type 3: cumulative equivalent
//                            thickness of entered solid, Σ volume / cell area
//   water_entry_events.csv   one line per event
//   water_entry_series.csv   cumulative mass and volume, entry rate
// The CRS and every description of the run come in as plain data.
#pragma once

#include "coupling/entry_source.hpp"

#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace talus::coupling {

// A file that could not be written; the message names it.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// What the NetCDF file says about where it came from (global attributes).
struct SourceMetadata {
  std::string scenario;             // scene name
  std::string config_hash;          // of the resolved configuration, hex
  std::string talus_version;
  std::string engine_fingerprint;   // of the engine build that ran (64 hex digits); empty: not known
  std::string crs_wkt;              // the grid's CRS, WKT2 from the ingest stage (GDAL)
  std::string crs_name;             // e.g. "WGS 84 / UTM zone 33N"
  std::string grid_mapping_name;    // CF-1.8 name of the projection ("transverse_mercator"); empty: WKT only
  std::vector<std::pair<std::string, double>> grid_mapping_parameters;  // CF attribute names, degrees and metres
  double water_level = 0.0;         // m
  std::string entry_rule;           // "centre" | "lowest_point"
  std::string after_entry;          // "remove" | "continue"
  bool bonded = false;              // the release was bonded
  std::vector<std::string> input_files;
};

void write_source_netcdf(const std::filesystem::path& file, const EntrySource& source,
                         const std::vector<WaterEntryEvent>& events, const SourceMetadata& metadata);
void write_source_dtopo(const std::filesystem::path& file, const EntrySource& source);
void write_events_csv(const std::filesystem::path& file, const std::vector<WaterEntryEvent>& events);
void write_series_csv(const std::filesystem::path& file, const EntrySource& source);

// "<file>.partial", where each writer puts its file until it is complete.
std::filesystem::path partial_path(const std::filesystem::path& file);
// Renames the partial file to its final name; throws OutputError naming it.
void commit_partial(const std::filesystem::path& file);

}  // namespace talus::coupling
