// The one-line description `talus validate` prints after "OK: <scene name>",
// so a user sees at a glance what the validated scene contains.
#include "pipeline/config.hpp"

#include <fmt/format.h>

namespace talus::pipeline {
namespace {

std::string plural(std::size_t count, std::string_view word) {
  return fmt::format("{} {}{}", count, word, count == 1 ? "" : "s");
}

std::string_view law_name(NormalLaw law) { return law == NormalLaw::Hertz ? "hertz" : "linear"; }

std::string_view law_name(TangentialLaw law) {
  switch (law) {
    case TangentialLaw::CoulombSpring: return "coulomb_spring";
    case TangentialLaw::Mindlin: return "mindlin";
    case TangentialLaw::None: return "none";
  }
  return "?";
}

std::string effect_list(const EffectsConfig& effects) {
  std::string text;
  auto add = [&](bool on, std::string_view name) {
    if (on) text += fmt::format("{}{}", text.empty() ? "" : ", ", name);
  };
  add(effects.gravity.has_value(), "gravity");
  add(effects.viscous_damping.has_value(), "viscous_damping");
  add(effects.local_damping.has_value(), "local_damping");
  add(effects.rolling_resistance.has_value(), "rolling_resistance");
  add(effects.water.has_value(), "water");
  if (effects.bonds) add(true, effects.bonds->law == BondLaw::Parallel ? "bonds (parallel)" : "bonds (contact)");
  return text.empty() ? "none" : text;
}

}  // namespace

std::string summarize(const SceneConfig& config) {
  std::size_t mesh_walls = 0;
  for (const auto& wall : config.walls) mesh_walls += wall.type == WallType::Mesh ? 1 : 0;
  std::string content = fmt::format("{}, {} ({} plane, {} mesh), {}", plural(config.balls.size(), "ball"),
                                    plural(config.walls.size(), "wall"), config.walls.size() - mesh_walls, mesh_walls,
                                    plural(config.materials.size(), "material"));
  if (config.release) content += fmt::format(", release of {} balls", config.release->ball_count);
  if (config.terrain) content += ", terrain";
  if (config.water) content += fmt::format(", water at {} m", config.water->level);
  const std::string step = config.time.dt ? fmt::format("dt {} s", *config.time.dt)
                                          : fmt::format("dt {} × critical", config.time.safety_factor);
  const std::string sleeping = config.sleep.enabled ? fmt::format("; balls sleep below {} m/s after {} s", config.sleep.speed, config.sleep.time) : "";
  return fmt::format("{}; duration {} s, {}; contact {} + {}; effects: {}{}; output {}", content, config.time.duration,
                     step, law_name(config.contact.normal), law_name(config.contact.tangential),
                     effect_list(config.effects), sleeping, config.output.directory.string());
}

}  // namespace talus::pipeline
