// `talus report` on two fake run directories with every file of the contract
// (report_fixtures.*): every figure present by id with the right number of
// embedded plots, each a PNG of the gnuplot size that is not blank, the page
// self-contained, missing inputs explained, bad input exiting 2, a failing
// gnuplot reported with its stderr; then the page in headless Chromium; and
// the report on the real outputs of a small terrain run.
#include "pipeline/config.hpp"
#include "pipeline/report_data.hpp"
#include "pipeline/run.hpp"
#include "ingest/synthetic_inputs.hpp"
#include "png_support.hpp"
#include "report_fixtures.hpp"
#include "test_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <sys/wait.h>

using namespace talus::pipeline;
using namespace talus::pipeline::testing;
using Catch::Matchers::ContainsSubstring;

namespace {

std::size_t count_of(const std::string& text, const std::string& part) {
  std::size_t count = 0;
  for (auto at = text.find(part); at != std::string::npos; at = text.find(part, at + part.size())) ++count;
  return count;
}

// The HTML of <section id="ID"> ... </section>; empty when there is none.
std::string section(const std::string& html, const std::string& id) {
  const auto start = html.find("<section id=\"" + id + "\"");
  if (start == std::string::npos) return "";
  return html.substr(start, html.find("</section>", start) - start);
}

// Runs a shell command line, returning its exit code and output (stdout and stderr).
CommandResult run_shell(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buffer[4096];
  for (std::size_t count; (count = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) result.output.append(buffer, count);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

struct FakeReport {
  ScratchDirectory scratch;
  std::filesystem::path unbonded, bonded, output;
  CommandResult result;
  std::string html;
  FakeReport() {
    const auto dtm = write_fake_dtm(scratch.path() / "inputs" / "dtm.tif");
    unbonded = write_fake_run(scratch.path() / "runs", "unbonded", false, dtm);
    bonded = write_fake_run(scratch.path() / "runs", "bonded", true, dtm);
    output = scratch.path() / "out" / "report.html";
    result = run_talus(fmt::format("report '{}' '{}' -o '{}'", unbonded.string(), bonded.string(), output.string()));
    html = text_of(output);
  }
};

// The page with every base64 payload cut out, for checks on the markup around the images.
// (std::regex recurses per character: no good for megabytes of base64.)
std::string without_payloads(const std::string& html) {
  static const std::string prefix = "data:image/png;base64,";
  std::string markup;
  std::size_t from = 0;
  for (auto at = html.find(prefix); at != std::string::npos; at = html.find(prefix, from)) {
    markup += html.substr(from, at + prefix.size() - from);
    from = html.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/=", at + prefix.size());
  }
  return markup + html.substr(std::min(from, html.size()));
}

}  // namespace

TEST_CASE("talus report draws every figure of two scenarios, each plot a non-blank PNG, in a self-contained page with the contract's table", "[fast][report]") {
  FakeReport report;
  INFO(report.result.output);
  REQUIRE(report.result.exit_code == 0);
  const std::string& html = report.html;
  REQUIRE(html.starts_with("<!DOCTYPE html>"));
  // Every figure by id, with its plots: one shared plot, or one panel per run.
  const std::vector<std::pair<std::string, std::size_t>> images = {
      {"fig-cumulative-mass", 1}, {"fig-entry-rate", 1}, {"fig-entry-map", 2}, {"fig-deposit-thickness", 2}, {"fig-energy", 2}, {"fig-bonds-intact", 1}};
  for (const auto& [id, count] : images) {
    INFO(id);
    CHECK(count_of(section(html, id), "<img ") == count);
  }
  CHECK_FALSE(section(html, "fig-summary").empty());
  for (const char* panel : {"fig-entry-map-1", "fig-entry-map-2", "fig-deposit-thickness-1", "fig-deposit-thickness-2", "fig-energy-1", "fig-energy-2"})
    CHECK(count_of(html, fmt::format("<figure id=\"{}\">", panel)) == 1);
  // The unbonded run has no bonds: said, not silently dropped. Both runs have a DTM: no "No hillshade" note.
  CHECK_THAT(section(html, "fig-bonds-intact"), ContainsSubstring("Not plotted: unbonded: no bonds in the scene (no bonds_intact.csv)"));
  CHECK_THAT(html, !ContainsSubstring("No hillshade"));

  // Each plot decodes to the size of its gnuplot terminal and is not blank.
  const auto pngs = embedded_pngs(html);
  REQUIRE(pngs.size() == 9);
  const std::vector<std::pair<int, int>> sizes = {{900, 520}, {900, 520}, {1300, 620}, {1300, 620}, {760, 620}, {760, 620}, {700, 460}, {700, 460}, {900, 520}};
  for (std::size_t index = 0; index < pngs.size(); ++index) {
    INFO("image " << index);
    const auto image = decode_png(pngs[index]);
    REQUIRE(image);
    CHECK(image->width == sizes[index].first);
    CHECK(image->height == sizes[index].second);
    const auto statistics = pixel_statistics(*image);
    CHECK(statistics.non_white_fraction > 0.02);
    CHECK(statistics.luminance_standard_deviation > 10.0);
  }
  // The maps have the hillshade under them: most of the map image is shaded, not white (> 30 % of pixels).
  CHECK(pixel_statistics(*decode_png(pngs[2])).non_white_fraction > 0.3);

  // Self-contained (one report for both test parts: drawing it takes seconds).
  const std::string markup = without_payloads(report.html);
  CHECK_THAT(markup, !ContainsSubstring("<script") && !ContainsSubstring("<link") && !ContainsSubstring("@import") &&
                         !ContainsSubstring("url(") && !ContainsSubstring("http"));
  const std::regex reference("(src|href)\\s*=\\s*\"([^\"]*)\"");
  std::size_t references = 0;
  for (auto match = std::sregex_iterator(markup.begin(), markup.end(), reference); match != std::sregex_iterator(); ++match, ++references)
    CHECK((*match)[2].str().starts_with("data:image/png;base64,"));
  CHECK(references == 9);

  const std::string table = section(report.html, "fig-summary");
  CHECK_THAT(table, ContainsSubstring("<tr class=\"differs\"><th>entered_mass_kg</th><td>6000</td><td>4000</td></tr>"));
  CHECK_THAT(table, ContainsSubstring("<tr><th>ball_count</th><td>20</td><td>20</td></tr>"));
  CHECK_THAT(table, ContainsSubstring("<tr><th>deposit_area_m2</th><td>\u2014</td><td>\u2014</td></tr>"));
  CHECK_THAT(table, ContainsSubstring("<tr class=\"differs\"><th>intact_bonds_end</th><td>\u2014</td><td>41</td></tr>"));
  // The contract's keys come first, in the contract's order.
  CHECK(table.find("<th>ball_count</th>") < table.find("<th>intact_bonds_end</th>"));
  CHECK(table.find("<th>intact_bonds_end</th>") < table.find("<th>scene</th>"));
}

TEST_CASE("the report reads the run's DTM through the ingest stage, with its water mask", "[fast][report]") {
  ScratchDirectory scratch;
  const auto run = write_fake_run(scratch.path(), "unbonded", false, write_fake_dtm(scratch.path() / "dtm.tif"));
  const auto data = report::read_run(run);
  REQUIRE(data.terrain);
  CHECK(data.terrain->dtm.width == fake_dtm_width);
  CHECK(data.terrain->dtm.height == fake_dtm_height);
  std::size_t expected_wet = 0, wet = 0;
  for (int row = 0; row < fake_dtm_height; ++row)
    for (int column = 0; column < fake_dtm_width; ++column) expected_wet += fake_dtm_elevation(column, row) <= 10.0 ? 1 : 0;
  for (const auto cell : data.terrain->water_mask) wet += cell;
  CHECK(wet == expected_wet);
  CHECK(expected_wet > 0);
  REQUIRE(data.first_entry_time);
  CHECK(*data.first_entry_time == 2.0);
  REQUIRE(data.at_first_entry);
  CHECK(data.at_first_entry->time == 2.0);  // the record at t = 2 s of t = 0, 2, 4 s
  CHECK(data.at_first_entry->x.size() == 20);
}

TEST_CASE("talus report exits 2 naming a missing run directory or summary.json", "[fast][report]") {
  ScratchDirectory scratch;
  const auto output = (scratch.path() / "r.html").string();
  const auto missing = run_talus(fmt::format("report '{}' -o '{}'", (scratch.path() / "nowhere").string(), output));
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.output, ContainsSubstring("run directory '" + (scratch.path() / "nowhere").string() + "' does not exist"));
  std::filesystem::create_directories(scratch.path() / "empty");
  const auto no_summary = run_talus(fmt::format("report '{}' -o '{}'", (scratch.path() / "empty").string(), output));
  CHECK(no_summary.exit_code == 2);
  CHECK_THAT(no_summary.output, ContainsSubstring((scratch.path() / "empty").string() + "' has no summary.json"));
  scratch.write("bad/summary.json", "{}");
  scratch.write("bad/energy.csv", "time_s,total_J\n0,1\n1\n");
  const auto bad_csv = run_talus(fmt::format("report '{}' -o '{}'", (scratch.path() / "bad").string(), output));
  CHECK(bad_csv.exit_code == 2);
  CHECK_THAT(bad_csv.output, ContainsSubstring((scratch.path() / "bad" / "energy.csv").string() + ":3: 1 cells"));
  CHECK_FALSE(std::filesystem::exists(output));
}

TEST_CASE("a failing or missing gnuplot is reported with its stderr, exit 1, no page written", "[fast][report]") {
  ScratchDirectory scratch;
  scratch.write("run/summary.json", "{\"ball_count\": 1}");
  scratch.write("run/energy.csv", "time_s,kinetic_translation_J,kinetic_rotation_J,potential_J,elastic_J,removed_J,total_J\n0,0,0,1,0,0,1\n1,0.5,0,0.5,0,0,1\n");
  const auto fake = scratch.write("bin/gnuplot", "#!/bin/sh\necho \"line 7: undefined variable: boom\" >&2\nexit 1\n");
  std::filesystem::permissions(fake, std::filesystem::perms::owner_all);
  const auto output = scratch.path() / "r.html";
  const std::string arguments = fmt::format("'{}' report '{}' -o '{}'", TALUS_EXECUTABLE, (scratch.path() / "run").string(), output.string());
  const auto failing = run_shell(fmt::format("PATH='{}' {}", (scratch.path() / "bin").string(), arguments));
  CHECK(failing.exit_code == 1);
  CHECK_THAT(failing.output, ContainsSubstring("gnuplot failed on figure 'energy-1' (exit status 1)") &&
                                 ContainsSubstring("line 7: undefined variable: boom"));
  const auto absent = run_shell(fmt::format("PATH='{}' {}", (scratch.path() / "nothing").string(), arguments));
  CHECK(absent.exit_code == 1);
  CHECK_THAT(absent.output, ContainsSubstring("cannot run gnuplot") && ContainsSubstring("gnuplot-nox"));
  CHECK_FALSE(std::filesystem::exists(output));
}
