// The accuracy–cost study (`talus bench accuracy`, issue 8) in a tiny
// configuration: the small lake slope of the coupling tests (12 balls, water at 56 m,
// 12 s), two values of the safety factor, of the mesh tolerance and of the packing seed (a
// knob that re-packs), a knob whose key the schema lacks, and one whose reference run fails. Checks the outputs' structure (JSON, CSV,
// markdown, PNG figures, the report's sections), the invariants (the
// reference run differs from itself by zero; the scene's default setting is
// run once and shared), the rolling-resistance case against the stopping
// distance computed here from the paper's Eqs. 9-16, and the first-order
// convergence of the restitution error in the time step. Also the L1
// difference of two entered-mass curves against a hand-computed value.
#include "pipeline/accuracy_metrics.hpp"
#include "pipeline/accuracy_study.hpp"
#include "pipeline/build_identity.hpp"
#include "pipeline/report.hpp"
#include "support/scratch_directory.hpp"
#include "support/slope_rasters.hpp"
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

using namespace talus;
using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using talus::pipeline::testing::text_of;
using talus::pipeline::testing::json_of;

namespace {

constexpr double sag = 0.01, r_min = 1.5, r_max = 2.0;  // m

std::string scene_text() {
  return R"(
[scene]
name = "tiny_study"
[time]
duration = 12.0
safety_factor = 0.2
[output]
energy_interval = 0.0
snapshot_interval = 0.0
[neighbour]
skin = 0.5
)" + talus::test::slope_scene_sections(0.2, std::nullopt) + R"([effects.viscous_damping.ball_ball]
restitution = 0.5
[effects.rolling_resistance]
law = "sag"
sag = 0.01
[water]
level = 56.0
[effects.water]
cell_size = 20.0
output_interval = 0.5
)";
}

const char* plan_text = R"(
[study]
scene = "scene.toml"
[[knob]]
name = "safety_factor"
description = "time-step safety factor"
key = "time.safety_factor"
values = [0.1, 0.2]
reference = 0.1
[[knob]]
name = "mesh_tolerance"
key = "terrain.mesh_tolerance"
values = [0.2, 1.0]
reference = 0.2
[[knob]]
name = "dt"
key = "time.dt"
values = [1.0, 0.005]
reference = 1.0
[[knob]]
name = "future"
requires = ["nonexistent_table.enabled"]
[[knob.setting]]
label = "off"
[[knob.setting]]
label = "on"
[[knob]]
name = "seed"
key = "release.seed"
values = [1, 2]
reference = 1
)";

void write_inputs(const test::ScratchDirectory& scratch) {
  scratch.write("terrain.asc", test::slope_grid(false));
  scratch.write("terrain.prj", test::utm_33_north_prj);
  scratch.write("detachment.asc", test::slope_grid(true));
  scratch.write("detachment.prj", test::utm_33_north_prj);
  scratch.write("scene.toml", scene_text());
  scratch.write("plan.toml", plan_text);
}

const nlohmann::json& analytic_case(const nlohmann::json& setting, const std::string& name) {
  for (const auto& a : setting.at("analytic"))
    if (a.at("name") == name) return a;
  FAIL("no analytic case " << name);
  throw std::logic_error("unreachable");
}

}  // namespace

TEST_CASE("accuracy study: the L1 difference of two entered-mass curves is (1/T) ∫ |a - b| dt / scale", "[fast][accuracy]") {
  // a rises 0 -> 1 over [0, 1]; b over [1, 2]; |a - b| is a triangle of area 1 over [0, 2], then 0 to T = 3.
  const double l1 = pipeline::normalised_l1_difference({0, 1, 2}, {0, 1, 1}, {0, 1, 2, 3}, {0, 0, 1, 1}, 2.0);
  CHECK_THAT(l1, WithinAbs(1.0 / 3.0 / 2.0, 1e-12));
  CHECK(pipeline::normalised_l1_difference({0, 1}, {0, 5}, {0, 1}, {0, 5}, 1.0) == 0.0);
  CHECK(std::isnan(pipeline::normalised_l1_difference({}, {}, {0, 1}, {0, 5}, 1.0)));
}

