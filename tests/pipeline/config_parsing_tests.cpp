// Valid scenes: the typed SceneConfig they produce, the defaults filled in
// from the schema, the resolved TOML (which must load to the same scene), the
// recorded value locations and the stable-step hook.
#include "test_support.hpp"

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>

#include <fstream>

using namespace talus::pipeline;
using talus::pipeline::testing::minimal_scene;
using talus::pipeline::testing::ScratchDirectory;

TEST_CASE("a minimal scene loads into typed structs with defaults", "[fast]") {
  const SceneConfig config = parse_scene_config(minimal_scene(), "minimal.toml");
  CHECK(config.scene.name == "minimal");
  CHECK_FALSE(config.scene.description.has_value());
  CHECK(config.time.duration == 1.0);
  CHECK_FALSE(config.time.dt.has_value());
  CHECK(config.time.safety_factor == 0.2);
  CHECK(config.output.directory == "runs/minimal");
  CHECK(config.output.trajectory_interval == 0.0);
  CHECK(config.output.energy_interval == 0.01);
  CHECK(config.output.snapshot_interval == 1.0);
  CHECK_FALSE(config.domain.has_value());
  CHECK(config.neighbour.skin == 0.1);
  REQUIRE(config.materials.size() == 2);
  CHECK(config.materials[1].name == "limestone");
  CHECK(config.materials[1].density == 2500.0);
  CHECK_FALSE(config.materials[0].normal_stiffness.has_value());
  CHECK(config.contact.normal == NormalLaw::Linear);
  CHECK(config.contact.tangential == TangentialLaw::CoulombSpring);
  CHECK(config.contact.ball_ball.normal_stiffness == 1.0e6);
  CHECK(config.contact.ball_ball.friction == 0.5);
  CHECK(config.contact.ball_wall.friction == 0.4);
}

TEST_CASE("effects are set exactly when their table is present", "[fast]") {
  const SceneConfig config = parse_scene_config(minimal_scene(), "minimal.toml");
  REQUIRE(config.effects.gravity.has_value());
  CHECK(config.effects.gravity->acceleration == Float3{0.0, 0.0, -9.81});
  CHECK_FALSE(config.effects.viscous_damping.has_value());
  CHECK_FALSE(config.effects.local_damping.has_value());
  CHECK_FALSE(config.effects.rolling_resistance.has_value());

  const SceneConfig damped = parse_scene_config(minimal_scene() + R"(
[effects.viscous_damping.ball_wall]
restitution = 0.5

[effects.local_damping]

[effects.rolling_resistance]
law = "rolling_spring"
coefficient = 0.1
)", "damped.toml");
  REQUIRE(damped.effects.viscous_damping.has_value());
  CHECK_FALSE(damped.effects.viscous_damping->ball_ball.has_value());
  REQUIRE(damped.effects.viscous_damping->ball_wall.has_value());
  CHECK(damped.effects.viscous_damping->ball_wall->restitution == 0.5);
  CHECK_FALSE(damped.effects.viscous_damping->ball_wall->normal_ratio.has_value());
  CHECK(damped.effects.viscous_damping->ball_wall->shear_ratio == 0.0);
  CHECK(damped.effects.viscous_damping->normal_mode == ViscousNormalMode::Full);
  CHECK(damped.effects.viscous_damping->shear_damping_during_slip);
  REQUIRE(damped.effects.local_damping.has_value());
  CHECK(damped.effects.local_damping->coefficient == 0.7);
  REQUIRE(damped.effects.rolling_resistance.has_value());
  CHECK(damped.effects.rolling_resistance->law == RollingResistanceLaw::RollingSpring);
  CHECK(damped.effects.rolling_resistance->coefficient == 0.1);
  CHECK_FALSE(damped.effects.rolling_resistance->sag.has_value());
}

TEST_CASE("balls and walls get their defaults and references", "[fast]") {
  const SceneConfig config = parse_scene_config(minimal_scene(), "minimal.toml");
  REQUIRE(config.balls.size() == 2);
  CHECK(config.balls[0].material == "granite");
  CHECK(config.balls[0].material_index == 0);
  CHECK(config.balls[0].velocity == Float3{0, 0, 0});
  CHECK(config.balls[0].spin == Float3{0, 0, 0});
  CHECK(config.balls[1].material == "limestone");
  CHECK(config.balls[1].material_index == 1);
  CHECK(config.balls[1].radius == 0.2);
  REQUIRE(config.walls.size() == 1);
  CHECK(config.walls[0].name == "wall0");
  CHECK(config.walls[0].type == WallType::Plane);
  CHECK(config.walls[0].normal == Float3{0, 0, 1});  // normalised from [0, 0, 2]
  CHECK_FALSE(config.walls[0].file.has_value());
  CHECK_FALSE(config.walls[0].removal_time.has_value());
}

TEST_CASE("integers are accepted where floats are expected", "[fast]") {
  const SceneConfig config = parse_scene_config(minimal_scene() + "\n[domain]\nmin = [-1, -2, -3]\nmax = [1, 2, 3]\n",
                                                "domain.toml");
  REQUIRE(config.domain.has_value());
  CHECK(config.domain->min == Float3{-1, -2, -3});
  CHECK(config.domain->max == Float3{1, 2, 3});
}

