// Reading a run directory for `talus report` (see report_data.hpp): a small
// CSV reader for the contract's files (comma-separated, one header line, SI
// numbers), the optional files with the reason each may be absent, and the
// trajectory record nearest the first water entry.
#include "pipeline/report_data.hpp"

#include "pipeline/errors.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>

namespace talus::pipeline::report {
namespace {

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (!cells.empty() && !cells.back().empty() && cells.back().back() == '\r') cells.back().pop_back();
  return cells;
}

// A cell as a number: NaN when empty; nullopt when it is not a number.
std::optional<double> parse_number(const std::string& cell) {
  if (cell.empty()) return not_a_number;
  char* end = nullptr;
  const double value = std::strtod(cell.c_str(), &end);
  if (end == cell.c_str() || *end != '\0') return std::nullopt;
  return value;
}

void add_row(CsvTable& table, const std::vector<std::string>& cells, std::size_t line_number) {
  if (cells.size() != table.header.size()) {
    throw InputError(fmt::format("{}:{}: {} cells, the header has {}", table.file.string(), line_number, cells.size(),
                                 table.header.size()));
  }
  for (std::size_t column = 0; column < cells.size(); ++column) {
    if (const auto text = table.texts.find(table.header[column]); text != table.texts.end()) {
      text->second.push_back(cells[column]);
      continue;
    }
    const auto value = parse_number(cells[column]);
    if (!value) {
      throw InputError(fmt::format("{}:{}: column '{}' holds '{}', not a number", table.file.string(), line_number,
                                   table.header[column], cells[column]));
    }
    table.numbers[column].push_back(*value);
  }
  ++table.row_count;
}

// The optional file `name` of the run, or why it is absent.
OptionalTable optional_table(const std::filesystem::path& directory, const std::string& name, const std::string& absent_reason,
                             const std::vector<std::string>& required, const std::vector<std::string>& text_columns = {}) {
  const auto file = directory / name;
  if (!std::filesystem::exists(file)) return {std::nullopt, absent_reason};
  return {read_csv_table(file, required, text_columns), ""};
}

std::optional<double> earliest(const OptionalTable& events) {
  if (!events.has_rows()) return std::nullopt;
  const auto& times = events.table->column("time_s");
  const auto first = std::min_element(times.begin(), times.end());
  return std::isfinite(*first) ? std::optional<double>(*first) : std::nullopt;
}

}  // namespace

bool CsvTable::has(std::string_view name) const { return std::find(header.begin(), header.end(), name) != header.end(); }

const std::vector<double>& CsvTable::column(std::string_view name) const {
  const auto found = std::find(header.begin(), header.end(), name);
  if (found == header.end() || texts.contains(name)) {
    throw InputError(fmt::format("{}: no numeric column '{}'", file.string(), name));
  }
  return numbers[static_cast<std::size_t>(found - header.begin())];
}

const std::vector<std::string>& CsvTable::text(std::string_view name) const {
  const auto found = texts.find(name);
  if (found == texts.end()) throw InputError(fmt::format("{}: no text column '{}'", file.string(), name));
  return found->second;
}

CsvTable read_csv_table(const std::filesystem::path& file, const std::vector<std::string>& required,
                        const std::vector<std::string>& text_columns) {
  std::ifstream stream(file);
  if (!stream) throw InputError(fmt::format("cannot read '{}'", file.string()));
  CsvTable table;
  table.file = file;
  std::string line;
  if (!std::getline(stream, line)) throw InputError(fmt::format("{}: empty file (expected a header line)", file.string()));
  table.header = split_cells(line);
  for (const auto& name : required) {
    if (!table.has(name)) {
      throw InputError(fmt::format("{}:1: no column '{}' in the header (expected {})", file.string(), name, fmt::join(required, ",")));
    }
  }
  for (const auto& name : text_columns)
    if (table.has(name)) table.texts[name] = {};
  table.numbers.resize(table.header.size());
  for (std::size_t line_number = 2; std::getline(stream, line); ++line_number) {
    if (line.empty() || line == "\r") continue;
    add_row(table, split_cells(line), line_number);
  }
  return table;
}

