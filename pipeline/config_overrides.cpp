// `--set KEY=VALUE` overrides, applied to the parsed document before
// validation so an override is checked exactly like the file. KEY is a dotted
// path whose segments may carry zero-based indices into arrays (of tables):
// `contact.ball_wall.friction`, `ball[0].radius`. VALUE is parsed as a TOML
// value (fallback: a string). Every node an override creates carries the
// source path "--set KEY=VALUE", so diagnostics about it name the override.
#include "pipeline/config_document.hpp"

#include <fmt/format.h>

#include <cctype>

namespace talus::pipeline::detail {
namespace {

struct PathSegment {
  std::string name;
  std::vector<std::size_t> indices;
};

bool is_bare_key_character(char character) {
  return std::isalnum(static_cast<unsigned char>(character)) != 0 || character == '_' || character == '-';
}

// Parses "a.b[2].c"; nullopt when malformed.
std::optional<std::vector<PathSegment>> parse_key_path(std::string_view key) {
  std::vector<PathSegment> segments;
  std::size_t position = 0;
  while (true) {
    PathSegment segment;
    while (position < key.size() && is_bare_key_character(key[position])) segment.name += key[position++];
    if (segment.name.empty()) return std::nullopt;
    while (position < key.size() && key[position] == '[') {
      const std::size_t close = key.find(']', position);
      const std::string_view digits = key.substr(position + 1, close == std::string_view::npos ? 0 : close - position - 1);
      if (close == std::string_view::npos || digits.empty() || digits.size() > 9) return std::nullopt;
      for (const char digit : digits) {
        if (!std::isdigit(static_cast<unsigned char>(digit))) return std::nullopt;
      }
      segment.indices.push_back(std::stoul(std::string(digits)));
      position = close + 1;
    }
    segments.push_back(std::move(segment));
    if (position == key.size()) return segments;
    if (key[position] != '.') return std::nullopt;
    ++position;
  }
}

std::string trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return std::string(text.substr(first, last - first + 1));
}

// A one-key document whose "v" is VALUE as TOML, or VALUE as a string; its
// nodes carry `origin` as their source path.
toml::table parse_value(const std::string& value, const std::string& origin) {
  try {
    toml::table document = toml::parse("v = " + value, std::string_view(origin));
    if (document.size() == 1 && document.contains("v")) return document;
  } catch (const toml::parse_error&) {
  }
  return toml::parse("v = " + schema::toml_string(value), std::string_view(origin));
}

void insert_node(toml::table& table, const std::string& name, toml::node& node) {
  toml::key key(name, node.source());
  node.visit([&](auto& concrete) { table.insert_or_assign(std::move(key), std::move(concrete)); });
}

void replace_element(toml::array& array, std::size_t index, toml::node& node) {
  node.visit([&](auto& concrete) { array.replace(array.cbegin() + static_cast<std::ptrdiff_t>(index), std::move(concrete)); });
}

class OverrideApplier {
 public:
  OverrideApplier(std::string origin, toml::table value_document, Diagnostics& diagnostics)
      : origin_(std::move(origin)), value_document_(std::move(value_document)), diagnostics_(diagnostics) {}

  void apply(toml::table& root, const std::vector<PathSegment>& segments) {
    toml::table* current = &root;
    for (std::size_t index = 0; index < segments.size() && current; ++index) {
      const bool last = index + 1 == segments.size();
      current = segments[index].indices.empty() ? step_into_table(*current, segments[index], last)
                                                : step_into_array(*current, segments[index], last);
    }
  }

 private:
  toml::node& value() { return *value_document_.get("v"); }
  void fail(std::string message) { diagnostics_.error_at(origin_, std::move(message)); }

