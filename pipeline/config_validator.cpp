// Schema-driven validation of a parsed scene document: unknown keys (with the
// nearest valid key), wrong types, values out of range, unknown choices,
// missing required keys, keys that do not apply, exclusive groups and missing
// input files. Everything found is recorded; nothing stops at the first error.
#include "pipeline/config_document.hpp"
#include "pipeline/edit_distance.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace talus::pipeline::detail {
namespace {

using schema::KeySpec;
using schema::TablePresence;
using schema::TableSpec;
using schema::ValueType;

std::string quoted_list(const std::vector<std::string>& names, std::string_view quote) {
  std::string text;
  for (const auto& name : names) text += fmt::format("{}{}{}{}", text.empty() ? "" : ", ", quote, name, quote);
  return text;
}

std::string table_description(const TableSpec* spec, const std::string& shown_path) {
  if (!spec) return "the top-level table";
  if (spec->presence == TablePresence::ArrayOfTables) return fmt::format("[[{}]] entry {}", spec->path, shown_path);
  return fmt::format("[{}]", spec->path);
}

std::string expected_text(ValueType type) {
  switch (type) {
    case ValueType::Float: return "float";
    case ValueType::Float3: return "float3 (an array of 3 numbers)";
    case ValueType::Choice: return "string (a choice)";
    case ValueType::InputFile: return "string (a file path)";
    case ValueType::OutputDirectory: return "string (a directory path)";
    case ValueType::PointList2: return "an array of [x, y] points";
    default: return std::string(schema::type_name(type));
  }
}

class Validator {
 public:
  Validator(const schema::Schema& schema, std::filesystem::path base_directory, Diagnostics& diagnostics)
      : schema_(schema), base_directory_(std::move(base_directory)), diagnostics_(diagnostics) {}

  void validate_table(const toml::table& table, const TableSpec* spec, const std::string& shown_path) {
    const std::string spec_path = spec ? spec->path : "";
    for (auto&& [key, node] : table) {
      const std::string name(key.str());
      const std::string child_shown = join_path(shown_path, name);
      if (const KeySpec* key_spec = spec ? spec->key(name) : nullptr) {
        validate_value(node, *key_spec, *spec, table, child_shown);
      } else if (const TableSpec* child = schema_.table(join_path(spec_path, name))) {
        validate_child(node, key.source(), *child, child_shown);
      } else {
        report_unknown(key, spec, shown_path);
      }
    }
    for (const TableSpec* child : schema_.children(spec_path)) {
      if (child->presence == TablePresence::Always && !table.contains(child->last_name())) {
        validate_table(toml::table{}, child, join_path(shown_path, child->last_name()));
      }
    }
    if (!spec) return;
    check_missing(table, *spec, shown_path);
    check_exclusive(table, *spec, shown_path);
  }

 private:
  void type_error(const toml::node& node, const std::string& shown, ValueType expected) {
    diagnostics_.error(node.source(), fmt::format("{}: expected {}, got {} {}", shown, expected_text(expected),
                                                  node_type_name(node), node_value_text(node)));
  }

  void validate_child(const toml::node& node, const toml::source_region& key_region, const TableSpec& child,
                      const std::string& shown) {
    if (child.presence == TablePresence::Reserved) {
      diagnostics_.error(key_region, fmt::format("[{}] is not implemented yet (reserved for a later release); "
                                                 "remove it", child.path));
      return;
    }
    if (child.presence == TablePresence::ArrayOfTables) {
      const toml::array* array = node.as_array();
      if (!array || !(array->empty() || array->is_array_of_tables())) {
        const std::string hint = node.is_table() ? fmt::format(" (write [[{}]], not [{}])", child.path, child.path) : "";
        diagnostics_.error(node.source(), fmt::format("{}: expected an array of tables [[{}]], got {}{}", shown,
                                                      child.path, node_type_name(node), hint));
        return;
      }
      for (std::size_t index = 0; index < array->size(); ++index) {
        validate_table(*(*array)[index].as_table(), &child, index_path(shown, index));
      }
      return;
    }
    if (const toml::table* table = node.as_table()) {
      validate_table(*table, &child, shown);
      return;
    }
    const std::string hint = node.is_array_of_tables() ? fmt::format(" (write [{}], not [[{}]])", child.path, child.path) : "";
    diagnostics_.error(node.source(), fmt::format("{}: expected a table [{}], got {}{}", shown, child.path,
                                                  node_type_name(node), hint));
  }

