// Invalid scenes: each kind of error the validator reports, with its exact
// FILE:LINE:COLUMN and message, and several errors reported together.
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::pipeline;
using talus::pipeline::testing::diagnostics_of;
using talus::pipeline::testing::has_diagnostic;
using talus::pipeline::testing::joined;
using talus::pipeline::testing::minimal_scene;
using talus::pipeline::testing::ScratchDirectory;

namespace {

// minimal_scene() with `from` replaced by `to` (which must occur once).
std::string edited(const std::string& from, const std::string& to) {
  std::string text = minimal_scene();
  const auto position = text.find(from);
  REQUIRE(position != std::string::npos);
  return text.replace(position, from.size(), to);
}

}  // namespace

TEST_CASE("an unknown key names its table, the nearest key and the valid keys", "[fast]") {
  const auto diagnostics = diagnostics_of(edited("friction = 0.4", "fricton = 0.4"));
  REQUIRE(diagnostics.size() == 1);
  CHECK(diagnostics[0].text() ==
        "scene.toml:22:1: error: unknown key 'fricton' in [contact.ball_wall] (did you mean 'friction'?); valid keys: "
        "normal_stiffness, shear_stiffness, friction, youngs_modulus, poisson_ratio");
  CHECK(diagnostics[0].line == 22);
  CHECK(diagnostics[0].column == 1);
}

TEST_CASE("unknown tables and keys in array entries are reported", "[fast]") {
  const auto diagnostics = diagnostics_of(minimal_scene() + "\n[contcat]\nx = 1\n[[ball]]\nposition = [0, 1, 1]\nraduis = 0.1\n");
  INFO(joined(diagnostics));
  CHECK(has_diagnostic(diagnostics, {"scene.toml:40:2: error: unknown key 'contcat' in the top-level table (did you mean 'contact'?)"}));
  CHECK(has_diagnostic(diagnostics, {"scene.toml:44:1: error: unknown key 'raduis' in [[ball]] entry ball[2] (did you mean 'radius'?)"}));
  CHECK(has_diagnostic(diagnostics, {"scene.toml:42:1: error: missing required key ball[2].radius"}));
}

TEST_CASE("a far-off unknown key gets no suggestion", "[fast]") {
  const auto diagnostics = diagnostics_of(edited("[scene]\n", "[scene]\ncolour = \"red\"\n"));
  REQUIRE(diagnostics.size() == 1);
  CHECK(diagnostics[0].message.find("did you mean") == std::string::npos);
  CHECK(diagnostics[0].message.find("valid keys: name, description") != std::string::npos);
}

TEST_CASE("wrong types name the key, the expected and the given type", "[fast]") {
  const auto diagnostics = diagnostics_of(edited("duration = 1.0", "duration = \"long\""));
  REQUIRE(diagnostics.size() == 1);
  CHECK(diagnostics[0].text() == "scene.toml:5:12: error: time.duration: expected float, got string \"long\"");

  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "\n[release]\nr_min = 0.1\nr_max = 0.2\nball_count = 2.5\n"),
                       {"scene.toml:43:14: error: release.ball_count: expected integer, got float 2.5"}));
  CHECK(has_diagnostic(diagnostics_of(edited("position = [0, 0, 1]", "position = [0, 0]")),
                       {"scene.toml:32:12: error: ball[0].position: expected float3 (an array of 3 numbers), got an "
                        "array of 2 elements"}));
  CHECK(has_diagnostic(diagnostics_of(edited("position = [0, 0, 1]", "position = [0, \"a\", 1]")),
                       {"scene.toml:32:16: error: ball[0].position[1]: expected a finite number, got string \"a\""}));
  CHECK(has_diagnostic(diagnostics_of(edited("[effects.gravity]", "[[effects.gravity]]")),
                       {"effects.gravity: expected a table [effects.gravity], got array (write [effects.gravity], not "
                        "[[effects.gravity]])"}));
  CHECK(has_diagnostic(diagnostics_of(edited("[[wall]]", "[wall]")),
                       {"wall: expected an array of tables [[wall]], got table (write [[wall]], not [wall])"}));
}