TEST_CASE("accuracy study in a tiny configuration: tables, figures, shared runs, analytic errors and the report", "[fast][accuracy]") {
  test::ScratchDirectory scratch("accuracy-study");
  write_inputs(scratch);
  const std::filesystem::path out = scratch.file("study");
  pipeline::AccuracyStudyOptions options;
  options.plan_file = scratch.file("plan.toml");
  options.output_directory = out;
  REQUIRE(pipeline::run_accuracy_study(options) == 0);

  const nlohmann::json study = json_of(out / "accuracy_study.json");
  REQUIRE(study.at("knobs").size() == 5);
  const auto& safety = study.at("knobs")[0];
  const auto& tolerance = study.at("knobs")[1];
  const auto& dt = study.at("knobs")[2];
  const auto& future = study.at("knobs")[3];
  const auto& seed = study.at("knobs")[4];
  // A run that fails (dt over the stable limit, found when the run starts) is recorded, and the study goes on with
  // the nearest setting that ran as the reference.
  CHECK_THAT(dt.at("settings")[0].at("error").get<std::string>(), ContainsSubstring("stable limit"));
  CHECK(dt.at("settings")[0].at("outcome").at("wall_time_s").is_null());
  CHECK(dt.at("settings")[1].at("reference") == true);
  CHECK_THAT(dt.at("reference_note").get<std::string>(), ContainsSubstring("compared with 0.005 instead"));
  CHECK_THAT(future.at("unavailable").get<std::string>(), ContainsSubstring("nonexistent_table.enabled"));
  CHECK(future.at("settings").empty());
  for (const auto* knob : {&safety, &tolerance}) {
    const auto& settings = knob->at("settings");
    REQUIRE(settings.size() == 2);
    const auto& reference = settings[0];
    CHECK(reference.at("reference") == true);
    for (const char* key : {"entered_mass_l1", "first_entry_time_s", "runout_duration_95_s", "travel_angle_deg"})
      if (!reference.at("differences").at(key).is_null()) CHECK(reference.at("differences").at(key) == 0.0);
    CHECK(reference.at("outcome").at("wall_time_s").get<double>() > 0.0);
    CHECK(reference.at("cpu_seconds").get<double>() > 0.0);
    CHECK(reference.at("outcome").at("first_entry_time_s").is_number());  // the lake is reached: the entry figures are compared
    const std::string name = knob->at("name");
    const std::string csv = text_of(out / ("accuracy_" + name + ".csv"));
    CHECK(std::count(csv.begin(), csv.end(), '\n') == 3);  // header and two settings
    CHECK_THAT(csv, ContainsSubstring("rolling_resistance_relative_error"));
    CHECK(text_of(out / ("accuracy_" + name + ".png")).compare(1, 3, "PNG") == 0);
  }
  // safety 0.2 and tolerance 0.2 are both the scene itself: one run, shared.
  CHECK(safety.at("settings")[1].at("scene_default") == true);
  CHECK(tolerance.at("settings")[0].at("shared") == true);
  CHECK(tolerance.at("settings")[0].at("run_directory") == safety.at("settings")[1].at("run_directory"));
  CHECK(tolerance.at("settings")[1].at("outcome").at("steps").get<double>() > 0.0);
  // Each run's output.directory is its own, so the stage cache (the mesh here) lies beside the
  // study's runs, not beside the scene's default output directory under the working directory,
  // whose cache earlier runs may have filled.
  CHECK(std::filesystem::exists(out / "runs" / ".talus-cache"));
  const std::string first_run = safety.at("settings")[0].at("run_directory");
  CHECK_THAT(text_of(out / first_run / "resolved_config.toml"), ContainsSubstring((out / first_run).string()));
  // A knob that re-packs the release gives each setting a cache of its own, so each pays for its
  // packing, the scene's own seed too: not shared with the run of the scene the other knobs share.
  for (const auto& setting : seed.at("settings")) {
    const std::string run = setting.at("run_directory");
    INFO("seed run " << run);
    CHECK(setting.at("shared") == false);
    CHECK(run != first_run);
    CHECK_THAT(text_of(out / run / "run.log"), ContainsSubstring("release: packed"));
    CHECK(std::filesystem::exists(out / run / ".talus-cache"));
  }
  CHECK(seed.at("settings")[0].at("scene_default") == true);
  // The scene's own stages were made before the knobs: the first run found its packing cached.
  CHECK(study.at("scene_stage_cpu_seconds").get<double>() > 0.0);
  CHECK_THAT(text_of(out / first_run / "run.log"), ContainsSubstring("release: reused the packed release"));

  // Rolling resistance by sag, r = (r_min + r_max) / 2, v0 = 10 m/s: d = v0^2 / (2 a), a = 2/7 g c_rr / (r_rr - 0.4 r).
  const double r = 0.5 * (r_min + r_max), c_rr = std::sqrt(2 * r * sag - sag * sag), r_rr = r - sag;
  const double exact = 100.0 / (2.0 * (2.0 / 7.0 * 9.81 * c_rr / (r_rr - 0.4 * r)));
  const auto& fine = safety.at("settings")[0];
  const auto& rolling = analytic_case(fine, "rolling_resistance");
  CHECK_THAT(rolling.at("exact").get<double>(), WithinRel(exact, 1e-12));
  CHECK_THAT(rolling.at("measured").get<double>(), WithinRel(exact, 0.01));  // the verification test's tolerance at safety 0.1
  // The dashpot's restitution error is first order in the step: halving it about halves the error (paper Eqs. 5-8).
  const double coarse_error = analytic_case(safety.at("settings")[1], "restitution_ball_wall").at("relative_error");
  const double fine_error = analytic_case(fine, "restitution_ball_wall").at("relative_error");
  INFO("restitution error at safety 0.2: " << coarse_error << ", at 0.1: " << fine_error);
  CHECK(coarse_error / fine_error > 1.5);
  CHECK(coarse_error / fine_error < 2.5);

  const std::string markdown = text_of(out / "accuracy_study.md");
  CHECK_THAT(markdown, ContainsSubstring("## time-step safety factor (`safety_factor`)"));
  CHECK_THAT(markdown, ContainsSubstring("0.1 (reference)"));
  CHECK_THAT(markdown, ContainsSubstring("Not run: the scene schema of this build has no key 'nonexistent_table.enabled'"));

  const std::filesystem::path page = scratch.file("report.html");
  pipeline::write_report({out}, page);
  const std::string html = text_of(page);
  CHECK_THAT(html, ContainsSubstring("id=\"accuracy-safety_factor\""));
  CHECK_THAT(html, ContainsSubstring("id=\"accuracy-mesh_tolerance\""));
  CHECK_THAT(html, ContainsSubstring("Not run: the scene schema"));
  CHECK_THAT(html, ContainsSubstring("data:image/png;base64,"));

  // The build that ran the study and each run is recorded; runs reused from another build are counted as such.
  const std::string fingerprint(pipeline::engine_fingerprint());
  CHECK(study.at("engine_fingerprint") == fingerprint);
  CHECK(safety.at("settings")[0].at("outcome").at("engine_fingerprint") == fingerprint);
  CHECK_THAT(markdown, ContainsSubstring("(engine " + pipeline::engine_fingerprint_short() + ")"));
  CHECK_THAT(markdown, !ContainsSubstring("another build of the engine"));
  const std::filesystem::path summary = out / safety.at("settings")[0].at("run_directory").get<std::string>() / "summary.json";
  nlohmann::json older = json_of(summary);
  older["engine_fingerprint"] = std::string(64, '0');
  std::ofstream(summary) << older.dump(2);
  options.reuse_runs = true;
  REQUIRE(pipeline::run_accuracy_study(options) == 0);
  const std::string reused = text_of(out / "accuracy_study.md");
  CHECK_THAT(reused, ContainsSubstring("runs were taken from an earlier study"));
  CHECK_THAT(reused, ContainsSubstring("1 of the reused runs were made by another build of the engine"));
}