  void report_unknown(const toml::key& key, const TableSpec* spec, const std::string& shown_path) {
    std::vector<std::string> candidates;
    if (spec) {
      for (const auto& key_spec : spec->keys) candidates.push_back(key_spec.name);
    }
    for (const TableSpec* child : schema_.children(spec ? spec->path : "")) candidates.push_back(child->last_name());
    const auto suggestion = nearest_name(key.str(), candidates);
    diagnostics_.error(key.source(),
                       fmt::format("unknown key '{}' in {}{}; valid keys: {}", key.str(), table_description(spec, shown_path),
                                   suggestion ? fmt::format(" (did you mean '{}'?)", *suggestion) : "",
                                   quoted_list(candidates, "")));
  }

  // The condition key's value, or its default when the file leaves it out.
  static std::optional<std::string> condition_value(const KeySpec& key, const TableSpec& spec, const toml::table& table) {
    if (auto value = table[key.applies_when->key].value<std::string>()) return value;
    const KeySpec* condition_key = spec.key(key.applies_when->key);
    if (condition_key && !table.contains(key.applies_when->key))
      if (const auto* fallback = std::get_if<std::string>(&condition_key->default_value)) return *fallback;
    return std::nullopt;
  }

  // Whether the key applies; nullopt while its condition's choice key is
  // absent without a default, or invalid (that key's own error is reported instead).
  static std::optional<bool> applies(const KeySpec& key, const TableSpec& spec, const toml::table& table) {
    if (!key.applies_when) return true;
    const auto value = condition_value(key, spec, table);
    const KeySpec* condition_key = spec.key(key.applies_when->key);
    if (!value || !condition_key) return std::nullopt;
    const auto& choices = condition_key->choices;
    if (std::find(choices.begin(), choices.end(), *value) == choices.end()) return std::nullopt;
    return *value == key.applies_when->equals;
  }

  void validate_value(const toml::node& node, const KeySpec& key, const TableSpec& spec, const toml::table& table,
                      const std::string& shown) {
    if (applies(key, spec, table) == false) {
      const toml::node* condition = table.get(key.applies_when->key);
      const std::string here = condition ? node_value_text(*condition)
                                         : fmt::format("\"{}\" by default", condition_value(key, spec, table).value_or(""));
      diagnostics_.error(node.source(), fmt::format("{} applies only when {} = \"{}\" (here {} = {})", shown,
                                                    key.applies_when->key, key.applies_when->equals, key.applies_when->key, here));
      return;
    }
    switch (key.type) {
      case ValueType::Float:
        if (!node.is_number()) return type_error(node, shown, key.type);
        return check_number(node, *node.value<double>(), key, shown);
      case ValueType::Integer:
        if (!node.is_integer()) return type_error(node, shown, key.type);
        return check_number(node, static_cast<double>(*node.value<std::int64_t>()), key, shown);
      case ValueType::Boolean:
        if (!node.is_boolean()) type_error(node, shown, key.type);
        return;
      case ValueType::String:
      case ValueType::OutputDirectory:
        if (!node.is_string()) type_error(node, shown, key.type);
        return;
      case ValueType::Choice: return check_choice(node, key, shown);
      case ValueType::Float3: return check_float3(node, key, shown);
      case ValueType::InputFile: return check_input_file(node, key, shown);
      case ValueType::PointList2: return check_points(node, key, shown);
      case ValueType::KeyTable:
        if (!node.is_table()) type_error(node, shown, key.type);
        return;
    }
  }

  void check_number(const toml::node& node, double value, const KeySpec& key, const std::string& shown) {
    if (!std::isfinite(value)) {
      diagnostics_.error(node.source(), fmt::format("{} = {} must be finite", shown, node_value_text(node)));
      return;
    }
    const bool below_minimum =
        key.minimum && (key.minimum->inclusive ? value < key.minimum->value : value <= key.minimum->value);
    const bool above_maximum =
        key.maximum && (key.maximum->inclusive ? value > key.maximum->value : value >= key.maximum->value);
    if (below_minimum) {
      diagnostics_.error(node.source(), fmt::format("{} = {} must be {} {}", shown, node_value_text(node),
                                                    key.minimum->inclusive ? ">=" : ">", key.minimum->value));
    } else if (above_maximum) {
      diagnostics_.error(node.source(), fmt::format("{} = {} must be {} {}", shown, node_value_text(node),
                                                    key.maximum->inclusive ? "<=" : "<", key.maximum->value));
    }
  }

  void check_choice(const toml::node& node, const KeySpec& key, const std::string& shown) {
    const auto* text = node.as_string();
    if (!text) return type_error(node, shown, key.type);
    if (std::find(key.choices.begin(), key.choices.end(), text->get()) != key.choices.end()) return;
    const auto suggestion = nearest_name(text->get(), key.choices);
    diagnostics_.error(node.source(), fmt::format("{} = \"{}\" is not a valid choice{}; valid choices: {}", shown,
                                                  text->get(),
                                                  suggestion ? fmt::format(" (did you mean \"{}\"?)", *suggestion) : "",
                                                  quoted_list(key.choices, "\"")));
  }

