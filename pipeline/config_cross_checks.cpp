// Rules that involve more than one key (listed for users in the schema's
// cross_checks, so configs/README.md states them): valid contact-law pairs,
// the parameters each law needs, material references, unique names, ordered
// ranges. Runs on the defaults-filled document after the per-key validation;
// values of the wrong type read as absent here (their error is already out).
#include "dem/bonds.hpp"
#include "pipeline/config_document.hpp"
#include "pipeline/edit_distance.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <set>

namespace talus::pipeline::detail {
namespace {

const toml::source_region no_region{};

class CrossChecker {
 public:
  CrossChecker(const toml::table& root, Diagnostics& diagnostics) : root_(root), diagnostics_(diagnostics) {}

  void run() {
    check_scene_name();
    check_time();
    check_contact_pair();
    check_contact_parameters();
    check_unused_parameters();
    check_materials();
    check_walls();
    check_domain();
    check_sleep();
    check_release();
    check_water_effect();
    check_bonds();
  }

 private:
  const toml::node* node(std::string_view path) const { return toml::at_path(root_, path).node(); }
  const toml::source_region& region(std::string_view path) const {
    const toml::node* found = node(path);
    return found ? found->source() : no_region;
  }
  std::optional<double> number(std::string_view path) const { return toml::at_path(root_, path).value<double>(); }
  std::optional<std::string> text(std::string_view path) const { return toml::at_path(root_, path).value<std::string>(); }
  // Entries of an array of tables; 0 when it is anything else (already reported).
  std::size_t count(std::string_view path) const {
    const toml::array* array = toml::at_path(root_, path).as_array();
    return array && array->is_array_of_tables() ? array->size() : 0;
  }
  bool has_walls() const { return count("wall") > 0 || root_.contains("terrain"); }

  void check_scene_name() {
    const auto name = text("scene.name");
    if (name && (name->empty() || name->find_first_of("/\\") != std::string::npos)) {
      diagnostics_.error(region("scene.name"), fmt::format("scene.name = \"{}\" must be non-empty and contain no "
                                                           "'/' or '\\'", *name));
    }
  }

  void check_time() {
    const auto dt = number("time.dt");
    const auto duration = number("time.duration");
    if (dt && duration && *dt > *duration) {
      diagnostics_.error(region("time.dt"), fmt::format("time.dt = {} s must not exceed time.duration = {} s", *dt, *duration));
    }
  }

  void check_contact_pair() {
    const auto normal = text("contact.normal");
    const auto tangential = text("contact.tangential");
    if (!normal || !tangential) return;
    static const std::set<std::pair<std::string, std::string>> valid = {
        {"linear", "coulomb_spring"}, {"linear", "none"}, {"hertz", "mindlin"}, {"hertz", "none"}};
    static const std::set<std::string> normals = {"linear", "hertz"};
    static const std::set<std::string> tangentials = {"coulomb_spring", "mindlin", "none"};
    if (!normals.contains(*normal) || !tangentials.contains(*tangential) || valid.contains({*normal, *tangential})) return;
    const auto& where = region("contact.tangential").begin.line ? region("contact.tangential") : region("contact.normal");
    diagnostics_.error(where, fmt::format("contact.normal = \"{}\" and contact.tangential = \"{}\" are not a valid pair; "
                                          "valid pairs: linear + coulomb_spring, linear + none, hertz + mindlin, "
                                          "hertz + none", *normal, *tangential));
  }

  // Whether every material sets `key` (true when there are no materials).
  bool every_material_sets(std::string_view key) const {
    const toml::array* materials = root_["material"].as_array();
    if (!materials) return true;
    return std::all_of(materials->begin(), materials->end(),
                       [&](const toml::node& entry) { return entry.is_table() && entry.as_table()->contains(key); });
  }

  void require(std::string_view table, std::string_view key, const std::string& reason) {
    const std::string path = fmt::format("{}.{}", table, key);
    if (!node(path)) diagnostics_.error(region(table), fmt::format("missing {}: {}", path, reason));
  }