TEST_CASE("talus bench accuracy refuses an unknown knob naming the plan's knobs (exit 2)", "[fast][accuracy]") {
  test::ScratchDirectory scratch("accuracy-cli");
  write_inputs(scratch);
  const auto result =
      pipeline::testing::run_talus(fmt::format("bench accuracy --plan {} -o {} --knob nonsense", scratch.file("plan.toml"), scratch.file("out")));
  CHECK(result.exit_code == 2);
  CHECK_THAT(result.output, ContainsSubstring("no knob named 'nonsense'"));
  CHECK_THAT(result.output, ContainsSubstring("dt, future, mesh_tolerance, safety_factor, seed"));
}

// The shipped plan is the study bench/RESULTS.md records: a knob there whose key the
// schema lost (or that a typo misnames) would be skipped with a message, and the study
// would silently be one knob short. So every knob of it must be available, name its
// reference among its settings, and mark exactly one setting as the demo's own: the
// demo's value of a moved key, or the setting written `default = true`.
TEST_CASE("the shipped study plan reads against the demo, and every knob of it is available", "[fast][accuracy]") {
  const pipeline::StudyPlan plan = pipeline::read_study_plan(std::string(TALUS_SOURCE_DIR) + "/bench/accuracy_study.toml");
  std::vector<std::string> names;
  for (const auto& knob : plan.knobs) {
    INFO("knob " << knob.name);
    names.push_back(knob.name);
    CHECK(knob.unavailable.empty());
    REQUIRE(knob.settings.size() >= 2);
    CHECK(knob.reference < knob.settings.size());
    const auto defaults = std::count_if(knob.settings.begin(), knob.settings.end(), [](const auto& s) { return s.is_scene_default; });
    CHECK(defaults == 1);
  }
  for (const char* expected : {"safety_factor", "skin", "mesh_tolerance", "ball_count", "settling_steps", "settling_safety_factor", "sleep", "seed"})
    CHECK(std::find(names.begin(), names.end(), expected) != names.end());
  // The packing's time step is compared on settled heaps: each of its settings carries the cap.
  for (const auto& knob : plan.knobs)
    if (knob.name == "settling_safety_factor")
      for (const auto& setting : knob.settings) {
        INFO("setting " << setting.label);
        CHECK(std::count(setting.overrides.begin(), setting.overrides.end(), "release.settling_steps=400000") == 1);
      }
}

