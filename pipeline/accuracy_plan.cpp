// Reading the accuracy study's plan (see accuracy_plan.hpp): the [study]
// table and the [[knob]] table of knobs, expanded into settings against the
// scene's resolved values, each setting checked by loading the scene with
// its overrides, so a bad plan fails before anything runs.
#include "pipeline/accuracy_plan.hpp"

#include "pipeline/config.hpp"
#include "pipeline/config_schema.hpp"
#include "pipeline/errors.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace talus::pipeline {
namespace {

std::string where(const std::filesystem::path& file, const toml::node& node) {
  return fmt::format("{}:{}", file.string(), node.source().begin.line);
}

void refuse_unknown_keys(const std::filesystem::path& file, const toml::table& table, const std::set<std::string>& allowed,
                         const std::string& what) {
  for (const auto& [key, node] : table) {
    if (allowed.count(std::string(key.str()))) continue;
    std::string valid;
    for (const auto& name : allowed) valid += (valid.empty() ? "" : ", ") + name;
    throw InputError(fmt::format("{}: unknown key '{}' in {}; valid: {}", where(file, node), key.str(), what, valid));
  }
}

// A TOML value as TOML text (for KEY=VALUE overrides).
std::string toml_text(const toml::node& node) {
  if (const auto* number = node.as_floating_point()) return schema::toml_float(number->get());
  if (const auto* integer = node.as_integer()) return std::to_string(integer->get());
  if (const auto* boolean = node.as_boolean()) return boolean->get() ? "true" : "false";
  if (const auto* text = node.as_string()) return schema::toml_string(text->get());
  std::ostringstream stream;  // arrays and tables
  node.visit([&stream](const auto& value) { stream << value; });
  return stream.str();
}

std::string number_label(double value) { return fmt::format("{:g}", value); }

// The scene's resolved value of a dotted key, as a number.
double resolved_number(const toml::table& resolved, const std::string& key, const std::string& context) {
  const auto node = toml::at_path(resolved, key);
  if (!node || !node.is_number())
    throw InputError(fmt::format("{}: the scene has no number at '{}' (give it in the scene or the study's overrides)", context, key));
  return node.value<double>().value();
}

std::vector<std::string> string_list(const std::filesystem::path& file, const toml::table& table, const char* key) {
  std::vector<std::string> out;
  if (!table.contains(key)) return out;
  const toml::array* array = table[key].as_array();
  if (!array) throw InputError(fmt::format("{}: '{}' must be an array of strings", where(file, *table.get(key)), key));
  for (const auto& item : *array) {
    if (!item.is_string()) throw InputError(fmt::format("{}: '{}' must be an array of strings", where(file, item), key));
    out.push_back(item.value<std::string>().value());
  }
  return out;
}

struct KnobContext {
  const std::filesystem::path& file;
  const toml::table& resolved;  // the scene with the study's overrides, every default filled in
  std::string label;            // "FILE:LINE: knob 'NAME'"
};

// One setting of a `key` or `multiplies` knob for one value.
StudySetting numeric_setting(const KnobContext& context, const toml::table& knob, const toml::node& value_node) {
  const double value = value_node.value<double>().value();
  StudySetting setting{number_label(value), {}, false};
  if (const auto key = knob["key"].value<std::string>()) {
    setting.overrides.push_back(*key + "=" + toml_text(value_node));
    const auto base_node = toml::at_path(context.resolved, *key);
    if (!base_node) {  // an optional key the scene leaves out (time.dt): no scene default among the values
      if (knob.contains("scale_with_radius") || knob.contains("scale_inverse_with_radius"))
        throw InputError(fmt::format("{}: scaling with the radius needs the scene's own '{}'", context.label, *key));
      return setting;
    }
    const double base = resolved_number(context.resolved, *key, context.label);
    setting.is_scene_default = std::abs(value - base) <= 1e-12 * std::abs(base);
    const double radius_factor = std::cbrt(base / value);  // ball count N: (N0 / N)^(1/3)
    for (const auto& scaled : string_list(context.file, knob, "scale_with_radius"))
      setting.overrides.push_back(scaled + "=" + schema::toml_float(resolved_number(context.resolved, scaled, context.label) * radius_factor));
    for (const auto& scaled : string_list(context.file, knob, "scale_inverse_with_radius")) {
      const auto node = toml::at_path(context.resolved, scaled);
      const double scaled_value = resolved_number(context.resolved, scaled, context.label) / radius_factor;
      setting.overrides.push_back(scaled + "=" + (node.is_integer() ? std::to_string(std::llround(scaled_value)) : schema::toml_float(scaled_value)));
    }
    return setting;
  }
  for (const auto& key : string_list(context.file, knob, "multiplies"))
    setting.overrides.push_back(key + "=" + schema::toml_float(resolved_number(context.resolved, key, context.label) * value));
  setting.label = "x" + setting.label;
  setting.is_scene_default = value == 1.0;
  return setting;
}

StudySetting explicit_setting(const std::filesystem::path& file, const toml::table& entry) {
  refuse_unknown_keys(file, entry, {"label", "overrides", "default"}, "[[knob.setting]]");
  const auto label = entry["label"].value<std::string>();
  if (!label) throw InputError(fmt::format("{}: [[knob.setting]] needs a label", where(file, entry)));
  StudySetting setting{*label, {}, entry["default"].value_or(false)};
  if (const toml::table* overrides = entry["overrides"].as_table())
    for (const auto& [key, value] : *overrides) setting.overrides.push_back(std::string(key.str()) + "=" + toml_text(value));
  return setting;
}

// Every key a knob needs from the schema: `requires` and the keys its settings set.
std::string missing_schema_key(const StudyKnob& knob, const std::vector<std::string>& required) {
  std::vector<std::string> keys = required;
  for (const auto& setting : knob.settings)
    for (const auto& override_text : setting.overrides) keys.push_back(override_text.substr(0, override_text.find('=')));
  for (const auto& key : keys)
    if (!schema_has_key(key)) return key;
  return {};
}

// The knob's own `overrides`, added to every one of its settings (e.g. a step cap that every
// setting of a packing knob needs). A key that a setting sets too is refused: which would win
// is not for the plan's reader to guess.
void add_knob_overrides(const KnobContext& context, const toml::table& knob, StudyKnob& out) {
  const toml::node* node = knob.get("overrides");
  if (!node) return;
  const std::string label = fmt::format("{}: knob '{}'", where(context.file, *node), out.name);  // the line of `overrides`
  const toml::table* overrides = node->as_table();
  if (!overrides) throw InputError(fmt::format("{}: 'overrides' must be a table of KEY = VALUE", label));
  for (const auto& [key, value] : *overrides) {
    const std::string name(key.str());
    for (auto& setting : out.settings) {
      for (const auto& own : setting.overrides)
        if (own.substr(0, own.find('=')) == name)
          throw InputError(fmt::format("{}: 'overrides' sets '{}', which its setting '{}' sets too", label, name, setting.label));
      setting.overrides.push_back(name + "=" + toml_text(value));
    }
  }
}

StudyKnob read_knob(const KnobContext& context, const toml::table& knob) {
  refuse_unknown_keys(context.file, knob,
                      {"name", "description", "key", "multiplies", "values", "reference", "scale_with_radius", "scale_inverse_with_radius",
                       "requires", "setting", "overrides"},
                      "[[knob]]");
  StudyKnob out;
  out.name = knob["name"].value_or(std::string());
  out.description = knob["description"].value_or(out.name);
  if (out.name.empty() || out.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
    throw InputError(fmt::format("{}: a knob needs a name of lower-case letters, digits and '_'", where(context.file, knob)));
  const KnobContext named{context.file, context.resolved, fmt::format("{}: knob '{}'", where(context.file, knob), out.name)};
  if (const toml::array* values = knob["values"].as_array()) {
    if (!knob.contains("key") && !knob.contains("multiplies"))
      throw InputError(fmt::format("{}: 'values' needs 'key' or 'multiplies'", named.label));
    for (const auto& value : *values) {
      if (!value.is_number()) throw InputError(fmt::format("{}: 'values' must be numbers", named.label));
      out.settings.push_back(numeric_setting(named, knob, value));
    }
  } else if (const toml::array* settings = knob["setting"].as_array()) {
    for (const auto& entry : *settings) out.settings.push_back(explicit_setting(context.file, *entry.as_table()));
  }
  if (out.settings.size() < 2) throw InputError(fmt::format("{}: a knob needs at least two settings ('values' or [[knob.setting]])", named.label));
  add_knob_overrides(named, knob, out);
  if (const auto* reference = knob.get("reference")) {
    const std::string wanted = reference->is_number() ? number_label(reference->value<double>().value()) : reference->value_or(std::string());
    std::size_t index = 0;
    while (index < out.settings.size() && out.settings[index].label != wanted && out.settings[index].label != "x" + wanted) ++index;
    if (index == out.settings.size()) throw InputError(fmt::format("{}: the reference '{}' is not one of its settings", named.label, wanted));
    out.reference = index;
  }
  if (const std::string key = missing_schema_key(out, string_list(context.file, knob, "requires")); !key.empty())
    out.unavailable = fmt::format("the scene schema of this build has no key '{}'", key);
  return out;
}

}  // namespace

bool schema_has_key(const std::string& dotted_key) {
  const auto dot = dotted_key.rfind('.');
  const std::string table = dot == std::string::npos ? "" : dotted_key.substr(0, dot);
  const std::string key = dot == std::string::npos ? dotted_key : dotted_key.substr(dot + 1);
  const schema::TableSpec* spec = schema::scene_schema().table(table);
  return spec != nullptr && spec->key(key) != nullptr;
}

StudyPlan read_study_plan(const std::filesystem::path& file, const std::vector<std::string>& only_knobs) {
  toml::table document;
  try {
    document = toml::parse_file(file.string());
  } catch (const toml::parse_error& error) {
    throw InputError(fmt::format("{}:{}: {}", file.string(), error.source().begin.line, error.description()));
  }
  refuse_unknown_keys(file, document, {"study", "knob"}, "the study plan");
  const toml::table* study = document["study"].as_table();
  if (!study || !study->contains("scene")) throw InputError(fmt::format("{}: the plan needs [study] with scene = \"FILE\"", file.string()));
  refuse_unknown_keys(file, *study, {"scene", "scenario", "overrides"}, "[study]");
  StudyPlan plan;
  plan.file = file;
  plan.scene = std::filesystem::absolute(file.parent_path() / study->get("scene")->value_or(std::string())).lexically_normal();
  if (const auto scenario = (*study)["scenario"].value<std::string>()) plan.scenario = *scenario;
  if (const toml::table* overrides = (*study)["overrides"].as_table())
    for (const auto& [key, value] : *overrides) plan.overrides.push_back(std::string(key.str()) + "=" + toml_text(value));
  const SceneConfig base = load_scene_config(plan.scene, plan.overrides, plan.scenario);
  const toml::table resolved = toml::parse(base.resolved_toml);
  std::set<std::string> names;
  if (const toml::array* knobs = document["knob"].as_array())
    for (const auto& entry : *knobs) {
      StudyKnob knob = read_knob({file, resolved, ""}, *entry.as_table());
      if (!names.insert(knob.name).second) throw InputError(fmt::format("{}: two knobs are named '{}'", file.string(), knob.name));
      if (!only_knobs.empty() && std::find(only_knobs.begin(), only_knobs.end(), knob.name) == only_knobs.end()) continue;
      if (knob.unavailable.empty())  // every setting must load: a bad override fails here, before anything runs
        for (const auto& setting : knob.settings) {
          std::vector<std::string> overrides = plan.overrides;
          overrides.insert(overrides.end(), setting.overrides.begin(), setting.overrides.end());
          (void)load_scene_config(plan.scene, overrides, plan.scenario);
        }
      plan.knobs.push_back(std::move(knob));
    }
  for (const auto& wanted : only_knobs)
    if (!names.count(wanted))
      throw InputError(fmt::format("{}: no knob named '{}'; the plan's knobs: {}", file.string(), wanted, fmt::join(names, ", ")));
  return plan;
}

}  // namespace talus::pipeline
