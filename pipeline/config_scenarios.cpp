// [[scenario]] entries of a scene file: named variants of the base scene,
// each a set of overrides in --set's dotted-key form plus optional sweeps
// (lists of values, one run per combination). This file expands the sweeps
// into named runs and applies one run's values to the document before it is
// validated, so an override is checked exactly like a key of the file and an
// error names the override's own line. The entries' shape (name, unknown
// keys) is checked by the schema validator like any other table.
#include "pipeline/config_document.hpp"

#include <fmt/format.h>

#include <cctype>
#include <set>

namespace talus::pipeline::detail {
namespace {

// A sweep value as part of a run name: "0.4", "hertz" (strings without quotes),
// with anything but letters, digits and ".+-_" replaced by '_'.
std::string name_part(const toml::node& value) {
  std::string text = value.is_string() ? *value.value<std::string>() : node_value_text(value);
  for (char& c : text)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '+' && c != '-' && c != '_') c = '_';
  return text;
}

struct SweepAxis {
  std::string key;
  std::vector<toml::node*> values;
};

// The sweep table's axes; errors for values that are not non-empty arrays.
std::vector<SweepAxis> sweep_axes(toml::table& sweep, Diagnostics& diagnostics) {
  std::vector<SweepAxis> axes;
  for (auto&& [key, node] : sweep) {
    toml::array* list = node.as_array();
    if (!list || list->empty()) {
      diagnostics.error(node.source(), fmt::format("sweep \"{}\": expected a non-empty array of values, got {} {}", key.str(),
                                                   node_type_name(node), node_value_text(node)));
      continue;
    }
    SweepAxis axis{std::string(key.str()), {}};
    for (auto& value : *list) axis.values.push_back(&value);
    axes.push_back(std::move(axis));
  }
  return axes;
}

// The runs of one entry: the cartesian product of its sweep axes (one run without sweeps).
void expand_entry(toml::table& entry, const std::string& name, Diagnostics& diagnostics, std::vector<ExpandedScenario>& runs) {
  ExpandedScenario base{name, {}};
  if (auto* overrides = entry["overrides"].as_table())
    for (auto&& [key, node] : *overrides) base.assignments.push_back({std::string(key.str()), &node});
  std::vector<SweepAxis> axes;
  if (auto* sweep = entry["sweep"].as_table()) axes = sweep_axes(*sweep, diagnostics);
  std::vector<ExpandedScenario> product{base};
  for (const SweepAxis& axis : axes) {
    std::vector<ExpandedScenario> next;
    for (const ExpandedScenario& partial : product)
      for (toml::node* value : axis.values) {
        ExpandedScenario run = partial;
        run.name += '-';
        run.name += name_part(*value);
        run.assignments.push_back({axis.key, value});
        next.push_back(std::move(run));
      }
    product = std::move(next);
  }
  for (auto& run : product) runs.push_back(std::move(run));
}

}  // namespace

std::vector<ExpandedScenario> expand_scenarios(toml::table& root, Diagnostics& diagnostics) {
  std::vector<ExpandedScenario> runs;
  toml::array* entries = root["scenario"].as_array();
  if (!entries) return runs;  // absent, or of the wrong type (the validator says so)
  std::set<std::string> seen;
  for (auto& element : *entries) {
    toml::table* entry = element.as_table();
    const auto name = entry ? (*entry)["name"].value<std::string>() : std::nullopt;
    if (!name) continue;  // the validator reports the missing or mistyped name
    const toml::source_region& where = (*entry)["name"].node()->source();
    if (name->empty() || name->find_first_of("/\\") != std::string::npos) {
      diagnostics.error(where, fmt::format("scenario name \"{}\" must be non-empty and contain no '/' or '\\\\' (it names a "
                                           "subdirectory)", *name));
      continue;
    }
    const std::size_t first_new = runs.size();
    expand_entry(*entry, *name, diagnostics, runs);
    for (std::size_t r = first_new; r < runs.size(); ++r)
      if (!seen.insert(runs[r].name).second)
        diagnostics.error(where, fmt::format("scenario name \"{}\" is used twice (names must be unique after sweep expansion)",
                                             runs[r].name));
  }
  return runs;
}

void apply_scenario(toml::table& root, const ExpandedScenario& scenario, Diagnostics& diagnostics) {
  for (const ScenarioAssignment& assignment : scenario.assignments) {
    const std::string origin = location_text(assignment.value->source(), diagnostics.file_name());
    apply_override_node(root, assignment.key, std::move(*assignment.value), origin, diagnostics);
  }
}

}  // namespace talus::pipeline::detail
