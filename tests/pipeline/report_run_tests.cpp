// The report beyond the page's markup: opened in headless Chromium (Debian's
// chromium) and screenshotted, the screenshot checked to be the window's size
// and not blank, every figure found in the DOM Chromium parsed and every plot
// decoded by it at its gnuplot size; and `talus report` on the real outputs of a small terrain
// run made by run_scene, each figure present exactly when its input file is.
#include "ingest/synthetic_inputs.hpp"
#include "pipeline/config.hpp"
#include "pipeline/report_data.hpp"
#include "pipeline/run.hpp"
#include "png_support.hpp"
#include "report_fixtures.hpp"
#include "support/slope_rasters.hpp"
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <tuple>

using namespace talus::pipeline;
using namespace talus::pipeline::testing;
using Catch::Matchers::ContainsSubstring;

namespace {

std::string section(const std::string& html, const std::string& id) {
  const auto start = html.find("<section id=\"" + id + "\"");
  if (start == std::string::npos) return "";
  return html.substr(start, html.find("</section>", start) - start);
}

// A 30 % slope falling east (z = 0.3 (240 m − x')) with a detachment 12 − column m deep under an 8 × 8-cell block.
void write_slope(const std::filesystem::path& folder) {
  constexpr double west = 500000.0, north = 6000120.0, cell = 5.0;
  const talus::test::RasterLayout layout{west, north, cell, 48, 24, "EPSG:32633"};
  const auto column_of = [&](double x) { return static_cast<int>(std::floor((x - west) / cell)); };
  const auto row_of = [&](double y) { return static_cast<int>(std::floor((north - y) / cell)); };
  talus::test::write_geotiff((folder / "terrain.tif").string(), layout, [&](double x, double) { return 0.3 * (240.0 - (x - west)); });
  talus::test::write_geotiff((folder / "detachment.tif").string(), layout, [&](double x, double y) {
    const int column = column_of(x), row = row_of(y);
    const bool inside = column >= 4 && column < 12 && row >= 8 && row < 16;
    return 0.3 * (240.0 - (x - west)) - (inside ? 12.0 - column : 0.0);
  });
}

std::string slope_scene(const std::filesystem::path& run_directory) {
  return R"([scene]
name = "report_slope"
[time]
duration = 1.0
[output]
directory = ")" + run_directory.string() + R"("
energy_interval = 0.05
)" + talus::test::slope_scene_sections(0.3, 0.5, "tif") + "[water]\nlevel = 10.0\n";
}

}  // namespace

