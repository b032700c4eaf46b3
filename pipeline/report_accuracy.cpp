// The accuracy study in `talus report` (issue 8): a directory written by
// `talus bench accuracy` (it holds accuracy_study.json) given to the report
// becomes one section per knob: its table (from accuracy_study.json) and its
// figure (accuracy_KNOB.png, embedded as base64), with a note for a knob that
// was not run. Section ids: "accuracy-KNOB".
#include "pipeline/errors.hpp"
#include "pipeline/report.hpp"
#include "pipeline/report_figures.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace talus::pipeline::report {
namespace {

using Json = nlohmann::json;

std::string number_cell(const Json& value, const char* format = "{:.3g}") {
  return value.is_number() ? fmt::format(fmt::runtime(format), value.get<double>()) : "\u2014";
}

std::string percent_cell(const Json& value) {
  return value.is_number() ? fmt::format("{:.3g} %", 100.0 * value.get<double>()) : "\u2014";
}

std::string knob_table(const Json& knob) {
  const Json& settings = knob.at("settings");
  std::string head = "<tr><th>setting</th><th>run-out wall, s</th><th>whole run CPU, s</th><th>steps</th><th>entered-mass L1 / total</th><th>\u0394 first entry, s</th>"
                     "<th>\u0394 run-out (95 %), s</th><th>\u0394 travel angle, \u00b0</th>";
  for (const auto& a : settings.at(0).at("analytic")) head += fmt::format("<th>{} error</th>", escape_html(a.at("name").get<std::string>()));
  std::string rows;
  for (const auto& s : settings) {
    const Json& o = s.at("outcome");
    const Json& d = s.at("differences");
    std::string label = s.at("label").get<std::string>();
    if (s.at("reference").get<bool>()) label += " (reference)";
    if (s.at("scene_default").get<bool>()) label += " (default)";
    if (s.contains("error") && !s.at("error").get<std::string>().empty()) label += " (failed: " + s.at("error").get<std::string>() + ")";
    rows += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>", escape_html(label),
                        number_cell(o.at("wall_time_s"), "{:.1f}"), number_cell(s.at("cpu_seconds"), "{:.1f}"), number_cell(o.at("steps"), "{:.0f}"), number_cell(d.at("entered_mass_l1")),
                        number_cell(d.at("first_entry_time_s")), number_cell(d.at("runout_duration_95_s")), number_cell(d.at("travel_angle_deg")));
    for (const auto& a : s.at("analytic")) rows += fmt::format("<td>{}</td>", percent_cell(a.at("relative_error")));
    rows += "</tr>\n";
  }
  return fmt::format("<table>\n<thead>{}</tr></thead>\n<tbody>\n{}</tbody>\n</table>\n", head, rows);
}

std::string read_bytes(const std::filesystem::path& file) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw InputError(fmt::format("cannot read '{}' of the accuracy study", file.string()));
  std::ostringstream bytes;
  bytes << stream.rdbuf();
  return bytes.str();
}

Json read_study(const std::filesystem::path& directory) {
  const auto file = directory / "accuracy_study.json";
  try {
    return Json::parse(read_bytes(file));
  } catch (const Json::exception& error) {
    throw InputError(fmt::format("'{}' is not an accuracy study: {}", file.string(), error.what()));
  }
}

}  // namespace

bool is_accuracy_study(const std::filesystem::path& directory) {
  return std::filesystem::exists(directory / "accuracy_study.json") && !std::filesystem::exists(directory / "summary.json");
}

std::vector<Figure> accuracy_study_figures(const std::filesystem::path& directory) {
  const Json study = read_study(directory);
  std::vector<Figure> figures;
  for (const auto& knob : study.at("knobs")) {
    const std::string name = knob.at("name").get<std::string>(), description = knob.at("description").get<std::string>();
    Figure figure{"accuracy-" + name, "Accuracy and cost: " + description,
                  fmt::format("Each setting of the knob against the reference setting {} (the others at the scene's values), measured {} on {} "
                              "(load average {} at the start); from {}.",
                              knob.at("reference").get<std::string>(), study.at("date_utc").get<std::string>(),
                              study.at("machine").get<std::string>(), study.at("load_average_start").get<std::string>(),
                              (directory / "accuracy_study.json").string()),
                  ""};
    const std::string unavailable = knob.at("unavailable").get<std::string>();
    if (!unavailable.empty()) {
      figure.body = note_html("Not run: " + unavailable + ".");
    } else {
      figure.body = image_html(read_bytes(directory / knob.at("figure").get<std::string>()), figure.title) + knob_table(knob);
    }
    figures.push_back(std::move(figure));
  }
  return figures;
}

}  // namespace talus::pipeline::report
