// What `talus report` reads from one run directory (the file contract of the
// run directory: summary.json, resolved_config.toml, energy.csv,
// water_entry_series.csv, water_entry_events.csv, bonds_intact.csv,
// final_balls.csv, trajectories.csv) into plain tables, and, for a terrain
// scene, its DTM through the ingest stage. Only summary.json is required; every
// other file may be absent (the scene lacks the effect, or the run predates
// it), and the reason is kept so that the page can say why a plot is missing.
#pragma once

#include "dem/height_grid.hpp"
#include "pipeline/report.hpp"

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace talus::pipeline::report {

// A CSV file with a header line: every column as numbers (NaN where a cell is
// empty), except the text columns asked for, which are kept as strings.
struct CsvTable {
  std::filesystem::path file;
  std::vector<std::string> header;
  std::vector<std::vector<double>> numbers;  // one vector per header column (empty for text columns)
  std::map<std::string, std::vector<std::string>, std::less<>> texts;
  std::size_t row_count = 0;

  bool has(std::string_view column) const;
  // The numbers of `column`; throws InputError naming the file when it has none.
  const std::vector<double>& column(std::string_view column) const;
  const std::vector<std::string>& text(std::string_view column) const;
};

// Reads `file`. Throws InputError naming file and line for a row with the
// wrong number of cells or a non-number in a numeric column, and naming the
// column when one of `required` is missing from the header.
CsvTable read_csv_table(const std::filesystem::path& file, const std::vector<std::string>& required,
                        const std::vector<std::string>& text_columns = {});

// An optional file of the run: its table, or why there is none.
struct OptionalTable {
  std::optional<CsvTable> table;
  std::string absent_reason;  // e.g. "no water body in the scene"; empty when table is set
  bool has_rows() const { return table && table->row_count > 0; }
};

// Ball centres (m) and radii (m) at one time (s).
struct BallPositions {
  double time = 0.0;
  std::vector<double> x, y, radius;
};

// The run's DTM on the run's metric grid, with the water mask when the scene has water.
struct RunTerrain {
  dem::HeightGrid dtm;
  std::vector<std::uint8_t> water_mask;  // empty without water; else 1 = wet cell
  std::string crs_name;
};

struct RunData {
  std::filesystem::path directory;
  std::string label;   // the run directory as given
  std::string legend;  // short name for plot legends (set by write_report: the folder name, unless ambiguous)
  RunSummary summary;
  bool scene_known = false;  // the run directory has its resolved_config.toml
  bool has_water = false;    // the resolved config has a [water] table
  OptionalTable energy, entry_series, entry_events, bonds_intact, final_balls;
  std::optional<double> first_entry_time;       // s, earliest water entry event
  std::optional<BallPositions> at_first_entry;  // trajectories.csv record nearest first_entry_time
  std::optional<RunTerrain> terrain;
  std::string terrain_note;  // why there is no terrain (no [terrain] table, unreadable DTM)
};

// Reads one run directory. Throws InputError naming the path when the
// directory or its summary.json is missing or a present file is malformed.
RunData read_run(const std::filesystem::path& directory);

// The balls of trajectories.csv at the recorded time nearest `time` (s);
// empty when the file has no rows. Streams the file (it can be large).
std::optional<BallPositions> trajectory_record_nearest(const std::filesystem::path& file, double time);

// What the report needs of a run's scene (resolved_config.toml): whether it
// has water, and its DTM (and water mask) read through the ingest stage onto
// the same metric grid as the run, or why there is none. A missing file gives
// no water and a note; a file that is not TOML throws InputError.
struct SceneOfRun {
  bool known = false;  // resolved_config.toml was there
  bool has_water = false;
  std::optional<RunTerrain> terrain;
  std::string terrain_note;
};
SceneOfRun read_scene_of_run(const std::filesystem::path& resolved_config);

}  // namespace talus::pipeline::report