// A knob's own `overrides` table: added to every setting of the knob, after the knob's own key
// (so a packing knob can hold a step cap off the scene's value for all its settings), while the
// scene's own setting is still the one whose knob key equals the scene's value (0.2 here, the
// schema's default). A key that the settings set too is refused, naming the plan's line and the
// setting; so is an `overrides` that is not a table.
TEST_CASE("a knob's own overrides reach every one of its settings, and one its settings set too is refused", "[fast][accuracy]") {
  test::ScratchDirectory scratch("accuracy-knob-overrides");
  write_inputs(scratch);
  const auto plan_with = [&](const std::string& overrides) {
    scratch.write("knob_plan.toml", "[study]\nscene = \"scene.toml\"\n[[knob]]\nname = \"settling\"\nkey = \"release.settling_safety_factor\"\n"
                                    "values = [0.1, 0.2, 0.4]\nreference = 0.1\n" + overrides);
    return scratch.file("knob_plan.toml");
  };
  const pipeline::StudyPlan plan = pipeline::read_study_plan(plan_with("overrides = { \"release.settling_steps\" = 5000 }\n"));
  REQUIRE(plan.knobs.size() == 1);
  const auto& settings = plan.knobs[0].settings;
  REQUIRE(settings.size() == 3);
  const char* expected[] = {"release.settling_safety_factor=0.1", "release.settling_safety_factor=0.2", "release.settling_safety_factor=0.4"};
  for (std::size_t i = 0; i < settings.size(); ++i) {
    INFO("setting " << settings[i].label);
    CHECK(settings[i].overrides == std::vector<std::string>{expected[i], "release.settling_steps=5000"});
    CHECK(settings[i].is_scene_default == (settings[i].label == "0.2"));
  }
  CHECK_THROWS_WITH(pipeline::read_study_plan(plan_with("overrides = { \"release.settling_safety_factor\" = 0.3 }\n")),
                    ContainsSubstring("knob_plan.toml:8: knob 'settling'") &&
                        ContainsSubstring("'overrides' sets 'release.settling_safety_factor', which its setting '0.1' sets too"));
  CHECK_THROWS_WITH(pipeline::read_study_plan(plan_with("overrides = 5000\n")), ContainsSubstring("'overrides' must be a table"));
  // A bad value in the knob's overrides fails as any setting's does: when the scene loads with it.
  CHECK_THROWS_WITH(pipeline::read_study_plan(plan_with("overrides = { \"release.settling_steps\" = -1 }\n")),
                    ContainsSubstring("release.settling_steps"));
}
