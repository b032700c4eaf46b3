// The declarative schema of a Talus scene file: every table and key with its
// type, default, unit, allowed range or choices and a one-line description.
// It is the single source for validation (config_validator.cpp), for the
// resolved config with defaults filled in (config_resolver.cpp) and for the
// key-by-key reference configs/README.md (schema_markdown.cpp), so the three
// cannot disagree. Free of toml++ so that documentation code needs no parser.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace talus::pipeline::schema {

enum class ValueType {
  Float,            // a TOML float or integer, finite
  Integer,          // a TOML integer
  Boolean,
  String,
  Float3,           // an array of exactly three numbers
  Choice,           // a string out of KeySpec::choices
  InputFile,        // a path to an existing file, relative to the config file's folder
  OutputDirectory,  // a path to a directory to create, relative to the working directory
  PointList2,       // an array of at least three [x, y] pairs of numbers (a polygon)
  KeyTable,         // an inline table of quoted dotted keys to values ([[scenario]] overrides and sweeps)
};

// One side of an allowed range.
struct Bound {
  double value = 0.0;
  bool inclusive = true;
};
inline Bound at_least(double value) { return {value, true}; }
inline Bound above(double value) { return {value, false}; }
inline Bound at_most(double value) { return {value, true}; }
inline Bound below(double value) { return {value, false}; }

// The value of a key the file leaves out. A string default may name other
// resolved values: "{scene.name}" or "{material[0].name}" (a dotted path, see
// --set) and "{index}" (the entry's position in an array of tables).
using DefaultValue =
    std::variant<std::monostate, double, std::int64_t, bool, std::string, std::array<double, 3>>;

// The key applies only when a sibling choice key has the given value; a key
// that does not apply must be absent, and `required` means "when it applies".
struct Condition {
  std::string key;
  std::string equals;
};

struct KeySpec {
  std::string name;
  ValueType type = ValueType::Float;
  std::string unit;  // SI; empty for dimensionless values
  bool required = false;
  DefaultValue default_value;  // std::monostate: optional without default
  std::optional<Bound> minimum;
  std::optional<Bound> maximum;
  std::vector<std::string> choices;  // for ValueType::Choice
  bool nonzero = false;              // for ValueType::Float3: not all components zero
  std::optional<Condition> applies_when;
  std::string doc;

  bool has_default() const { return !std::holds_alternative<std::monostate>(default_value); }
};

enum class TablePresence {
  Always,         // created with its defaults when the file leaves it out
  Optional,       // absent means the feature is off (and never constructed)
  ArrayOfTables,  // [[name]], zero or more entries
  Reserved,       // declared for a later release; present is an error
};

// Keys of one table of which exactly one must be given.
struct ExclusiveGroup {
  std::vector<std::string> keys;
};

struct TableSpec {
  std::string path;  // dotted, e.g. "contact.ball_wall"
  TablePresence presence = TablePresence::Always;
  std::string doc;
  std::vector<KeySpec> keys;
  std::vector<ExclusiveGroup> exactly_one_of;

  const KeySpec* key(std::string_view name) const;
  std::string last_name() const;  // "ball_wall" for "contact.ball_wall"
};

struct Schema {
  std::vector<TableSpec> tables;         // parents before children, in document order
  std::vector<std::string> cross_checks; // human-readable rules checked in config_cross_checks.cpp

  const TableSpec* table(std::string_view path) const;
  // Direct sub-tables of `path` ("" for the top level), in declaration order.
  std::vector<const TableSpec*> children(std::string_view path) const;
};

// The schema of a Talus scene file.
const Schema& scene_schema();

// TOML spellings, shared by the resolved config and the documentation.
std::string toml_float(double value);         // shortest round-trip form, always a TOML float
std::string toml_string(std::string_view text);  // a basic (double-quoted) string
std::string toml_default(const DefaultValue& value);
std::string_view type_name(ValueType type);

// The key-by-key reference, as committed in configs/README.md.
std::string schema_markdown(const Schema& schema);

}  // namespace talus::pipeline::schema