  void check_float3(const toml::node& node, const KeySpec& key, const std::string& shown) {
    const auto* array = node.as_array();
    if (!array) return type_error(node, shown, key.type);
    if (array->size() != 3) {
      diagnostics_.error(node.source(), fmt::format("{}: expected float3 (an array of 3 numbers), got an array of "
                                                    "{} element{}", shown, array->size(), array->size() == 1 ? "" : "s"));
      return;
    }
    bool all_zero = true;
    for (std::size_t index = 0; index < 3; ++index) {
      const toml::node& element = (*array)[index];
      const auto value = element.is_number() ? element.value<double>() : std::nullopt;
      if (!value || !std::isfinite(*value)) {
        diagnostics_.error(element.source(), fmt::format("{}[{}]: expected a finite number, got {} {}", shown, index,
                                                         node_type_name(element), node_value_text(element)));
        return;
      }
      all_zero = all_zero && *value == 0.0;
    }
    if (key.nonzero && all_zero) {
      diagnostics_.error(node.source(), fmt::format("{} = {} must be non-zero", shown, node_value_text(node)));
    }
  }

  // At least three points, each an array of two finite numbers.
  void check_points(const toml::node& node, const KeySpec& key, const std::string& shown) {
    const auto* array = node.as_array();
    if (!array) return type_error(node, shown, key.type);
    if (array->size() < 3) {
      diagnostics_.error(node.source(), fmt::format("{} has {} point{}: a polygon needs at least 3 [x, y] points", shown,
                                                    array->size(), array->size() == 1 ? "" : "s"));
      return;
    }
    for (std::size_t index = 0; index < array->size(); ++index) {
      const toml::node& point = (*array)[index];
      const auto* pair = point.as_array();
      bool valid = pair && pair->size() == 2;
      for (std::size_t c = 0; valid && c < 2; ++c) {
        const auto value = (*pair)[c].is_number() ? (*pair)[c].value<double>() : std::nullopt;
        valid = value && std::isfinite(*value);
      }
      if (!valid) {
        diagnostics_.error(point.source(), fmt::format("{}[{}]: expected a point [x, y] of two finite numbers, got {} {}", shown,
                                                       index, node_type_name(point), node_value_text(point)));
        return;
      }
    }
  }

  void check_input_file(const toml::node& node, const KeySpec& key, const std::string& shown) {
    const auto* text = node.as_string();
    if (!text) return type_error(node, shown, key.type);
    const std::filesystem::path written(text->get());
    if (written.empty()) {
      diagnostics_.error(node.source(), fmt::format("{} is empty: expected a file path", shown));
      return;
    }
    const auto resolved = (written.is_absolute() ? written : base_directory_ / written).lexically_normal();
    std::error_code error;
    if (std::filesystem::is_regular_file(resolved, error)) return;
    const char* problem = std::filesystem::is_directory(resolved, error) ? "is a directory, not a file" : "not found";
    diagnostics_.error(node.source(), fmt::format("{}: file {}: '{}' (resolved against the config file's folder: "
                                                  "'{}')", shown, problem, written.string(), resolved.string()));
  }

  void check_missing(const toml::table& table, const TableSpec& spec, const std::string& shown_path) {
    for (const auto& key : spec.keys) {
      if (!key.required || table.contains(key.name) || applies(key, spec, table) != true) continue;
      const std::string condition =
          key.applies_when ? fmt::format(" (required when {} = \"{}\")", key.applies_when->key, key.applies_when->equals)
                           : "";
      diagnostics_.error(table.source(), fmt::format("missing required key {}{}", join_path(shown_path, key.name), condition));
    }
  }

  void check_exclusive(const toml::table& table, const TableSpec& spec, const std::string& shown_path) {
    for (const auto& group : spec.exactly_one_of) {
      std::vector<const toml::node*> present;
      for (const auto& name : group.keys) {
        if (const toml::node* node = table.get(name)) present.push_back(node);
      }
      std::string names;
      for (std::size_t index = 0; index < group.keys.size(); ++index) {
        names += (index == 0 ? "" : index + 1 == group.keys.size() ? " or " : ", ") + group.keys[index];
      }
      if (present.size() > 1) {
        diagnostics_.error(present[1]->source(), fmt::format("{}: give either {}, not both", shown_path, names));
      } else if (present.empty()) {
        diagnostics_.error(table.source(), fmt::format("{}: give one of {}", shown_path, names));
      }
    }
  }

  const schema::Schema& schema_;
  std::filesystem::path base_directory_;
  Diagnostics& diagnostics_;
};

}  // namespace

void validate_document(const toml::table& root, const schema::Schema& schema,
                       const std::filesystem::path& base_directory, Diagnostics& diagnostics) {
  Validator(schema, base_directory, diagnostics).validate_table(root, nullptr, "");
}

}  // namespace talus::pipeline::detail
