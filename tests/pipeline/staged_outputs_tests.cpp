// A run's outputs appear under their final names together or not at all
// (pipeline/staged_outputs.hpp): StagedOutputs on its own, and a terrain run
// into a lake (wall meshes, snapshots, the water-entry source and the other
// outputs) whose last output fails: every file it wrote keeps its .partial
// name, and they are exactly the files the same run publishes when nothing
// fails.
#include "pipeline/config.hpp"
#include "pipeline/errors.hpp"
#include "pipeline/run.hpp"
#include "pipeline/staged_outputs.hpp"
#include "support/file_text.hpp"
#include "support/scratch_directory.hpp"
#include "support/slope_rasters.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <algorithm>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>

using namespace talus;
using Catch::Matchers::ContainsSubstring;
using talus::test::ScratchDirectory;
using talus::test::text_of;

namespace {

std::set<std::string> file_names(const std::filesystem::path& directory) {
  std::set<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(directory)) names.insert(entry.path().filename().string());
  return names;
}

// The small lake slope of the coupling tests, 3 s of it, with snapshots, the
// water-entry source (and its dtopo file).
std::string lake_scene(const ScratchDirectory& scratch) {
  scratch.write("terrain.asc", talus::test::slope_grid(false));
  scratch.write("terrain.prj", talus::test::utm_33_north_prj);
  scratch.write("detachment.asc", talus::test::slope_grid(true));
  scratch.write("detachment.prj", talus::test::utm_33_north_prj);
  const std::string text = "[scene]\nname = \"staged_lake\"\n[time]\nduration = 3.0\n[output]\nenergy_interval = 0.5\nsnapshot_interval = 1.0\n" +
                           talus::test::slope_scene_sections(0.2, std::nullopt) +
                           "[water]\nlevel = 50.0\n[effects.water]\ncell_size = 20.0\noutput_interval = 0.5\ndtopo = true\n";
  return scratch.write("scene.toml", text).string();
}

}  // namespace

TEST_CASE("staged outputs are renamed together, in order, and only when all were written", "[fast][staged_outputs]") {
  ScratchDirectory scratch;
  pipeline::StagedOutputs staged(scratch.path());
  const auto first = staged.stage("first.csv");
  CHECK(first == scratch.path() / "first.csv.partial");
  scratch.write("first.csv.partial", "1\n");
  scratch.write("second.json.partial", "{}\n");
  staged.add(scratch.path() / "second.json");
  CHECK_THROWS_AS(staged.add(scratch.path() / "first.csv"), std::logic_error);  // a programming error, not bad input
  staged.stage("never_written.nc");
  SECTION("one staged file missing: an error naming it, and nothing renamed") {
    CHECK_THROWS_WITH(staged.publish(), ContainsSubstring("never_written.nc.partial") && ContainsSubstring("never written"));
    CHECK(file_names(scratch.path()) == std::set<std::string>{"first.csv.partial", "second.json.partial"});
  }
  SECTION("all written: every one under its final name") {
    scratch.write("never_written.nc.partial", "netcdf");
    staged.publish();
    CHECK(file_names(scratch.path()) == std::set<std::string>{"first.csv", "never_written.nc", "second.json"});
    CHECK(text_of(scratch.path() / "first.csv") == "1\n");
  }
}

TEST_CASE("a run whose last output fails leaves all its outputs partial: the very files a complete run publishes",
          "[fast][staged_outputs]") {
  if (!std::filesystem::exists("/dev/full")) SKIP("no /dev/full");
  ScratchDirectory failing("staged-failing"), complete("staged-complete");
  const std::string failing_scene = lake_scene(failing), complete_scene = lake_scene(complete);
  const auto failing_run = failing.path() / "run", complete_run = complete.path() / "run";
  std::filesystem::create_directories(failing_run);
  std::filesystem::create_symlink("/dev/full", failing_run / "summary.json.partial");  // written last: the disk is full by then
  CHECK_THROWS_WITH(pipeline::run_scene(pipeline::load_scene_config(failing_scene), pipeline::RunOptions{failing_scene, failing_run.string(), 1, {}}),
                    ContainsSubstring("summary.json.partial") && ContainsSubstring("disk full"));
  pipeline::run_scene(pipeline::load_scene_config(complete_scene), pipeline::RunOptions{complete_scene, complete_run.string(), 1, {}});

  std::set<std::string> published;  // the complete run's outputs, as the failing run names them
  for (const std::string& name : file_names(complete_run)) {
    CHECK_THAT(name, !ContainsSubstring(".partial"));
    published.insert(name == "resolved_config.toml" ? name : name + ".partial");
  }
  for (const char* name : {"snapshots.h5", "snapshots.xdmf", "water_entry.nc", "water_entry.dtopo", "final_balls.csv", "energy.csv",
                           "summary.json", "run.log"})
    CHECK(published.count(std::string(name) + ".partial") == 1);
  CHECK(std::any_of(published.begin(), published.end(), [](const std::string& name) { return name.ends_with(".ply.partial"); }));
  CHECK(file_names(failing_run) == published);
}
