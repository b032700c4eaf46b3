// From a scene file to a SceneConfig: parse, apply --set overrides, validate
// against the schema, fill defaults, cross-check, then convert. Every problem
// is collected first and thrown together as one ConfigError. Also home of the
// diagnostics helpers the other config_*.cpp files share.
#include "pipeline/config_document.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <tuple>

namespace talus::pipeline {
namespace detail {

std::string location_text(const toml::source_region& region, std::string_view fallback) {
  if (!region.path || region.begin.line == 0) return std::string(fallback);
  const std::string& path = *region.path;
  if (path.starts_with(override_source_prefix)) return path;
  return fmt::format("{}:{}:{}", path, region.begin.line, region.begin.column);
}

void Diagnostics::error(const toml::source_region& region, std::string message) {
  ConfigDiagnostic diagnostic{location_text(region, file_name_), std::move(message)};
  if (region.path && !region.path->starts_with(override_source_prefix)) {
    diagnostic.line = region.begin.line;
    diagnostic.column = region.begin.column;
  }
  errors_.push_back(std::move(diagnostic));
}

std::vector<ConfigDiagnostic> Diagnostics::take_errors() {
  auto order = [](const ConfigDiagnostic& diagnostic) {
    const bool from_override = diagnostic.location.starts_with(override_source_prefix);
    return std::tuple(from_override, diagnostic.line, diagnostic.column);
  };
  std::stable_sort(errors_.begin(), errors_.end(),
                   [&](const auto& first, const auto& second) { return order(first) < order(second); });
  return std::move(errors_);
}

void Diagnostics::error_at(std::string location, std::string message) {
  errors_.push_back({std::move(location), std::move(message)});
}

void Diagnostics::warning(const toml::source_region& region, std::string message) {
  warnings_.push_back(location_text(region, file_name_) + ": warning: " + message);
}

std::string_view node_type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "table";
    case toml::node_type::array: return "array";
    case toml::node_type::string: return "string";
    case toml::node_type::integer: return "integer";
    case toml::node_type::floating_point: return "float";
    case toml::node_type::boolean: return "boolean";
    case toml::node_type::date: return "date";
    case toml::node_type::time: return "time";
    case toml::node_type::date_time: return "date-time";
    case toml::node_type::none: break;
  }
  return "nothing";
}

std::string node_value_text(const toml::node& node) {
  if (const auto* number = node.as_floating_point()) return schema::toml_float(number->get());
  if (const auto* number = node.as_integer()) return fmt::format("{}", number->get());
  if (const auto* text = node.as_string()) return schema::toml_string(text->get());
  if (const auto* array = node.as_array()) {
    std::string result;
    for (const auto& element : *array) result += (result.empty() ? "" : ", ") + node_value_text(element);
    return "[" + result + "]";
  }
  std::ostringstream stream;
  stream << toml::toml_formatter{node};
  return stream.str();
}

std::string join_path(std::string_view parent, std::string_view name) {
  return parent.empty() ? std::string(name) : fmt::format("{}.{}", parent, name);
}

std::string index_path(std::string_view array_path, std::size_t index) {
  return fmt::format("{}[{}]", array_path, index);
}

}  // namespace detail

namespace {

std::string join_diagnostics(const std::vector<ConfigDiagnostic>& diagnostics) {
  std::string text;
  for (const auto& diagnostic : diagnostics) {
    if (!text.empty()) text += '\n';
    text += diagnostic.text();
  }
  return text;
}

toml::table parse_document(std::string_view text, const std::string& file_name) {
  try {
    return toml::parse(text, std::string_view(file_name));
  } catch (const toml::parse_error& error) {
    const auto& region = error.source();
    throw ConfigError({{detail::location_text(region, file_name), "TOML syntax: " + std::string(error.description()),
                        region.begin.line, region.begin.column}});
  }
}

std::filesystem::path base_directory_of(const std::filesystem::path& source_name) {
  std::error_code ignored;
  const auto absolute = std::filesystem::absolute(source_name, ignored);
  return (absolute.empty() ? source_name : absolute).parent_path();
}

}  // namespace

