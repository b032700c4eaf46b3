// Scene configuration -> dem::Simulation (see scene_builder.hpp).
#include "pipeline/scene_builder.hpp"

#include "dem/bonds.hpp"
#include "mesh/mesh_io.hpp"
#include "pipeline/terrain_scene.hpp"

#include <spdlog/spdlog.h>

#include <fmt/format.h>

#include <cmath>

namespace talus::pipeline {

namespace {

dem::Vector3 vector_of(const Float3& v) { return {v[0], v[1], v[2]}; }

void copy_family(const ContactParameters& from, dem::ContactFamilyParameters& to) {
  if (from.normal_stiffness) to.normal_stiffness = *from.normal_stiffness;
  if (from.shear_stiffness) to.shear_stiffness = *from.shear_stiffness;
  to.friction = from.friction;
  if (from.youngs_modulus) to.youngs_modulus = *from.youngs_modulus;
  if (from.poisson_ratio) to.poisson_ratio = *from.poisson_ratio;
}

void copy_damping(const std::optional<ViscousDampingParameters>& from, dem::ContactFamilyParameters& to) {
  if (!from) return;
  if (from->normal_ratio) to.normal_damping_ratio = *from->normal_ratio;
  if (from->restitution) to.normal_damping_ratio = dem::damping_ratio_from_restitution(*from->restitution);
  to.shear_damping_ratio = from->shear_ratio;
}

// The stiffness of ONE ball of the bonded material in the linear contact law (for the contact bond's default).
std::optional<double> one_ball_stiffness(const SceneConfig& config, bool shear) {
  const ContactParameters& contact = config.contact.ball_ball;
  if (config.contact.normal != NormalLaw::Linear) return std::nullopt;
  const std::optional<double> given = shear ? contact.shear_stiffness : contact.normal_stiffness;
  if (given) return given;
  const std::size_t material = config.release ? config.release->material_index : 0;
  if (material >= config.materials.size()) return std::nullopt;
  return shear ? config.materials[material].shear_stiffness : config.materials[material].normal_stiffness;
}

// The bond effect's settings: made at the release (the earliest wall removal, else t = 0) unless told otherwise.
dem::BondSettings bond_settings_from(const SceneConfig& config) {
  const BondsConfig& bonds = *config.effects.bonds;
  dem::BondSettings s;
  s.law = bonds.law == BondLaw::Parallel ? "parallel" : "contact";
  double release = INFINITY;
  for (const WallConfig& wall : config.walls)
    if (wall.removal_time) release = std::min(release, *wall.removal_time);
  s.release_time = bonds.release_time.value_or(std::isfinite(release) ? release : 0.0);
  s.gap_tolerance = bonds.gap_tolerance;
  if (bonds.contact) {
    s.tensile_strength = bonds.contact->tensile_strength;
    s.shear_strength = bonds.contact->shear_strength;
    const auto normal = one_ball_stiffness(config, false), shear = one_ball_stiffness(config, true);
    s.normal_stiffness = bonds.contact->normal_stiffness.value_or(normal ? 0.5 * *normal : 0.0);
    s.shear_stiffness = bonds.contact->shear_stiffness.value_or(shear ? 0.5 * *shear : s.normal_stiffness);
  }
  if (bonds.parallel) {
    s.radius_multiplier = bonds.parallel->radius_multiplier;
    s.normal_stiffness = bonds.parallel->normal_stiffness;
    s.shear_stiffness = bonds.parallel->shear_stiffness;
    s.tensile_strength = bonds.parallel->tensile_strength;
    s.shear_strength = bonds.parallel->cohesive_strength;
  }
  for (const auto& polygon : bonds.polygons) {
    dem::BondPolygon built;
    for (const auto& [x, y] : polygon) built.vertices.emplace_back(x, y);
    s.polygons.push_back(std::move(built));
  }
  for (const JointPlaneConfig& joint : bonds.joints) s.joints.push_back({vector_of(joint.point), vector_of(joint.normal)});
  return s;
}

std::vector<std::unique_ptr<dem::Effect>> effects_from(const SceneConfig& config) {
  std::vector<std::unique_ptr<dem::Effect>> effects;
  const EffectsConfig& e = config.effects;
  if (e.gravity) {
    dem::EffectParameters parameters;
    parameters.vectors["acceleration"] = vector_of(e.gravity->acceleration);
    effects.push_back(dem::make_effect("gravity", parameters));
  }
  if (e.local_damping) {
    dem::EffectParameters parameters;
    parameters.numbers["coefficient"] = e.local_damping->coefficient;
    effects.push_back(dem::make_effect("local_damping", parameters));
  }
  if (e.rolling_resistance && e.rolling_resistance->law == RollingResistanceLaw::Sag) {
    dem::EffectParameters parameters;
    parameters.numbers["sag"] = e.rolling_resistance->sag.value_or(0.0);
    effects.push_back(dem::make_effect("rolling_resistance", parameters));
  }
  if (e.bonds) effects.push_back(dem::make_bond_effect(bond_settings_from(config)));
  return effects;
}

dem::Particles particles_from(const SceneConfig& config) {
  dem::Particles particles;
  for (std::size_t b = 0; b < config.balls.size(); ++b) {
    const BallConfig& ball = config.balls[b];
    dem::BallDefinition definition;
    definition.position = vector_of(ball.position);
    definition.velocity = vector_of(ball.velocity);
    definition.spin = vector_of(ball.spin);
    definition.radius = ball.radius;
    definition.density = config.materials.at(ball.material_index).density;
    definition.material = static_cast<std::int32_t>(ball.material_index);
    particles.add(definition);
  }
  return particles;
}

std::vector<dem::Wall> walls_from(const SceneConfig& config) {
  std::vector<dem::Wall> walls;
  for (std::size_t w = 0; w < config.walls.size(); ++w) {
    const WallConfig& wall = config.walls[w];
    const std::string name = wall.name.empty() ? fmt::format("wall[{}]", w) : wall.name;
    dem::Wall built;
    try {
      if (wall.type == WallType::Plane) {
        built = dem::make_plane_wall(name, vector_of(wall.point.value()), vector_of(wall.normal.value()));
      } else {
        built = dem::make_mesh_wall(name, mesh::read_triangle_mesh(wall.file.value().string()));
      }
    } catch (const mesh::MeshError& error) {
      throw InputError(fmt::format("wall[{}] ('{}'): {}", w, name, error.what()));
    } catch (const std::invalid_argument& error) {
      throw InputError(fmt::format("wall[{}] ('{}'): {}", w, name, error.what()));
    }
    if (wall.removal_time) built.removal_time = *wall.removal_time;
    walls.push_back(std::move(built));
  }
  return walls;
}

}  // namespace

dem::ContactSetup contact_setup_from(const SceneConfig& config) {
  dem::ContactSetup setup;
  setup.normal_law = config.contact.normal == NormalLaw::Hertz ? "hertz" : "linear";
  switch (config.contact.tangential) {
    case TangentialLaw::CoulombSpring: setup.tangential_law = "coulomb_spring"; break;
    case TangentialLaw::Mindlin: setup.tangential_law = "mindlin"; break;
    case TangentialLaw::None: setup.tangential_law = "none"; break;
  }
  copy_family(config.contact.ball_ball, setup.ball_ball);
  copy_family(config.contact.ball_wall, setup.ball_wall);
  if (const auto& damping = config.effects.viscous_damping) {
    setup.viscous_damping = true;
    setup.dashpot_mode = damping->normal_mode == ViscousNormalMode::NoTension ? dem::NormalDashpotMode::no_tension
                                                                              : dem::NormalDashpotMode::full;
    setup.shear_damping_during_slip = damping->shear_damping_during_slip;
    copy_damping(damping->ball_ball, setup.ball_ball);
    copy_damping(damping->ball_wall, setup.ball_wall);
  }
  if (const auto& rolling = config.effects.rolling_resistance; rolling && rolling->law == RollingResistanceLaw::RollingSpring) {
    setup.rolling_spring = true;
    setup.ball_ball.rolling_friction = rolling->coefficient.value_or(0.0);
    setup.ball_wall.rolling_friction = rolling->coefficient.value_or(0.0);
  }
  for (const MaterialConfig& material : config.materials) {
    dem::MaterialContactProperties properties;
    properties.normal_stiffness = material.normal_stiffness.value_or(0.0);
    properties.shear_stiffness = material.shear_stiffness.value_or(0.0);
    properties.youngs_modulus = material.youngs_modulus.value_or(0.0);
    properties.poisson_ratio = material.poisson_ratio.value_or(-1.0);
    setup.materials.push_back(properties);
  }
  return setup;
}

std::unique_ptr<dem::Simulation> build_simulation(const SceneConfig& config, int threads, std::optional<WaterCoupling>* water) {
  if (config.release && !config.terrain)
    throw InputError(fmt::format("{}: [release] needs a [terrain] table (dtm, detachment)", config.source_file.string()));
  dem::SimulationSettings settings;
  settings.safety_factor = config.time.safety_factor;
  settings.skin = config.neighbour.skin;
  settings.sort_interval = config.neighbour.sort_interval;
  settings.threads = threads;
  if (config.sleep.enabled) settings.sleep = dem::SleepSettings{config.sleep.speed, config.sleep.time, config.sleep.wake_speed};
  if (config.domain) settings.domain = dem::Box{vector_of(config.domain->min), vector_of(config.domain->max)};
  auto particles = particles_from(config);
  auto walls = walls_from(config);
  std::optional<TerrainScene> terrain;
  if (config.terrain) {
    terrain = build_terrain_scene(config, threads);
    for (const auto& line : terrain->report_lines) spdlog::info("{}", line);
    for (const auto& ball : terrain->balls) particles.add(ball);
    for (auto& wall : terrain->walls) walls.push_back(std::move(wall));
    if (!config.domain) settings.domain = terrain->domain;
  }
  const dem::ContactSetup setup = contact_setup_from(config);
  try {
    auto effects = effects_from(config);
    std::string water_note;
    auto coupling = add_water_coupling(config, terrain ? &terrain->inputs : nullptr, effects, water_note);
    spdlog::info("{}", water_note);
    if (water) *water = std::move(coupling);
    // First without the explicit step, to learn the stable limit and name it in the scene's terms.
    if (config.time.dt) {
      double critical = dem::make_contact_model(setup)->critical_time_step(particles);
      for (const auto& effect : effects) critical = effect->limit_time_step(critical, particles);  // bond springs
      if (const auto problem = validate_time_step(config, critical)) throw InputError(*problem);
      settings.time_step = *config.time.dt;
    }
    return std::make_unique<dem::Simulation>(std::move(particles), std::move(walls), setup, std::move(effects), settings);
  } catch (const std::invalid_argument& error) {
    throw InputError(fmt::format("{}: {}", config.source_file.string(), error.what()));
  }
}

}  // namespace talus::pipeline
