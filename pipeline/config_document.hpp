// Internal to pipeline/config_*.cpp: the steps from a parsed TOML document to
// a SceneConfig, and the diagnostics they collect. This is the only header
// that includes toml++; no public header includes it (config.hpp must stay
// parser-free), so include it from .cpp files only.
#pragma once

#include "pipeline/config.hpp"
#include "pipeline/config_schema.hpp"

#include <toml++/toml.h>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace talus::pipeline::detail {

// Prefix of the source path of nodes created by a --set override: their
// location is that path itself ("--set KEY=VALUE") instead of a file position.
inline constexpr std::string_view override_source_prefix = "--set ";

// "FILE:LINE:COLUMN", the override text, or `fallback` for nodes without a source.
std::string location_text(const toml::source_region& region, std::string_view fallback);

class Diagnostics {
 public:
  explicit Diagnostics(std::string file_name) : file_name_(std::move(file_name)) {}

  void error(const toml::source_region& region, std::string message);
  void error_at(std::string location, std::string message);
  void warning(const toml::source_region& region, std::string message);

  const std::string& file_name() const { return file_name_; }
  bool has_errors() const { return !errors_.empty(); }
  // The errors sorted by position: whole-file ones first, then by line and
  // column, overrides last (toml++ visits keys alphabetically, not in order).
  std::vector<ConfigDiagnostic> take_errors();
  std::vector<std::string> take_warnings() { return std::move(warnings_); }

 private:
  std::string file_name_;
  std::vector<ConfigDiagnostic> errors_;
  std::vector<std::string> warnings_;
};

// Name of a node's TOML type for messages ("float", "table", ...).
std::string_view node_type_name(const toml::node& node);

// Display of a value for messages ("-0.1", "\"hertzian\"", "[0.0, 0.0, 0.0]").
std::string node_value_text(const toml::node& node);

// Applies "KEY=VALUE" overrides to the document (config_overrides.cpp).
void apply_overrides(toml::table& root, const std::vector<std::string>& overrides, Diagnostics& diagnostics);

// Applies one override whose value is a node of the file (a [[scenario]]
// entry's): moved into the document, it keeps its position, so diagnostics
// about it name the file and line. `origin` locates errors in the key path.
void apply_override_node(toml::table& root, const std::string& key, toml::node&& value, const std::string& origin,
                         Diagnostics& diagnostics);

// One run of a [[scenario]] entry after sweep expansion: its name and the
// (key, value node) pairs to apply; the nodes live in the document's
// [[scenario]] array (config_scenarios.cpp).
struct ScenarioAssignment {
  std::string key;
  toml::node* value = nullptr;
};
struct ExpandedScenario {
  std::string name;
  std::vector<ScenarioAssignment> assignments;  // overrides first, then one value per sweep key
};

// The scenarios of the document, sweeps expanded; shape errors of the
// overrides and sweeps, duplicate and invalid names are reported.
std::vector<ExpandedScenario> expand_scenarios(toml::table& root, Diagnostics& diagnostics);

// Applies a scenario's assignments to the document (each value moved out of its entry).
void apply_scenario(toml::table& root, const ExpandedScenario& scenario, Diagnostics& diagnostics);

// Checks types, ranges, choices, unknown and missing keys against the schema
// (config_validator.cpp). Input files are looked up relative to base_directory.
void validate_document(const toml::table& root, const schema::Schema& schema,
                       const std::filesystem::path& base_directory, Diagnostics& diagnostics);

// Fills in defaults and makes input paths absolute, in place (config_resolver.cpp).
// Skips anything of the wrong type (validate_document reported it).
void fill_defaults(toml::table& root, const schema::Schema& schema, const std::filesystem::path& base_directory);

// The rules between keys (config_cross_checks.cpp), on the filled document.
void check_cross_fields(const toml::table& root, Diagnostics& diagnostics);

// The filled document as TOML text, in schema order (config_resolver.cpp).
std::string resolved_toml_text(const toml::table& root, const schema::Schema& schema);

// The filled, valid document as typed structs (config_reader.cpp).
SceneConfig read_scene_config(const toml::table& root);

// The location of every value, by dotted key (config_reader.cpp).
void collect_locations(const toml::table& root, std::string_view file_name,
                       std::map<std::string, std::string, std::less<>>& locations);

// Dotted display path of a child: join_path("contact", "ball_wall"), or
// "ball[2]" for an entry of an array of tables.
std::string join_path(std::string_view parent, std::string_view name);
std::string index_path(std::string_view array_path, std::size_t index);

}  // namespace talus::pipeline::detail
