// The report's table of summary figures (see report.hpp). JSON is read with
// nlohmann::json keeping each file's key order; numbers are shown with six
// significant digits, the key names carry the units (SI suffixes).
#include "pipeline/report.hpp"

#include "pipeline/errors.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <functional>
#include <fstream>

namespace talus::pipeline {
namespace {

using Json = nlohmann::ordered_json;

const char* const missing_value = "\u2014";  // an em dash

std::string display_text(const Json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number_float()) return fmt::format("{:.6g}", value.get<double>());
  return value.dump();
}

void flatten(const Json& value, const std::string& prefix, RunSummary& summary) {
  if (value.is_object() && value.empty() && prefix.empty()) return;  // "{}": no figures
  if (value.is_object() && !value.empty()) {
    for (const auto& [key, child] : value.items()) flatten(child, prefix.empty() ? key : prefix + "." + key, summary);
    return;
  }
  summary.values.emplace_back(prefix, display_text(value));
  if (value.is_number()) summary.numbers[prefix] = value.get<double>();
}

// Row keys: the contract's, then every other key of every run in order of first appearance.
std::vector<std::string> row_keys(const std::vector<RunSummary>& runs) {
  std::vector<std::string> keys = contract_summary_keys();
  for (const auto& run : runs) {
    for (const auto& [key, value] : run.values) {
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
    }
  }
  return keys;
}

std::string table_row(const std::string& key, const std::vector<std::map<std::string, std::string>>& columns) {
  std::vector<std::string> cells;
  for (const auto& column : columns) {
    const auto found = column.find(key);
    cells.push_back(found == column.end() ? missing_value : found->second);
  }
  const bool differs = std::adjacent_find(cells.begin(), cells.end(), std::not_equal_to<>()) != cells.end();
  std::string row = fmt::format("<tr{}><th>{}</th>", differs ? " class=\"differs\"" : "", escape_html(key));
  for (const auto& cell : cells) row += fmt::format("<td>{}</td>", escape_html(cell));
  return row + "</tr>\n";
}

}  // namespace

std::string escape_html(std::string_view text) {
  std::string result;
  for (const char character : text) {
    switch (character) {
      case '&': result += "&amp;"; break;
      case '<': result += "&lt;"; break;
      case '>': result += "&gt;"; break;
      case '"': result += "&quot;"; break;
      case '\'': result += "&#39;"; break;
      default: result += character;
    }
  }
  return result;
}

const std::vector<std::string>& contract_summary_keys() {
  static const std::vector<std::string> keys = {
      "ball_count", "steps", "time_step_s", "simulated_time_s", "wall_time_s", "runout_duration_95_s",
      "runout_duration_100_s", "entered_mass_kg", "entered_volume_m3", "first_entry_time_s", "peak_entry_rate_kg_s",
      "max_ball_speed_m_s", "travel_angle_mass_centre_deg", "travel_angle_farthest_5pct_deg", "deposit_area_m2",
      "intact_bonds_start", "intact_bonds_end"};
  return keys;
}

RunSummary read_run_summary(const std::filesystem::path& run_directory) {
  const auto file = run_directory / "summary.json";
  std::ifstream stream(file);
  if (!stream) throw InputError(fmt::format("'{}' has no summary.json (is it a run directory?)", run_directory.string()));
  Json document;
  try {
    document = Json::parse(stream);
  } catch (const Json::parse_error& error) {
    throw InputError(fmt::format("{}: invalid JSON: {}", file.string(), error.what()));
  }
  if (!document.is_object()) throw InputError(fmt::format("{}: expected a JSON object", file.string()));
  RunSummary summary{run_directory.string(), {}, {}};
  flatten(document, "", summary);
  return summary;
}

std::string summary_table_html(const std::vector<RunSummary>& runs) {
  std::vector<std::map<std::string, std::string>> columns;
  std::string header = "<tr><th>key</th>";
  for (const auto& run : runs) {
    columns.emplace_back(run.values.begin(), run.values.end());
    header += fmt::format("<th>{}</th>", escape_html(run.label));
  }
  std::string rows;
  const auto keys = row_keys(runs);
  for (std::size_t index = 0; index < keys.size(); ++index) {
    if (index == contract_summary_keys().size()) {
      rows += fmt::format("<tr class=\"group\"><th colspan=\"{}\">further figures of the runs</th></tr>\n", runs.size() + 1);
    }
    rows += table_row(keys[index], columns);
  }
  return fmt::format("<table class=\"summary\">\n<thead>{}</tr></thead>\n<tbody>\n{}</tbody>\n</table>\n", header, rows);
}

}  // namespace talus::pipeline