TEST_CASE("the report in headless Chromium: every figure in the parsed page, every plot decoded, the screenshot not blank", "[slow][report]") {
  if (std::system("command -v chromium > /dev/null 2>&1") != 0) {
    SKIP("chromium is not installed (Debian package chromium; scripts/install-deps.sh installs it)");
  }
  ScratchDirectory scratch;
  const auto dtm = write_fake_dtm(scratch.path() / "dtm.tif");
  const auto first = write_fake_run(scratch.path() / "runs", "unbonded", false, dtm);
  const auto second = write_fake_run(scratch.path() / "runs", "bonded", true, dtm);
  const auto page = scratch.path() / "report.html";
  const auto made = run_talus(fmt::format("report '{}' '{}' -o '{}'", first.string(), second.string(), page.string()));
  INFO(made.output);
  REQUIRE(made.exit_code == 0);
  const auto screenshot = scratch.path() / "screenshot.png";
  const auto log = scratch.path() / "chromium.log";
  const auto chromium = [&](const std::string& action, const std::filesystem::path& file) {
    return std::system(fmt::format("cd '{0}' && HOME='{0}' timeout 180 chromium --headless --no-sandbox --disable-gpu "
                                   "--disable-background-networking --disable-dev-shm-usage --no-first-run "
                                   "--user-data-dir='{0}/profile' {1} --window-size=1400,4000 'file://{2}' 2>> '{3}'",
                                   scratch.path().string(), action, file.string(), log.string())
                           .c_str());
  };
  const int status = chromium("--screenshot='" + screenshot.string() + "'", page);
  INFO("chromium: " << text_of(log));
  REQUIRE(status == 0);

  // Every figure as the browser parsed the page, and every plot decoded by it: a copy of the page with a probe
  // script (the report itself has none) writes each image's decoded size into the DOM Chromium dumps after loading.
  std::string probe = text_of(page);
  probe.insert(probe.rfind("</body>"), "<script>window.addEventListener('load', () => { for (const image of document.images) "
                                       "image.setAttribute('data-decoded', image.naturalWidth + 'x' + image.naturalHeight); "
                                       "});</script>\n");
  const auto probe_file = scratch.write("probe.html", probe);
  const auto dom_file = scratch.path() / "dom.html";
  REQUIRE(chromium("--dump-dom > '" + dom_file.string() + "'", probe_file) == 0);
  const std::string dom = text_of(dom_file);
  for (const char* id : {"fig-summary", "fig-cumulative-mass", "fig-entry-rate", "fig-entry-map", "fig-deposit-thickness", "fig-energy",
                         "fig-bonds-intact"})
    CHECK_THAT(dom, ContainsSubstring(fmt::format("<section id=\"{}\"", id)));
  const std::vector<std::string> sizes = {"900x520", "900x520", "1300x620", "1300x620", "760x620", "760x620", "700x460", "700x460", "900x520"};
  std::size_t at = 0;
  for (const auto& size : sizes) {
    at = dom.find("data-decoded=\"", at);
    REQUIRE(at != std::string::npos);
    at += 14;
    CHECK(dom.substr(at, size.size() + 1) == size + "\"");
  }

  const auto image = decode_png(text_of(screenshot));
  REQUIRE(image);
  CHECK(image->width == 1400);
  CHECK(image->height == 4000);
  // A blank page is all white: the table, plots and hillshade darken well over 5 % of the pixels.
  const auto statistics = pixel_statistics(*image);
  CHECK(statistics.non_white_fraction > 0.05);
  CHECK(statistics.luminance_standard_deviation > 20.0);
}

TEST_CASE("talus report on a real terrain run: every figure present exactly when its input file is", "[fast][report]") {
  ScratchDirectory scratch;
  write_slope(scratch.path());
  const auto run_directory = scratch.path() / "run";
  const auto scene_file = scratch.write("scene.toml", slope_scene(run_directory));
  run_scene(load_scene_config(scene_file), RunOptions{scene_file.string(), run_directory.string(), 1, {}});

  const auto data = report::read_run(run_directory);
  REQUIRE(data.terrain);  // the resolved config's DTM, read again through the ingest stage
  CHECK(data.terrain->dtm.width == 48);
  CHECK(data.terrain->dtm.height == 24);

  const auto page = scratch.path() / "report.html";
  const auto result = run_talus(fmt::format("report '{}' -o '{}'", run_directory.string(), page.string()));
  INFO(result.output);
  REQUIRE(result.exit_code == 0);
  const std::string html = text_of(page);
  CHECK_THAT(section(html, "fig-summary"), ContainsSubstring("<tr><th>ball_count</th><td>12</td></tr>"));
  CHECK(section(html, "fig-energy").find("<img ") != std::string::npos);  // energy.csv exists today
  // Files other stages add: a plot when the file is there, otherwise the reason.
  const auto present = [&](const char* file) { return std::filesystem::exists(run_directory / file); };
  const std::vector<std::tuple<const char*, const char*, std::string>> optional = {
      {"fig-cumulative-mass", "water_entry_series.csv", "the run directory has no water_entry_series.csv"},
      {"fig-entry-rate", "water_entry_series.csv", "the run directory has no water_entry_series.csv"},
      {"fig-entry-map", "water_entry_events.csv", "the run directory has no water_entry_events.csv"},
      {"fig-deposit-thickness", "final_balls.csv", "no final_balls.csv in the run directory"},
      {"fig-bonds-intact", "bonds_intact.csv", "No bonds in the scene"}};
  for (const auto& [id, file, reason] : optional) {
    INFO(id);
    const std::string figure = section(html, id);
    REQUIRE_FALSE(figure.empty());
    if (!present(file)) {
      CHECK_THAT(figure, ContainsSubstring(reason, Catch::CaseSensitive::No));
      continue;
    }
    const std::string text = text_of(run_directory / file);
    if (std::count(text.begin(), text.end(), '\n') > 1) CHECK(figure.find("<img ") != std::string::npos);
  }
}