  void check_contact_parameters() {
    const auto normal = text("contact.normal");
    const bool shear_spring = text("contact.tangential") == "coulomb_spring";
    if (normal == "linear") {
      for (std::string_view key : {"normal_stiffness", "shear_stiffness"}) {
        if (key == "shear_stiffness" && !shear_spring) continue;
        const std::string law = key == "normal_stiffness" ? "contact.normal = \"linear\"" : "contact.tangential = \"coulomb_spring\"";
        if (!every_material_sets(key)) {
          require("contact.ball_ball", key, fmt::format("{} needs it unless every [[material]] sets {}", law, key));
        }
        if (has_walls()) require("contact.ball_wall", key, fmt::format("{} needs it for the walls", law));
      }
    } else if (normal == "hertz") {
      for (std::string_view key : {"youngs_modulus", "poisson_ratio"}) {
        check_hertz_materials(key);
        if (has_walls()) require("contact.ball_wall", key, "contact.normal = \"hertz\" needs it for the walls");
      }
    }
  }

  // Parameters the chosen laws ignore: a warning, so switching laws with
  // --set stays possible without editing the file.
  void check_unused_parameters() {
    const auto normal = text("contact.normal");
    const auto tangential = text("contact.tangential");
    if (!normal || !tangential) return;
    std::vector<std::string_view> unused = {"normal_stiffness", "shear_stiffness"};
    if (*normal == "linear") unused = {"youngs_modulus", "poisson_ratio"};
    if (*normal == "linear" && *tangential == "none") unused.push_back("shear_stiffness");
    std::vector<std::string> owners = {"contact.ball_ball", "contact.ball_wall"};
    for (std::size_t index = 0; index < count("material"); ++index) owners.push_back(index_path("material", index));
    for (const auto& owner : owners) {
      for (const auto key : unused) {
        const std::string path = fmt::format("{}.{}", owner, key);
        if (!node(path)) continue;
        diagnostics_.warning(region(path), fmt::format("{} has no effect with contact.normal = \"{}\" and "
                                                       "contact.tangential = \"{}\"", path, *normal, *tangential));
      }
    }
  }

  void check_hertz_materials(std::string_view key) {
    if (node(fmt::format("contact.ball_ball.{}", key))) return;
    for (std::size_t index = 0; index < count("material"); ++index) {
      const std::string entry = index_path("material", index);
      if (node(fmt::format("{}.{}", entry, key))) continue;
      diagnostics_.error(region(entry), fmt::format("{} needs {} for contact.normal = \"hertz\": set it here or in "
                                                    "[contact.ball_ball]", entry, key));
    }
  }

  void check_unique(std::string_view array, std::string_view kind) {
    std::vector<std::string> seen;
    for (std::size_t index = 0; index < count(array); ++index) {
      const std::string path = fmt::format("{}.name", index_path(array, index));
      const auto name = text(path);
      if (!name) continue;
      const auto found = std::find(seen.begin(), seen.end(), *name);
      if (found != seen.end()) {
        diagnostics_.error(region(path), fmt::format("{} = \"{}\": another {} has that name ({}[{}])", path, *name, kind,
                                                     array, found - seen.begin()));
      }
      seen.push_back(*name);
    }
  }

  std::vector<std::string> material_names() const {
    std::vector<std::string> names;
    for (std::size_t index = 0; index < count("material"); ++index) {
      if (auto name = text(fmt::format("{}.name", index_path("material", index)))) names.push_back(*name);
    }
    return names;
  }

  void check_reference(const std::string& path, const std::vector<std::string>& names) {
    const auto name = text(path);
    if (!name || std::find(names.begin(), names.end(), *name) != names.end()) return;
    std::string known;
    for (const auto& candidate : names) known += fmt::format("{}\"{}\"", known.empty() ? "" : ", ", candidate);
    const auto suggestion = nearest_name(*name, names);
    diagnostics_.error(region(path), fmt::format("{} = \"{}\" names no [[material]]{}; defined: {}", path, *name,
                                                 suggestion ? fmt::format(" (did you mean \"{}\"?)", *suggestion) : "",
                                                 known));
  }