TEST_CASE("mesh and terrain files resolve against the config file's folder", "[fast]") {
  ScratchDirectory scratch;
  scratch.write("meshes/box.obj", "v 0 0 0\n");
  scratch.write("terrain/dtm.tif", "not really a raster");
  const auto file = scratch.write("scenes/../scene.toml", minimal_scene() + R"(
[[wall]]
type = "mesh"
file = "meshes/box.obj"

[terrain]
dtm = "terrain/dtm.tif"
)");
  const SceneConfig config = load_scene_config(file);
  REQUIRE(config.walls.size() == 2);
  CHECK(config.walls[1].name == "wall1");
  CHECK(config.walls[1].file == (scratch.path() / "meshes/box.obj").lexically_normal());
  REQUIRE(config.terrain.has_value());
  CHECK(config.terrain->dtm == (scratch.path() / "terrain/dtm.tif").lexically_normal());
  CHECK(config.resolved_toml.find("file = \"" + (scratch.path() / "meshes/box.obj").lexically_normal().string() + "\"") !=
        std::string::npos);
}

TEST_CASE("the resolved config has every default and loads to the same scene", "[fast]") {
  const SceneConfig config = parse_scene_config(minimal_scene() + "\n[effects.viscous_damping.ball_ball]\nnormal_ratio = 0.3\n",
                                                "minimal.toml");
  const std::string& text = config.resolved_toml;
  CHECK(text.find("[time]\nduration = 1.0\nsafety_factor = 0.2\n") != std::string::npos);
  CHECK(text.find("directory = \"runs/minimal\"") != std::string::npos);
  CHECK(text.find("acceleration = [0.0, 0.0, -9.81]") != std::string::npos);
  CHECK(text.find("[effects.viscous_damping]\nnormal_mode = \"full\"\nshear_damping_during_slip = true\n") !=
        std::string::npos);
  CHECK(text.find("[[ball]]\nposition = [0.0, 0.0, 1.0]\nvelocity = [0.0, 0.0, 0.0]") != std::string::npos);
  CHECK(text.find("material = \"granite\"") != std::string::npos);

  const SceneConfig again = parse_scene_config(text, "resolved_config.toml");
  CHECK(again.resolved_toml == text);
  CHECK(again.balls.size() == config.balls.size());
  CHECK(again.balls[1].material_index == 1);
  CHECK(again.walls[0].name == "wall0");
  CHECK(again.effects.viscous_damping->ball_ball->normal_ratio == 0.3);
}

TEST_CASE("value locations are recorded for later messages", "[fast]") {
  const SceneConfig config = parse_scene_config(minimal_scene(), "minimal.toml", {"time.dt=0.001"});
  CHECK(config.locations.at("time.duration") == "minimal.toml:5:12");
  CHECK(config.locations.at("ball[1].radius") == "minimal.toml:37:10");
  CHECK(config.locations.at("time.dt") == "--set time.dt=0.001");
  CHECK_FALSE(config.locations.contains("time.safety_factor"));
}

TEST_CASE("validate_time_step names the stable limit", "[fast]") {
  const SceneConfig automatic = parse_scene_config(minimal_scene(), "minimal.toml");
  CHECK_FALSE(validate_time_step(automatic, 1e-4).has_value());
  CHECK(effective_time_step(automatic, 1e-4) == Catch::Approx(2e-5));

  const SceneConfig explicit_step = parse_scene_config(minimal_scene(), "minimal.toml", {"time.dt=0.001"});
  CHECK_FALSE(validate_time_step(explicit_step, 0.002).has_value());
  CHECK(effective_time_step(explicit_step, 0.002) == 0.001);
  const auto error = validate_time_step(explicit_step, 0.0005);
  REQUIRE(error.has_value());
  CHECK(error->find("--set time.dt=0.001: time.dt = 0.001 s must be below the stable limit 0.0005 s") == 0);
}

TEST_CASE("summarize describes the scene in one line", "[fast]") {
  const SceneConfig config = parse_scene_config(minimal_scene(), "minimal.toml");
  const std::string summary = summarize(config);
  CHECK(summary.find('\n') == std::string::npos);
  CHECK(summary.find("2 balls, 1 wall (1 plane, 0 mesh), 2 materials") == 0);
  CHECK(summary.find("effects: gravity") != std::string::npos);
}

TEST_CASE("a config file that does not exist is an input error", "[fast]") {
  CHECK_THROWS_AS(load_scene_config("/nonexistent/scene.toml"), talus::InputError);
}

TEST_CASE("parameters the contact laws ignore give warnings, not errors", "[fast]") {
  const SceneConfig config = parse_scene_config(minimal_scene(), "minimal.toml",
                                                {"contact.tangential=\"none\"", "material[1].youngs_modulus=1e9"});
  REQUIRE(config.warnings.size() == 3);
  CHECK(config.warnings[0] == "minimal.toml:17:19: warning: contact.ball_ball.shear_stiffness has no effect with "
                              "contact.normal = \"linear\" and contact.tangential = \"none\"");
  CHECK(config.warnings[1].starts_with("minimal.toml:21:19: warning: contact.ball_wall.shear_stiffness has no effect"));
  CHECK(config.warnings[2].starts_with("--set material[1].youngs_modulus=1e9: warning: material[1].youngs_modulus has no effect"));
  CHECK(parse_scene_config(minimal_scene(), "minimal.toml").warnings.empty());
}