  toml::table* step_into_table(toml::table& table, const PathSegment& segment, bool last) {
    shown_path_ = join_path(shown_path_, segment.name);
    if (last) {
      insert_node(table, segment.name, value());
      return nullptr;
    }
    toml::node* child = table.get(segment.name);
    if (!child) {
      toml::table created = toml::parse("v = {}", std::string_view(origin_));
      insert_node(table, segment.name, *created.get("v"));
      child = table.get(segment.name);
    }
    if (auto* child_table = child->as_table()) return child_table;
    if (child->is_array_of_tables()) {
      fail(fmt::format("'{}' is an array of tables; pick an entry with a zero-based index in brackets, e.g. {}[0]",
                       shown_path_, shown_path_));
    } else {
      fail(fmt::format("'{}' is a {}, not a table", shown_path_, node_type_name(*child)));
    }
    return nullptr;
  }

  toml::table* step_into_array(toml::table& table, const PathSegment& segment, bool last) {
    shown_path_ = join_path(shown_path_, segment.name);
    toml::node* child = table.get(segment.name);
    toml::array* array = child ? child->as_array() : nullptr;
    if (!array) {
      fail(child ? fmt::format("'{}' is a {}, not an array", shown_path_, node_type_name(*child))
                 : fmt::format("'{}' has no entries to index (the file defines none)", shown_path_));
      return nullptr;
    }
    for (std::size_t position = 0; position < segment.indices.size(); ++position) {
      const std::size_t index = segment.indices[position];
      if (index >= array->size()) {
        fail(fmt::format("index {} is out of range: '{}' has {} entr{}", index, shown_path_, array->size(),
                         array->size() == 1 ? "y" : "ies"));
        return nullptr;
      }
      shown_path_ = index_path(shown_path_, index);
      const bool final_index = position + 1 == segment.indices.size();
      if (final_index && last) {
        replace_element(*array, index, value());
        return nullptr;
      }
      toml::node& element = (*array)[index];
      if (final_index) {
        if (auto* element_table = element.as_table()) return element_table;
        fail(fmt::format("'{}' is a {}, not a table", shown_path_, node_type_name(element)));
        return nullptr;
      }
      array = element.as_array();
      if (!array) {
        fail(fmt::format("'{}' is a {}, not an array", shown_path_, node_type_name(element)));
        return nullptr;
      }
    }
    return nullptr;
  }

  std::string origin_;
  toml::table value_document_;
  Diagnostics& diagnostics_;
  std::string shown_path_;
};

// The key path of an override, or an error at `origin` (nullopt).
std::optional<std::vector<PathSegment>> checked_key_path(const std::string& key, const std::string& origin, Diagnostics& diagnostics) {
  auto segments = parse_key_path(key);
  if (!segments)
    diagnostics.error_at(origin, fmt::format("invalid key '{}': expected dotted names with optional zero-based "
                                             "indices, e.g. contact.ball_wall.friction or ball[0].radius",
                                             key));
  return segments;
}

void apply_override(toml::table& root, const std::string& text, Diagnostics& diagnostics) {
  const std::string origin = std::string(override_source_prefix) + text;
  const auto equals = text.find('=');
  if (equals == std::string::npos) {
    diagnostics.error_at(origin, "expected KEY=VALUE, e.g. --set contact.ball_wall.friction=0.6");
    return;
  }
  const std::string key = trim(std::string_view(text).substr(0, equals));
  const auto segments = checked_key_path(key, origin, diagnostics);
  if (!segments) return;
  OverrideApplier applier(origin, parse_value(text.substr(equals + 1), origin), diagnostics);
  applier.apply(root, *segments);
}

}  // namespace

void apply_overrides(toml::table& root, const std::vector<std::string>& overrides, Diagnostics& diagnostics) {
  for (const auto& text : overrides) apply_override(root, text, diagnostics);
}

void apply_override_node(toml::table& root, const std::string& key, toml::node&& value, const std::string& origin,
                         Diagnostics& diagnostics) {
  const auto segments = checked_key_path(key, origin, diagnostics);
  if (!segments) return;
  toml::table document;  // "v" = the value, moved so it keeps its source position
  value.visit([&](auto& concrete) { document.insert_or_assign("v", std::move(concrete)); });
  OverrideApplier applier(origin, std::move(document), diagnostics);
  applier.apply(root, *segments);
}

}  // namespace talus::pipeline::detail
