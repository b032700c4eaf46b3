// The [effects.bonds] keys: every bad input is refused naming the key and
// the constraint (unknown law with the registry's names, the law's sub-table
// missing or the other law's given, strengths and stiffnesses out of range,
// polygons and joint planes malformed); and the shipped bonded example runs
// end to end, writing bond_breaks.csv, bonds_intact.csv and the summary's
// intact_bonds_start / intact_bonds_end / bonds_removed_with_balls.
#include "pipeline/config.hpp"
#include "pipeline/run.hpp"
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

using namespace talus::pipeline;
using talus::pipeline::testing::diagnostics_of;
using talus::pipeline::testing::has_diagnostic;
using talus::pipeline::testing::joined;
using talus::pipeline::testing::minimal_scene;
using talus::pipeline::testing::ScratchDirectory;
using talus::pipeline::testing::csv_rows;
using talus::pipeline::testing::json_of;

namespace {

const std::string contact_bonds = "\n[effects.bonds]\n[effects.bonds.contact]\ntensile_strength = 1e9\nshear_strength = 1e9\n";

void check_refused(const std::string& text, const std::vector<std::string>& parts) {
  const auto diagnostics = diagnostics_of(minimal_scene() + text);
  INFO(joined(diagnostics));
  CHECK(has_diagnostic(diagnostics, parts));
}

}  // namespace

TEST_CASE("valid bond tables load with their defaults", "[fast][bonds]") {
  const SceneConfig config = parse_scene_config(minimal_scene() + contact_bonds, "scene.toml");
  REQUIRE(config.effects.bonds);
  CHECK(config.effects.bonds->law == BondLaw::Contact);
  CHECK(config.effects.bonds->gap_tolerance == 0.0);
  CHECK_FALSE(config.effects.bonds->release_time);
  REQUIRE(config.effects.bonds->contact);
  CHECK(config.effects.bonds->contact->tensile_strength == 1e9);
  CHECK(config.resolved_toml.find("[effects.bonds]\nlaw = \"contact\"\ngap_tolerance = 0.0\n") != std::string::npos);
  const SceneConfig parallel = parse_scene_config(
      minimal_scene() + "\n[effects.bonds]\nlaw = \"parallel\"\n[effects.bonds.parallel]\nnormal_stiffness = 1e10\nshear_stiffness = 5e9\n"
                        "tensile_strength = 1e6\ncohesive_strength = 2e6\n[[effects.bonds.polygon]]\nvertices = [[0, 0], [1, 0], [1, 1]]\n"
                        "[[effects.bonds.joint]]\npoint = [0, 0, 0]\nnormal = [0, 2, 0]\n",
      "scene.toml");
  REQUIRE(parallel.effects.bonds->parallel);
  CHECK(parallel.effects.bonds->parallel->radius_multiplier == 1.0);
  REQUIRE(parallel.effects.bonds->polygons.size() == 1);
  CHECK(parallel.effects.bonds->polygons[0].size() == 3);
  REQUIRE(parallel.effects.bonds->joints.size() == 1);
  CHECK(parallel.effects.bonds->joints[0].normal == Float3{0, 1, 0});
  CHECK(parallel.resolved_toml.find("vertices = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]") != std::string::npos);
}

