// Look-ups in the schema and the TOML spellings of values, shared by the
// resolved-config writer and the documentation generator (so a default reads
// the same in configs/README.md as in resolved_config.toml).
#include "pipeline/config_schema.hpp"

#include <fmt/format.h>

#include <cmath>

namespace talus::pipeline::schema {

const KeySpec* TableSpec::key(std::string_view name) const {
  for (const auto& candidate : keys) {
    if (candidate.name == name) return &candidate;
  }
  return nullptr;
}

std::string TableSpec::last_name() const {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

const TableSpec* Schema::table(std::string_view path) const {
  for (const auto& candidate : tables) {
    if (candidate.path == path) return &candidate;
  }
  return nullptr;
}

std::vector<const TableSpec*> Schema::children(std::string_view path) const {
  std::vector<const TableSpec*> result;
  for (const auto& candidate : tables) {
    const std::string_view child = candidate.path;
    if (path.empty()) {
      if (child.find('.') == std::string_view::npos) result.push_back(&candidate);
    } else if (child.size() > path.size() + 1 && child.substr(0, path.size()) == path &&
               child[path.size()] == '.' &&
               child.substr(path.size() + 1).find('.') == std::string_view::npos) {
      result.push_back(&candidate);
    }
  }
  return result;
}

std::string toml_float(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::string text = fmt::format("{}", value);
  if (text.find_first_of(".eE") == std::string::npos) text += ".0";
  return text;
}

std::string toml_string(std::string_view text) {
  std::string result = "\"";
  for (const char character : text) {
    switch (character) {
      case '"': result += "\\\""; break;
      case '\\': result += "\\\\"; break;
      case '\n': result += "\\n"; break;
      case '\t': result += "\\t"; break;
      case '\r': result += "\\r"; break;
      default:
        if (static_cast<unsigned char>(character) < 0x20 || character == 0x7f) {
          result += fmt::format("\\u{:04X}", static_cast<unsigned>(static_cast<unsigned char>(character)));
        } else {
          result += character;
        }
    }
  }
  return result + "\"";
}

std::string toml_default(const DefaultValue& value) {
  struct Visitor {
    std::string operator()(std::monostate) const { return ""; }
    std::string operator()(double number) const { return toml_float(number); }
    std::string operator()(std::int64_t number) const { return fmt::format("{}", number); }
    std::string operator()(bool flag) const { return flag ? "true" : "false"; }
    std::string operator()(const std::string& text) const { return toml_string(text); }
    std::string operator()(const std::array<double, 3>& vector) const {
      return fmt::format("[{}, {}, {}]", toml_float(vector[0]), toml_float(vector[1]), toml_float(vector[2]));
    }
  };
  return std::visit(Visitor{}, value);
}

std::string_view type_name(ValueType type) {
  switch (type) {
    case ValueType::Float: return "float";
    case ValueType::Integer: return "integer";
    case ValueType::Boolean: return "boolean";
    case ValueType::String: return "string";
    case ValueType::Float3: return "float3";
    case ValueType::Choice: return "choice";
    case ValueType::InputFile: return "file path";
    case ValueType::OutputDirectory: return "directory path";
    case ValueType::PointList2: return "points";
    case ValueType::KeyTable: return "table of dotted keys";
  }
  return "?";
}

}  // namespace talus::pipeline::schema
