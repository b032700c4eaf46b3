// The resolved config: defaults from the schema filled into the document
// (string defaults may name other values, "{scene.name}", or the entry index,
// "{index}"), input paths made absolute, and the result written back as TOML
// in schema order. `talus run` stores that text as resolved_config.toml, so a
// run records every value it used, including those nobody wrote down.
#include "pipeline/config_document.hpp"

#include <fmt/format.h>

namespace talus::pipeline::detail {
namespace {

using schema::KeySpec;
using schema::TablePresence;
using schema::TableSpec;
using schema::ValueType;

// Expands "{dotted.path}" and "{index}"; nullopt when a named value is missing.
std::optional<std::string> expand_template(const std::string& text, const toml::table& root,
                                           std::optional<std::size_t> index) {
  std::string result;
  std::size_t position = 0;
  while (position < text.size()) {
    const auto open = text.find('{', position);
    if (open == std::string::npos) break;
    const auto close = text.find('}', open);
    if (close == std::string::npos) break;
    result += text.substr(position, open - position);
    const std::string name = text.substr(open + 1, close - open - 1);
    if (name == "index") {
      if (!index) return std::nullopt;
      result += std::to_string(*index);
    } else {
      const auto value = toml::at_path(root, name).value<std::string>();
      if (!value) return std::nullopt;
      result += *value;
    }
    position = close + 1;
  }
  return result + text.substr(std::min(position, text.size()));
}

bool condition_holds(const KeySpec& key, const toml::table& table) {
  return !key.applies_when || table[key.applies_when->key].value<std::string>() == key.applies_when->equals;
}

void insert_default(toml::table& table, const KeySpec& key, const toml::table& root, std::optional<std::size_t> index) {
  const auto& value = key.default_value;
  if (const auto* number = std::get_if<double>(&value)) table.insert(key.name, *number);
  if (const auto* integer = std::get_if<std::int64_t>(&value)) table.insert(key.name, *integer);
  if (const auto* flag = std::get_if<bool>(&value)) table.insert(key.name, *flag);
  if (const auto* vector = std::get_if<std::array<double, 3>>(&value)) {
    table.insert(key.name, toml::array{(*vector)[0], (*vector)[1], (*vector)[2]});
  }
  if (const auto* text = std::get_if<std::string>(&value)) {
    if (const auto expanded = expand_template(*text, root, index)) table.insert(key.name, *expanded);
  }
}

class Filler {
 public:
  Filler(const schema::Schema& schema, toml::table& root, std::filesystem::path base_directory)
      : schema_(schema), root_(root), base_directory_(std::move(base_directory)) {}

  void fill_children(toml::table& table, const std::string& spec_path) {
    for (const TableSpec* child : schema_.children(spec_path)) {
      const std::string name = child->last_name();
      if (!table.contains(name) && child->presence == TablePresence::Always) table.insert(name, toml::table{});
      toml::node* node = table.get(name);
      if (!node) continue;
      if (child->presence == TablePresence::ArrayOfTables) {
        if (auto* array = node->as_array()) {
          for (std::size_t index = 0; index < array->size(); ++index) {
            if (auto* entry = (*array)[index].as_table()) fill_table(*entry, *child, index);
          }
        }
      } else if (auto* child_table = node->as_table()) {
        fill_table(*child_table, *child, std::nullopt);
      }
    }
  }

 private:
  void fill_table(toml::table& table, const TableSpec& spec, std::optional<std::size_t> index) {
    for (const auto& key : spec.keys) {
      if (auto* text = table[key.name].as_string(); text && key.type == ValueType::InputFile) {
        const std::filesystem::path written(text->get());
        if (!written.empty() && written.is_relative()) text->get() = (base_directory_ / written).lexically_normal().string();
      }
      if (!table.contains(key.name) && key.has_default() && condition_holds(key, table)) {
        insert_default(table, key, root_, index);
      }
    }
    fill_children(table, spec.path);
  }

  const schema::Schema& schema_;
  toml::table& root_;
  std::filesystem::path base_directory_;
};

std::string value_text(const toml::node& node, ValueType type) {
  switch (type) {
    case ValueType::Float: return schema::toml_float(*node.value<double>());
    case ValueType::Integer: return fmt::format("{}", *node.value<std::int64_t>());
    case ValueType::Boolean: return *node.value<bool>() ? "true" : "false";
    case ValueType::Float3: {
      const auto& array = *node.as_array();
      return fmt::format("[{}, {}, {}]", schema::toml_float(*array[0].value<double>()),
                         schema::toml_float(*array[1].value<double>()), schema::toml_float(*array[2].value<double>()));
    }
    case ValueType::PointList2: {
      std::string points;
      for (const auto& point : *node.as_array()) {
        const auto& pair = *point.as_array();
        points += fmt::format("{}[{}, {}]", points.empty() ? "" : ", ", schema::toml_float(*pair[0].value<double>()),
                              schema::toml_float(*pair[1].value<double>()));
      }
      return "[" + points + "]";
    }
    default: return schema::toml_string(*node.value<std::string>());
  }
}

void emit_children(std::string& text, const toml::table& table, const schema::Schema& schema, const std::string& path);

void emit_table(std::string& text, const toml::table& table, const schema::Schema& schema, const TableSpec& spec,
                bool array_entry) {
  std::string lines;
  for (const auto& key : spec.keys) {
    if (const toml::node* node = table.get(key.name)) lines += fmt::format("{} = {}\n", key.name, value_text(*node, key.type));
  }
  if (array_entry) {
    text += fmt::format("\n[[{}]]\n", spec.path);
  } else if (!lines.empty() || spec.presence != TablePresence::Always) {
    text += fmt::format("\n[{}]\n", spec.path);
  }
  text += lines;
  emit_children(text, table, schema, spec.path);
}

void emit_children(std::string& text, const toml::table& table, const schema::Schema& schema, const std::string& path) {
  for (const TableSpec* child : schema.children(path)) {
    const toml::node* node = table.get(child->last_name());
    if (!node) continue;
    if (const auto* array = node->as_array()) {
      for (const auto& entry : *array) emit_table(text, *entry.as_table(), schema, *child, true);
    } else {
      emit_table(text, *node->as_table(), schema, *child, false);
    }
  }
}

}  // namespace

void fill_defaults(toml::table& root, const schema::Schema& schema, const std::filesystem::path& base_directory) {
  Filler(schema, root, base_directory).fill_children(root, "");
}

std::string resolved_toml_text(const toml::table& root, const schema::Schema& schema) {
  std::string text = "# Resolved scene configuration written by talus " TALUS_VERSION
                     ": every default filled in,\n# input paths absolute. `talus run` accepts it as it is.\n";
  emit_children(text, root, schema, "");
  return text;
}

}  // namespace talus::pipeline::detail