std::optional<BallPositions> trajectory_record_nearest(const std::filesystem::path& file, double time) {
  std::ifstream stream(file);
  std::string line;
  if (!stream || !std::getline(stream, line)) return std::nullopt;
  const auto header = split_cells(line);
  const auto index_of = [&](const char* name) {
    const auto found = std::find(header.begin(), header.end(), name);
    if (found == header.end()) throw InputError(fmt::format("{}:1: no column '{}'", file.string(), name));
    return static_cast<std::size_t>(found - header.begin());
  };
  const std::size_t time_column = index_of("time_s"), x_column = index_of("x_m"), y_column = index_of("y_m"),
                    radius_column = index_of("radius_m");
  std::optional<BallPositions> best;
  for (std::size_t line_number = 2; std::getline(stream, line); ++line_number) {
    const auto cells = split_cells(line);
    if (cells.size() != header.size()) {
      throw InputError(fmt::format("{}:{}: {} cells, the header has {}", file.string(), line_number, cells.size(), header.size()));
    }
    const auto record_time = parse_number(cells[time_column]);
    if (!record_time) throw InputError(fmt::format("{}:{}: time_s is not a number", file.string(), line_number));
    if (best && best->time != *record_time) {
      if (std::abs(*record_time - time) >= std::abs(best->time - time)) continue;
    }
    if (!best || best->time != *record_time) best = BallPositions{*record_time, {}, {}, {}};
    best->x.push_back(parse_number(cells[x_column]).value_or(not_a_number));
    best->y.push_back(parse_number(cells[y_column]).value_or(not_a_number));
    best->radius.push_back(parse_number(cells[radius_column]).value_or(not_a_number));
  }
  return best;
}

RunData read_run(const std::filesystem::path& directory) {
  if (!std::filesystem::is_directory(directory)) {
    throw InputError(fmt::format("run directory '{}' does not exist or is not a directory", directory.string()));
  }
  RunData run;
  run.directory = directory;
  run.label = directory.string();
  run.summary = read_run_summary(directory);
  SceneOfRun scene = read_scene_of_run(directory / "resolved_config.toml");
  run.scene_known = scene.known;
  run.has_water = scene.has_water;
  run.terrain = std::move(scene.terrain);
  run.terrain_note = std::move(scene.terrain_note);

  const auto water_absent = [&](const std::string& name) {
    if (run.scene_known && !run.has_water) return std::string("no water body in the scene");
    return fmt::format("the run directory has no {} (written by the water-entry stage)", name);
  };
  run.energy = optional_table(directory, "energy.csv", "no energy.csv (output.energy_interval = 0?)", {"time_s"});
  run.entry_series = optional_table(directory, "water_entry_series.csv", water_absent("water_entry_series.csv"),
                                    {"time_s", "cumulative_mass_kg", "entry_rate_kg_s"});
  run.entry_events = optional_table(directory, "water_entry_events.csv", water_absent("water_entry_events.csv"),
                                    {"time_s", "x_m", "y_m", "mass_kg"});
  run.bonds_intact = optional_table(directory, "bonds_intact.csv", "no bonds in the scene (no bonds_intact.csv)", {"time_s", "intact_bonds"});
  run.final_balls = optional_table(directory, "final_balls.csv", "no final_balls.csv in the run directory",
                                   {"x_m", "y_m", "radius_m", "state"}, {"state"});
  run.first_entry_time = earliest(run.entry_events);
  if (run.first_entry_time && std::filesystem::exists(directory / "trajectories.csv")) {
    run.at_first_entry = trajectory_record_nearest(directory / "trajectories.csv", *run.first_entry_time);
  }
  return run;
}

}  // namespace talus::pipeline::report
