// Converts the validated, defaults-filled document into SceneConfig, and
// records where each value came from (for messages raised later, such as the
// stable-step check). Only runs on documents without errors, so every lookup
// here may assume the schema's types.
#include "pipeline/config_document.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace talus::pipeline::detail {
namespace {

double number(const toml::table& table, std::string_view key) { return table[key].value<double>().value(); }
std::optional<double> optional_number(const toml::table& table, std::string_view key) { return table[key].value<double>(); }
std::string text(const toml::table& table, std::string_view key) { return table[key].value<std::string>().value(); }
std::optional<std::string> optional_text(const toml::table& table, std::string_view key) {
  return table[key].value<std::string>();
}

Float3 float3(const toml::table& table, std::string_view key) {
  const toml::array& array = *table[key].as_array();
  return {array[0].value<double>().value(), array[1].value<double>().value(), array[2].value<double>().value()};
}

std::optional<Float3> optional_float3(const toml::table& table, std::string_view key) {
  if (!table.contains(key)) return std::nullopt;
  return float3(table, key);
}

const toml::table* optional_table(const toml::table& table, std::string_view key) { return table[key].as_table(); }
const toml::table& required_table(const toml::table& table, std::string_view key) { return *table[key].as_table(); }

std::vector<const toml::table*> entries(const toml::table& root, std::string_view key) {
  std::vector<const toml::table*> result;
  if (const auto* array = root[key].as_array()) {
    for (const auto& entry : *array) result.push_back(entry.as_table());
  }
  return result;
}

ContactParameters read_contact_parameters(const toml::table& table) {
  return {optional_number(table, "normal_stiffness"), optional_number(table, "shear_stiffness"),
          number(table, "friction"), optional_number(table, "youngs_modulus"), optional_number(table, "poisson_ratio")};
}

ContactConfig read_contact(const toml::table& table) {
  ContactConfig contact;
  contact.normal = text(table, "normal") == "hertz" ? NormalLaw::Hertz : NormalLaw::Linear;
  const std::string tangential = text(table, "tangential");
  contact.tangential = tangential == "mindlin" ? TangentialLaw::Mindlin
                       : tangential == "none"  ? TangentialLaw::None
                                               : TangentialLaw::CoulombSpring;
  contact.ball_ball = read_contact_parameters(required_table(table, "ball_ball"));
  contact.ball_wall = read_contact_parameters(required_table(table, "ball_wall"));
  return contact;
}

std::optional<ViscousDampingParameters> read_viscous_parameters(const toml::table* table) {
  if (!table) return std::nullopt;
  return ViscousDampingParameters{optional_number(*table, "normal_ratio"), optional_number(*table, "restitution"),
                                  number(*table, "shear_ratio")};
}

BondsConfig read_bonds(const toml::table& table) {
  BondsConfig bonds;
  bonds.law = text(table, "law") == "parallel" ? BondLaw::Parallel : BondLaw::Contact;
  bonds.release_time = optional_number(table, "release_time");
  bonds.gap_tolerance = number(table, "gap_tolerance");
  if (const auto* contact = optional_table(table, "contact"))
    bonds.contact = ContactBondConfig{number(*contact, "tensile_strength"), number(*contact, "shear_strength"),
                                      optional_number(*contact, "normal_stiffness"), optional_number(*contact, "shear_stiffness")};
  if (const auto* parallel = optional_table(table, "parallel"))
    bonds.parallel = ParallelBondConfig{number(*parallel, "radius_multiplier"), number(*parallel, "normal_stiffness"),
                                        number(*parallel, "shear_stiffness"), number(*parallel, "tensile_strength"),
                                        number(*parallel, "cohesive_strength")};
  for (const auto* polygon : entries(table, "polygon")) {
    std::vector<std::array<double, 2>> vertices;
    for (const auto& point : *(*polygon)["vertices"].as_array()) {
      const auto& pair = *point.as_array();
      vertices.push_back({pair[0].value<double>().value(), pair[1].value<double>().value()});
    }
    bonds.polygons.push_back(std::move(vertices));
  }
  for (const auto* joint : entries(table, "joint")) {
    Float3 normal = float3(*joint, "normal");
    const double length = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    for (double& component : normal) component /= length;
    bonds.joints.push_back({float3(*joint, "point"), normal});
  }
  return bonds;
}

EffectsConfig read_effects(const toml::table& table) {
  EffectsConfig effects;
  if (const auto* gravity = optional_table(table, "gravity")) effects.gravity = GravityConfig{float3(*gravity, "acceleration")};
  if (const auto* viscous = optional_table(table, "viscous_damping")) {
    effects.viscous_damping = ViscousDampingConfig{
        read_viscous_parameters(optional_table(*viscous, "ball_ball")),
        read_viscous_parameters(optional_table(*viscous, "ball_wall")),
        text(*viscous, "normal_mode") == "no_tension" ? ViscousNormalMode::NoTension : ViscousNormalMode::Full,
        viscous->at("shear_damping_during_slip").value<bool>().value()};
  }
  if (const auto* local = optional_table(table, "local_damping")) {
    effects.local_damping = LocalDampingConfig{number(*local, "coefficient")};
  }
  if (const auto* bonds = optional_table(table, "bonds")) effects.bonds = read_bonds(*bonds);
  if (const auto* rolling = optional_table(table, "rolling_resistance")) {
    effects.rolling_resistance = RollingResistanceConfig{
        text(*rolling, "law") == "rolling_spring" ? RollingResistanceLaw::RollingSpring : RollingResistanceLaw::Sag,
        optional_number(*rolling, "sag"), optional_number(*rolling, "coefficient")};
  }
  if (const auto* water = optional_table(table, "water")) {
    WaterEffectConfig config;
    config.entry_rule = text(*water, "entry_rule") == "lowest_point" ? WaterEntryRule::LowestPoint : WaterEntryRule::Centre;
    config.continue_under_water = text(*water, "after_entry") == "continue";
    if (config.continue_under_water) {
      config.drag_coefficient = number(*water, "drag_coefficient");
      config.water_density = number(*water, "water_density");
    }
    config.cell_size = optional_number(*water, "cell_size");
    config.output_interval = number(*water, "output_interval");
    config.dtopo = water->at("dtopo").value<bool>().value();
    effects.water = config;
  }
  return effects;
}

std::size_t material_index(const std::vector<MaterialConfig>& materials, const std::string& name) {
  const auto found = std::find_if(materials.begin(), materials.end(), [&](const auto& material) { return material.name == name; });
  return static_cast<std::size_t>(found - materials.begin());
}

WallConfig read_wall(const toml::table& table) {
  WallConfig wall;
  wall.type = text(table, "type") == "mesh" ? WallType::Mesh : WallType::Plane;
  wall.name = text(table, "name");
  wall.point = optional_float3(table, "point");
  wall.normal = optional_float3(table, "normal");
  if (wall.normal) {
    auto& normal = *wall.normal;
    const double length = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    for (double& component : normal) component /= length;
  }
  if (const auto file = optional_text(table, "file")) wall.file = *file;
  wall.removal_time = optional_number(table, "removal_time");
  return wall;
}

TerrainConfig read_terrain(const toml::table& table) {
  TerrainConfig terrain;
  terrain.dtm = text(table, "dtm");
  if (auto path = optional_text(table, "detachment")) terrain.detachment = *path;
  if (auto path = optional_text(table, "release_area")) terrain.release_area = *path;
  terrain.target_crs = optional_text(table, "target_crs");
  terrain.fill_nodata = table.at("fill_nodata").value<bool>().value();
  terrain.release_threshold = number(table, "release_threshold");
  terrain.negative_thickness_tolerance = number(table, "negative_thickness_tolerance");
  terrain.mesh_tolerance = number(table, "mesh_tolerance");
  if (const auto* box = optional_table(table, "area_of_interest"))
    terrain.area_of_interest = {number(*box, "min_x"), number(*box, "min_y"), number(*box, "max_x"), number(*box, "max_y")};
  return terrain;
}

WaterConfig read_water(const toml::table& table) {
  WaterConfig water;
  water.level = number(table, "level");
  if (auto path = optional_text(table, "mask_polygon")) water.mask_polygon = *path;
  if (auto path = optional_text(table, "mask_raster")) water.mask_raster = *path;
  if (auto path = optional_text(table, "bathymetry")) water.bathymetry = *path;
  return water;
}

void read_scene_content(const toml::table& root, SceneConfig& config) {
  for (const auto* entry : entries(root, "ball")) {
    BallConfig ball{float3(*entry, "position"), float3(*entry, "velocity"), float3(*entry, "spin"),
                    number(*entry, "radius"), text(*entry, "material"), 0};
    ball.material_index = material_index(config.materials, ball.material);
    config.balls.push_back(std::move(ball));
  }
  for (const auto* entry : entries(root, "wall")) config.walls.push_back(read_wall(*entry));
  if (const auto* terrain = optional_table(root, "terrain")) config.terrain = read_terrain(*terrain);
  if (const auto* water = optional_table(root, "water")) config.water = read_water(*water);
  if (const auto* release = optional_table(root, "release")) {
    ReleaseConfig result{number(*release, "r_min"), number(*release, "r_max"),
                         release->at("ball_count").value<std::int64_t>().value(), text(*release, "material"), 0,
                         static_cast<std::uint64_t>(release->at("seed").value<std::int64_t>().value()),
                         release->at("settling_steps").value<std::int64_t>().value(), number(*release, "settling_safety_factor")};
    result.material_index = material_index(config.materials, result.material);
    config.release = std::move(result);
  }
}

void collect(const toml::node& node, const std::string& path, std::string_view file_name,
             std::map<std::string, std::string, std::less<>>& locations) {
  if (const auto* table = node.as_table()) {
    for (auto&& [key, child] : *table) collect(child, join_path(path, key.str()), file_name, locations);
  } else if (const auto* array = node.as_array(); array && array->is_array_of_tables()) {
    for (std::size_t index = 0; index < array->size(); ++index) {
      collect((*array)[index], index_path(path, index), file_name, locations);
    }
  } else if (node.source().begin.line > 0) {
    locations[path] = location_text(node.source(), file_name);
  }
}

}  // namespace