TEST_CASE("bad bond keys are refused naming the key and the constraint", "[fast][bonds]") {
  check_refused("\n[effects.bonds]\nlaw = \"glue\"\n",
                {"effects.bonds.law = \"glue\" is not a valid choice", "valid choices: \"contact\", \"parallel\""});
  check_refused("\n[effects.bonds]\n", {"effects.bonds.law = \"contact\" needs its parameters in [effects.bonds.contact]"});
  check_refused(contact_bonds + "[effects.bonds.parallel]\nnormal_stiffness = 1e10\nshear_stiffness = 1e10\ntensile_strength = 1e6\n"
                                "cohesive_strength = 1e6\n",
                {"[effects.bonds.parallel] applies only when effects.bonds.law = \"parallel\" (here \"contact\")"});
  check_refused("\n[effects.bonds]\n[effects.bonds.contact]\ntensile_strength = -1.0\nshear_strength = 1e9\n",
                {"effects.bonds.contact.tensile_strength = -1.0 must be > 0"});
  check_refused("\n[effects.bonds]\n[effects.bonds.contact]\nshear_strength = 1e9\n",
                {"missing required key effects.bonds.contact.tensile_strength"});
  check_refused("\n[effects.bonds]\ngap_tolerance = -0.01\n[effects.bonds.contact]\ntensile_strength = 1e9\nshear_strength = 1e9\n",
                {"effects.bonds.gap_tolerance = -0.01 must be >= 0"});
  check_refused(contact_bonds + "strength = 1e9\n",
                {"unknown key 'strength' in [effects.bonds.contact]", "valid keys: tensile_strength, shear_strength"});
  check_refused("\n[effects.bonds]\nlaw = \"parallel\"\n[effects.bonds.parallel]\nnormal_stiffness = 1e10\nshear_stiffness = 1e10\n"
                "tensile_strength = 1e6\ncohesive_strength = 1e6\nradius_multiplier = 0\n",
                {"effects.bonds.parallel.radius_multiplier = 0 must be > 0"});
  check_refused(contact_bonds + "[[effects.bonds.polygon]]\nvertices = [[0, 0], [1, 0]]\n",
                {"effects.bonds.polygon[0].vertices has 2 points: a polygon needs at least 3 [x, y] points"});
  check_refused(contact_bonds + "[[effects.bonds.polygon]]\nvertices = [[0, 0], [1, 0, 2], [1, 1]]\n",
                {"effects.bonds.polygon[0].vertices[1]: expected a point [x, y] of two finite numbers, got array [1, 0, 2]"});
  check_refused(contact_bonds + "[[effects.bonds.joint]]\npoint = [0, 0, 0]\nnormal = [0, 0, 0]\n",
                {"effects.bonds.joint[0].normal = [0, 0, 0] must be non-zero"});
  check_refused(contact_bonds + "[[effects.bonds.joint]]\nnormal = [1, 0, 0]\n", {"missing required key effects.bonds.joint[0].point"});
  check_refused(contact_bonds + "\n[contact]\nnormal = \"hertz\"\ntangential = \"mindlin\"\n",
                {"missing effects.bonds.contact.normal_stiffness: the default is the linear contact's"});
}

TEST_CASE("the bonded example runs and writes the bond outputs", "[fast][bonds][run]") {
  ScratchDirectory scratch;
  const auto run_directory = scratch.path() / "run";
  const SceneConfig config = load_scene_config(std::filesystem::path(TALUS_SOURCE_DIR) / "configs/examples/bonded_block.toml");
  run_scene(config, RunOptions{"bonded_block.toml", run_directory.string(), 1, {}});
  const auto summary = json_of(run_directory / "summary.json");
  // 4 x 3 x 2 touching balls: 18 neighbours along the slope less the 6 across the joint, 16 across, 12 between layers.
  CHECK(summary.at("intact_bonds_start") == 40);
  const auto end = summary.at("intact_bonds_end").get<long>();
  CHECK(end < 40);
  const auto breaks = csv_rows(run_directory / "bond_breaks.csv");
  REQUIRE(!breaks.empty());
  CHECK(breaks[0] == std::vector<std::string>{"time_s", "ball_a", "ball_b", "x_m", "y_m", "z_m", "mode"});
  const auto removed = summary.at("bonds_removed_with_balls").get<long>();
  CHECK(static_cast<long>(breaks.size()) - 1 == 40 - end - removed);
  for (std::size_t k = 1; k < breaks.size(); ++k) CHECK((breaks[k][6] == "tension" || breaks[k][6] == "shear"));
  const auto intact = csv_rows(run_directory / "bonds_intact.csv");
  REQUIRE(intact.size() >= 3);
  CHECK(intact[0] == std::vector<std::string>{"time_s", "intact_bonds"});
  CHECK(intact[1] == std::vector<std::string>{"0", "40"});
  for (std::size_t k = 2; k < intact.size(); ++k) CHECK(std::stol(intact[k][1]) <= std::stol(intact[k - 1][1]));
  CHECK(std::stol(intact.back()[1]) == end);
  CHECK(std::stod(intact.back()[0]) == summary.at("simulated_time_s").get<double>());
  // The ledger holds: the energy released by the breaks is in energy.csv's columns.
  const auto energy = csv_rows(run_directory / "energy.csv");
  CHECK(std::find(energy[0].begin(), energy[0].end(), "dissipated_bond_breakage_J") != energy[0].end());
}