TEST_CASE("values out of range name the key, the value and the constraint", "[fast]") {
  auto diagnostics = diagnostics_of(edited("friction = 0.4", "friction = -0.1"));
  REQUIRE(diagnostics.size() == 1);
  CHECK(diagnostics[0].text() == "scene.toml:22:12: error: contact.ball_wall.friction = -0.1 must be >= 0");

  CHECK(has_diagnostic(diagnostics_of(edited("radius = 0.1", "radius = 0")), {"ball[0].radius = 0 must be > 0"}));
  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "\n[effects.local_damping]\ncoefficient = 1.0\n"),
                       {"effects.local_damping.coefficient = 1.0 must be < 1"}));
  CHECK(has_diagnostic(diagnostics_of(edited("duration = 1.0", "duration = 1.0\nsafety_factor = 1.5")),
                       {"time.safety_factor = 1.5 must be <= 1"}));
  CHECK(has_diagnostic(diagnostics_of(edited("duration = 1.0", "duration = inf")), {"time.duration = inf must be finite"}));
  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "\n[release]\nr_min = 1.0\nr_max = 2.0\nball_count = 10\nsettling_safety_factor = 0\n"),
                       {"release.settling_safety_factor = 0 must be > 0"}));
  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "\n[neighbour]\nsort_interval = 5000000000\n"),
                       {"neighbour.sort_interval = 5000000000 must be <= 4294967295"}));
  CHECK(has_diagnostic(diagnostics_of(edited("normal = [0, 0, 2]", "normal = [0, 0, 0]")),
                       {"scene.toml:29:10: error: wall[0].normal = [0, 0, 0] must be non-zero"}));
}

TEST_CASE("missing required keys are reported at their table", "[fast]") {
  CHECK(has_diagnostic(diagnostics_of(edited("duration = 1.0", "")),
                       {"scene.toml:4:1: error: missing required key time.duration"}));
  CHECK(has_diagnostic(diagnostics_of(edited("[time]\nduration = 1.0", "")),
                       {"scene.toml: error: missing required key time.duration"}));
  CHECK(has_diagnostic(diagnostics_of(edited("point = [0, 0, 0]\n", "")),
                       {"scene.toml:26:1: error: missing required key wall[0].point (required when type = \"plane\")"}));
  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "\n[effects.rolling_resistance]\nlaw = \"sag\"\n"),
                       {"missing required key effects.rolling_resistance.sag (required when law = \"sag\")"}));
}

TEST_CASE("an unknown choice lists the valid choices", "[fast]") {
  const auto diagnostics = diagnostics_of(minimal_scene() + "\n[contact]\nnormal = \"hertzz\"\n");
  REQUIRE(diagnostics.size() == 1);
  CHECK(diagnostics[0].text() == "scene.toml:41:10: error: contact.normal = \"hertzz\" is not a valid choice (did you "
                                 "mean \"hertz\"?); valid choices: \"linear\", \"hertz\"");
}

TEST_CASE("keys of another variant do not apply", "[fast]") {
  const auto diagnostics = diagnostics_of(edited("normal = [0, 0, 2]", "normal = [0, 0, 2]\nfile = \"floor.stl\""));
  CHECK(has_diagnostic(diagnostics, {"scene.toml:30:8: error: wall[0].file applies only when type = \"mesh\" (here type = \"plane\")"}));
}

TEST_CASE("cross-field checks", "[fast]") {
  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "\n[release]\nr_min = 0.5\nr_max = 0.2\nball_count = 10\n"),
                       {"scene.toml:41:9: error: release.r_min = 0.5 m must be <= release.r_max = 0.2 m"}));
  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "\n[effects.viscous_damping.ball_ball]\nnormal_ratio = 0.1\nrestitution = 0.5\n"),
                       {"scene.toml:42:15: error: effects.viscous_damping.ball_ball: give either normal_ratio or "
                        "restitution, not both"}));
  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "\n[effects.viscous_damping.ball_wall]\nshear_ratio = 0.1\n"),
                       {"effects.viscous_damping.ball_wall: give one of normal_ratio or restitution"}));
  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "\n[contact]\nnormal = \"hertz\"\n"),
                       {"contact.normal = \"hertz\" and contact.tangential = \"coulomb_spring\" are not a valid pair; "
                        "valid pairs: linear + coulomb_spring, linear + none, hertz + mindlin, hertz + none"}));
  CHECK(has_diagnostic(diagnostics_of(edited("material = \"limestone\"", "material = \"limestnoe\"")),
                       {"scene.toml:38:12: error: ball[1].material = \"limestnoe\" names no [[material]] (did you mean "
                        "\"limestone\"?); defined: \"granite\", \"limestone\""}));
  CHECK(has_diagnostic(diagnostics_of(edited("name = \"limestone\"", "name = \"granite\"")),
                       {"material[1].name = \"granite\": another [[material]] has that name (material[0])"}));
  CHECK(has_diagnostic(diagnostics_of(minimal_scene() + "\n[domain]\nmin = [0, 0, 0]\nmax = [1, 0, 1]\n"),
                       {"domain.min must be below domain.max on every axis; on y: 0 >= 0"}));
  CHECK(has_diagnostic(diagnostics_of(edited("duration = 1.0", "duration = 1.0\ndt = 2.0")),
                       {"time.dt = 2 s must not exceed time.duration = 1 s"}));
}