  void check_materials() {
    check_unique("material", "[[material]]");
    const auto names = material_names();
    if (count("material") == 0) {
      if (count("ball") > 0) diagnostics_.error(region("ball[0]"), "[[ball]] needs at least one [[material]]");
      if (root_.contains("release")) diagnostics_.error(region("release"), "[release] needs at least one [[material]]");
      return;
    }
    for (std::size_t index = 0; index < count("ball"); ++index) {
      check_reference(fmt::format("{}.material", index_path("ball", index)), names);
    }
    check_reference("release.material", names);
  }

  void check_walls() {
    check_unique("wall", "[[wall]]");
    const auto duration = number("time.duration");
    for (std::size_t index = 0; index < count("wall"); ++index) {
      const std::string path = fmt::format("{}.removal_time", index_path("wall", index));
      const auto removal = number(path);
      if (removal && duration && *removal >= *duration) {
        diagnostics_.warning(region(path), fmt::format("{} = {} s is not before time.duration = {} s: the wall is never "
                                                       "removed", path, *removal, *duration));
      }
    }
  }

  void check_domain() {
    const toml::array* minimum = root_["domain"]["min"].as_array();
    const toml::array* maximum = root_["domain"]["max"].as_array();
    if (!minimum || !maximum || minimum->size() != 3 || maximum->size() != 3) return;
    static constexpr const char* axes[] = {"x", "y", "z"};
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const auto low = (*minimum)[axis].value<double>();
      const auto high = (*maximum)[axis].value<double>();
      if (low && high && !(*low < *high)) {
        diagnostics_.error(region("domain.max"), fmt::format("domain.min must be below domain.max on every axis; on {}: "
                                                             "{} >= {}", axes[axis], *low, *high));
      }
    }
  }

  void check_sleep() {
    const auto speed = number("sleep.speed");
    const auto wake = number("sleep.wake_speed");
    if (speed && wake && *wake < *speed) {
      diagnostics_.error(region("sleep.wake_speed"), fmt::format("sleep.wake_speed = {} m/s must be >= sleep.speed = {} m/s (a "
                                                                 "ball slower than sleep.speed counts as quiet)", *wake, *speed));
    }
  }

  void check_release() {
    const auto low = number("release.r_min");
    const auto high = number("release.r_max");
    if (low && high && *low > *high) {
      diagnostics_.error(region("release.r_min"), fmt::format("release.r_min = {} m must be <= release.r_max = {} m", *low, *high));
    }
  }

  void check_water_effect() {
    if (!node("effects.water") || (root_.contains("terrain") && root_.contains("water"))) return;
    diagnostics_.error(region("effects.water"), "[effects.water] needs a [terrain] scene with a [water] body (level) to "
                                                "enter; add them or remove [effects.water]");
  }

  // The chosen bond law's sub-table is given, the other law's is not; stiffness without a linear contact.
  void check_bonds() {
    if (!node("effects.bonds")) return;
    const auto law = text("effects.bonds.law");
    if (!law) return;
    for (const auto& candidate : dem::bond_law_names()) {
      const std::string table = "effects.bonds." + candidate;
      if (candidate == *law && !node(table)) {
        diagnostics_.error(region("effects.bonds"), fmt::format("effects.bonds.law = \"{}\" needs its parameters in [{}]", *law, table));
      } else if (candidate != *law && node(table)) {
        diagnostics_.error(region(table), fmt::format("[{}] applies only when effects.bonds.law = \"{}\" (here \"{}\")", table,
                                                      candidate, *law));
      }
    }
    if (*law == "contact" && node("effects.bonds.contact") && text("contact.normal") != "linear" &&
        !node("effects.bonds.contact.normal_stiffness"))
      diagnostics_.error(region("effects.bonds.contact"), "missing effects.bonds.contact.normal_stiffness: the default is the "
                                                          "linear contact's, and contact.normal is not \"linear\"");
    const auto release = number("effects.bonds.release_time");
    const auto duration = number("time.duration");
    if (release && duration && *release >= *duration)
      diagnostics_.warning(region("effects.bonds.release_time"), fmt::format("effects.bonds.release_time = {} s is not before "
                                                                             "time.duration = {} s: no bonds are made", *release, *duration));
  }

  const toml::table& root_;
  Diagnostics& diagnostics_;
};

}  // namespace

void check_cross_fields(const toml::table& root, Diagnostics& diagnostics) { CrossChecker(root, diagnostics).run(); }

}  // namespace talus::pipeline::detail