SceneConfig read_scene_config(const toml::table& root) {
  SceneConfig config;
  const auto& scene = required_table(root, "scene");
  config.scene = {text(scene, "name"), optional_text(scene, "description")};
  const auto& time = required_table(root, "time");
  config.time = {number(time, "duration"), optional_number(time, "dt"), number(time, "safety_factor")};
  const auto& output = required_table(root, "output");
  config.output = {text(output, "directory"), number(output, "trajectory_interval"), number(output, "energy_interval"),
                   number(output, "snapshot_interval"), number(output, "deposit_cell_size"),
                   number(output, "checkpoint_interval"), {}};
  const auto& stop = required_table(root, "stop");
  config.stop = {stop.at("when_settled").value<bool>().value(), number(stop, "rest_speed"), number(stop, "rest_time")};
  if (const auto* domain = optional_table(root, "domain")) config.domain = DomainConfig{float3(*domain, "min"), float3(*domain, "max")};
  const auto& neighbour = required_table(root, "neighbour");
  config.neighbour = {number(neighbour, "skin"),
                      static_cast<std::uint32_t>(neighbour.at("sort_interval").value<std::int64_t>().value())};  // <= 2^32 - 1: validated
  const auto& sleep = required_table(root, "sleep");
  config.sleep = {sleep.at("enabled").value<bool>().value(), number(sleep, "speed"), number(sleep, "time"),
                  number(sleep, "wake_speed")};
  for (const auto* entry : entries(root, "material")) {
    config.materials.push_back({text(*entry, "name"), number(*entry, "density"), optional_number(*entry, "normal_stiffness"),
                                optional_number(*entry, "shear_stiffness"), optional_number(*entry, "youngs_modulus"),
                                optional_number(*entry, "poisson_ratio")});
  }
  config.contact = read_contact(required_table(root, "contact"));
  config.effects = read_effects(required_table(root, "effects"));
  read_scene_content(root, config);
  return config;
}

void collect_locations(const toml::table& root, std::string_view file_name,
                       std::map<std::string, std::string, std::less<>>& locations) {
  collect(root, "", file_name, locations);
}

}  // namespace talus::pipeline::detail