ConfigError::ConfigError(std::vector<ConfigDiagnostic> diagnostics)
    : InputError(join_diagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

namespace {

// Applies the named scenario's values (or reports the name as unknown); returns every scenario name.
std::vector<std::string> select_scenario(toml::table& root, const std::optional<std::string>& scenario,
                                         detail::Diagnostics& diagnostics) {
  const auto scenarios = detail::expand_scenarios(root, diagnostics);
  std::vector<std::string> names;
  for (const auto& run : scenarios) names.push_back(run.name);
  if (!scenario) return names;
  for (const auto& run : scenarios)
    if (run.name == *scenario) {
      detail::apply_scenario(root, run, diagnostics);
      return names;
    }
  std::string list;
  for (const auto& name : names) list += (list.empty() ? "" : ", ") + name;
  diagnostics.error_at(diagnostics.file_name(), fmt::format("no [[scenario]] named '{}'; scenarios: {}", *scenario,
                                                            list.empty() ? "(none in this file)" : list));
  return names;
}

}  // namespace

SceneConfig parse_scene_config(std::string_view text, const std::filesystem::path& source_name,
                               const std::vector<std::string>& overrides, const std::optional<std::string>& scenario) {
  const std::string file_name = source_name.string();
  const auto& schema = schema::scene_schema();
  const auto base_directory = base_directory_of(source_name);
  detail::Diagnostics diagnostics(file_name);
  toml::table root = parse_document(text, file_name);

  std::vector<std::string> scenario_names = select_scenario(root, scenario, diagnostics);
  detail::apply_overrides(root, overrides, diagnostics);
  detail::validate_document(root, schema, base_directory, diagnostics);
  std::map<std::string, std::string, std::less<>> locations;
  detail::collect_locations(root, file_name, locations);
  detail::fill_defaults(root, schema, base_directory);
  detail::check_cross_fields(root, diagnostics);
  if (diagnostics.has_errors()) throw ConfigError(diagnostics.take_errors());

  root.erase("scenario");  // a scenario's resolved config is a scene of its own
  SceneConfig config = detail::read_scene_config(root);
  config.scenario_names = std::move(scenario_names);
  config.scenario = scenario;
  config.source_file = source_name;
  config.resolved_toml = detail::resolved_toml_text(root, schema);
  config.warnings = diagnostics.take_warnings();
  config.locations = std::move(locations);
  return config;
}

SceneConfig load_scene_config(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                              const std::optional<std::string>& scenario) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream) {
    const char* reason = std::filesystem::exists(file) ? "cannot be read" : "does not exist";
    throw InputError(fmt::format("config file '{}' {}", file.string(), reason));
  }
  std::ostringstream text;
  text << stream.rdbuf();
  return parse_scene_config(text.str(), file, overrides, scenario);
}

std::optional<std::string> validate_time_step(const SceneConfig& config, double critical_dt) {
  if (!config.time.dt) return std::nullopt;
  if (critical_dt > 0.0 && *config.time.dt < critical_dt) return std::nullopt;
  const auto found = config.locations.find("time.dt");
  const std::string location = found != config.locations.end() ? found->second : config.source_file.string();
  return fmt::format(
      "{}: time.dt = {} s must be below the stable limit {} s (the critical time step of the stiffest "
      "contact); lower it, or leave dt out to use time.safety_factor = {} of the limit",
      location, *config.time.dt, critical_dt, config.time.safety_factor);
}

double effective_time_step(const SceneConfig& config, double critical_dt) {
  return config.time.dt ? *config.time.dt : config.time.safety_factor * critical_dt;
}

std::string config_reference_markdown() { return schema::schema_markdown(schema::scene_schema()); }

}  // namespace talus::pipeline
