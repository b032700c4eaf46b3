// The shipped demo (configs/demo.toml, the README's first command): it
// validates with both scenarios, and a shortened run of the bonded scenario goes
// through ingest, meshing, packing of its 2,500 balls and the first seconds
// of the run-out (the packing's settling shortened to 5000 steps). [slow]:
// about half a minute.
#include "run_directory_checks.hpp"
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <nlohmann/json.hpp>

#include <fstream>

using namespace talus::pipeline::testing;
using Catch::Matchers::ContainsSubstring;

TEST_CASE("configs/demo.toml validates and a shortened run of it completes", "[slow][demo]") {
  const std::string demo = std::string(TALUS_SOURCE_DIR) + "/configs/demo.toml";
  const auto validated = run_talus("validate '" + demo + "'");
  INFO(validated.output);
  REQUIRE(validated.exit_code == 0);
  CHECK_THAT(validated.output, ContainsSubstring("OK: scenario unbonded") && ContainsSubstring("OK: scenario bonded"));
  CHECK_THAT(validated.output, ContainsSubstring("water at 0 m"));

  ScratchDirectory scratch;
  const auto run_directory = scratch.path() / "demo";
  const auto result = run_talus("run '" + demo + "' --scenario bonded -o '" + run_directory.string() +
                                "' --threads 1 --set time.duration=3.0 --set release.settling_steps=5000");
  INFO(result.output);
  REQUIRE(result.exit_code == 0);
  const auto summary = json_of(run_directory / "summary.json");
  CHECK(summary["ball_count"] == 2500);
  CHECK(summary["scenario"] == "bonded");
  // Bonds at the contacts of the packed mass: with the shortened settling about 0.6 per ball (4766, 1.9 per ball, fully settled).
  CHECK(summary["intact_bonds_start"].get<int>() > 1000);
  CHECK(summary["max_ball_speed_m_s"].get<double>() > 1.0);  // the released mass is moving after 3 s
  CHECK(xdmf_problems(run_directory / "snapshots.xdmf").empty());
}