TEST_CASE("balls need a material", "[fast]") {
  const auto diagnostics = diagnostics_of("[time]\nduration = 1\n[[ball]]\nposition = [0, 0, 0]\nradius = 1\n");
  REQUIRE(diagnostics.size() == 1);
  CHECK(diagnostics[0].text() == "scene.toml:3:1: error: [[ball]] needs at least one [[material]]");
}

TEST_CASE("each contact law asks for its parameters", "[fast]") {
  CHECK(has_diagnostic(diagnostics_of(edited("normal_stiffness = 1.0e6\n", "")),
                       {"scene.toml:15:1: error: missing contact.ball_ball.normal_stiffness: contact.normal = \"linear\" "
                        "needs it unless every [[material]] sets normal_stiffness"}));
  const std::string hertz = minimal_scene() + "\n[contact]\nnormal = \"hertz\"\ntangential = \"mindlin\"\n";
  const auto diagnostics = diagnostics_of(hertz);
  INFO(joined(diagnostics));
  CHECK(has_diagnostic(diagnostics, {"scene.toml:7:1: error: material[0] needs youngs_modulus for contact.normal = \"hertz\""}));
  CHECK(has_diagnostic(diagnostics, {"missing contact.ball_wall.poisson_ratio: contact.normal = \"hertz\" needs it for the walls"}));
}

TEST_CASE("water entry in a scene without terrain and water body is refused, naming the cross-check", "[fast]") {
  const auto diagnostics = diagnostics_of(minimal_scene() + "\n[effects.water]\n");
  INFO(joined(diagnostics));
  CHECK(has_diagnostic(diagnostics, {"scene.toml", "[effects.water]", "[terrain]"}));
}

TEST_CASE("a missing input file names the path as written and as resolved", "[fast]") {
  ScratchDirectory scratch;
  const auto file = scratch.write("scenes/scene.toml", minimal_scene() + "\n[[wall]]\ntype = \"mesh\"\nfile = \"meshes/slope.stl\"\n");
  try {
    load_scene_config(file);
    FAIL("loaded a scene whose mesh file is missing");
  } catch (const ConfigError& error) {
    REQUIRE(error.diagnostics().size() == 1);
    CHECK(error.diagnostics()[0].text() ==
          file.string() + ":42:8: error: wall[1].file: file not found: 'meshes/slope.stl' (resolved against the config "
                          "file's folder: '" + (scratch.path() / "scenes/meshes/slope.stl").string() + "')");
  }
}

TEST_CASE("several errors in one file are all reported, in file order", "[fast]") {
  const std::string text = edited("duration = 1.0", "duration = -1") + "\n[contact]\nnormal = \"hetz\"\n[[ball]]\nradius = 0.1\n";
  const auto diagnostics = diagnostics_of(text);
  INFO(joined(diagnostics));
  REQUIRE(diagnostics.size() == 3);
  CHECK(diagnostics[0].text() == "scene.toml:5:12: error: time.duration = -1 must be > 0");
  CHECK(diagnostics[1].line == 41);
  CHECK(diagnostics[1].message.find("contact.normal = \"hetz\" is not a valid choice") == 0);
  CHECK(diagnostics[2].text() == "scene.toml:42:1: error: missing required key ball[2].position");
}

TEST_CASE("TOML syntax errors give the file position", "[fast]") {
  const auto diagnostics = diagnostics_of("[time]\nduration = [1,\n", {}, "broken.toml");
  REQUIRE(diagnostics.size() == 1);
  CHECK(diagnostics[0].location.starts_with("broken.toml:"));
  CHECK(diagnostics[0].line >= 2);
  CHECK(diagnostics[0].message.starts_with("TOML syntax: "));
  const auto duplicate = diagnostics_of("[time]\nduration = 1\nduration = 2\n", {}, "twice.toml");
  REQUIRE(duplicate.size() == 1);
  CHECK(duplicate[0].location.starts_with("twice.toml:3:"));
}
