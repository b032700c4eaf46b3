// --set KEY=VALUE: overrides by dotted path and array index, applied before
// validation, with errors located at the override instead of a file position.
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::pipeline;
using talus::pipeline::testing::diagnostics_of;
using talus::pipeline::testing::has_diagnostic;
using talus::pipeline::testing::joined;
using talus::pipeline::testing::minimal_scene;

TEST_CASE("overrides replace values of the file", "[fast]") {
  const SceneConfig config = parse_scene_config(
      minimal_scene(), "scene.toml",
      {"contact.ball_wall.friction=0.6", "time.duration=5", "ball[1].radius=0.25", "scene.name=renamed",
       "effects.gravity.acceleration=[0, 0, -1.62]", " time.dt = 1e-4"});
  CHECK(config.contact.ball_wall.friction == 0.6);
  CHECK(config.time.duration == 5.0);
  CHECK(config.balls[1].radius == 0.25);
  CHECK(config.balls[0].radius == 0.1);
  CHECK(config.scene.name == "renamed");
  CHECK(config.output.directory == "runs/renamed");
  CHECK(config.effects.gravity->acceleration == Float3{0, 0, -1.62});
  CHECK(config.time.dt == 1e-4);
}

TEST_CASE("overrides can add keys and switch effects on", "[fast]") {
  const SceneConfig config = parse_scene_config(
      minimal_scene(), "scene.toml",
      {"effects.local_damping.coefficient=0.3", "effects.viscous_damping.ball_wall.restitution=0.8",
       "ball[0].velocity=[1, 0, 0]", "wall[0]={type = \"plane\", point = [0, 0, -1], normal = [0, 0, 1]}"});
  REQUIRE(config.effects.local_damping.has_value());
  CHECK(config.effects.local_damping->coefficient == 0.3);
  REQUIRE(config.effects.viscous_damping.has_value());
  CHECK(config.effects.viscous_damping->ball_wall->restitution == 0.8);
  CHECK(config.balls[0].velocity == Float3{1, 0, 0});
  CHECK(config.walls[0].point == Float3{0, 0, -1});
}

TEST_CASE("a value that is not TOML is taken as a string", "[fast]") {
  const SceneConfig config = parse_scene_config(minimal_scene(), "scene.toml",
                                                {"scene.description=a quick test", "output.directory=out/run 1"});
  CHECK(config.scene.description == "a quick test");
  CHECK(config.output.directory == "out/run 1");
}

TEST_CASE("an invalid override value is validated like the file and located at the override", "[fast]") {
  auto diagnostics = diagnostics_of(minimal_scene(), {"contact.ball_wall.friction=-0.1"});
  REQUIRE(diagnostics.size() == 1);
  CHECK(diagnostics[0].text() ==
        "--set contact.ball_wall.friction=-0.1: error: contact.ball_wall.friction = -0.1 must be >= 0");
  CHECK(diagnostics[0].line == 0);

  diagnostics = diagnostics_of(minimal_scene(), {"time.duration=abc"});
  REQUIRE(diagnostics.size() == 1);
  CHECK(diagnostics[0].text() == "--set time.duration=abc: error: time.duration: expected float, got string \"abc\"");
}

TEST_CASE("an override of an unknown key gets a suggestion", "[fast]") {
  const auto diagnostics = diagnostics_of(minimal_scene(), {"contact.ball_wall.friktion=0.6", "tme.duration=2"});
  INFO(joined(diagnostics));
  REQUIRE(diagnostics.size() == 2);
  CHECK(has_diagnostic(diagnostics, {"--set contact.ball_wall.friktion=0.6: error: unknown key 'friktion' in "
                                     "[contact.ball_wall] (did you mean 'friction'?)"}));
  CHECK(has_diagnostic(diagnostics, {"--set tme.duration=2: error: unknown key 'tme' in the top-level table (did you mean 'time'?)"}));
}

TEST_CASE("a table created by an override carries the override's location", "[fast]") {
  const auto diagnostics = diagnostics_of(minimal_scene(), {"domain.min=[0, 0, 0]"});
  REQUIRE(diagnostics.size() == 1);
  CHECK(diagnostics[0].text() == "--set domain.min=[0, 0, 0]: error: missing required key domain.max");
}

TEST_CASE("malformed overrides and bad paths are reported, with the file's errors", "[fast]") {
  const std::string text = minimal_scene() + "\n[effects.local_damping]\ncoefficient = 2\n";
  const auto diagnostics =
      diagnostics_of(text, {"time.duration", "ball[x].radius=1", "ball[5].radius=1", "ball.0.radius=1",
                            "time.duration.unit=1", "scene[0].name=x", "layer[0].depth=1"});
  INFO(joined(diagnostics));
  REQUIRE(diagnostics.size() == 8);
  CHECK(diagnostics[0].text() == "scene.toml:41:15: error: effects.local_damping.coefficient = 2 must be < 1");
  CHECK(diagnostics[1].text() == "--set time.duration: error: expected KEY=VALUE, e.g. --set contact.ball_wall.friction=0.6");
  CHECK(diagnostics[2].message.starts_with("invalid key 'ball[x].radius'"));
  CHECK(diagnostics[3].text() == "--set ball[5].radius=1: error: index 5 is out of range: 'ball' has 2 entries");
  CHECK(diagnostics[4].text() == "--set ball.0.radius=1: error: 'ball' is an array of tables; pick an entry with a "
                                 "zero-based index in brackets, e.g. ball[0]");
  CHECK(diagnostics[5].text() == "--set time.duration.unit=1: error: 'time.duration' is a float, not a table");
  CHECK(diagnostics[6].text() == "--set scene[0].name=x: error: 'scene' is a table, not an array");
  CHECK(diagnostics[7].text() == "--set layer[0].depth=1: error: 'layer' has no entries to index (the file defines none)");
}

TEST_CASE("later overrides win over earlier ones", "[fast]") {
  const SceneConfig config = parse_scene_config(minimal_scene(), "scene.toml", {"time.duration=2", "time.duration=3"});
  CHECK(config.time.duration == 3.0);
  CHECK(config.locations.at("time.duration") == "--set time.duration=3");
}
