// `talus report RUN_DIR... -o report.html`: one self-contained HTML page
// (no external resources, no scripts) comparing scenarios side by side: a
// table of each run's summary.json figures and plots drawn by gnuplot and
// embedded as base64 PNG: cumulative entered mass and entry rate against time,
// maps of the entry points over a hillshade of the DTM at the first entry and
// at the end, deposit thickness, the energy budget and the intact bonds over
// time. A plot whose inputs no run has is replaced by a note saying why. A
// directory of the accuracy study (`talus bench accuracy`, holding
// accuracy_study.json) adds its tables and figures, one section per knob
// (report_accuracy.cpp).
// Files: report_summary.cpp (the table), report_data.cpp and
// report_terrain.cpp (reading runs), report_grids.cpp (hillshade, deposit),
// report_*_figures.cpp (the plots), gnuplot.cpp (the child process).
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace talus::pipeline {

// One run's summary.json: key/value pairs for display, nested objects
// flattened to dotted keys ("energy.kinetic"), in file order; numbers also
// as doubles.
struct RunSummary {
  std::string label;  // the run directory as given
  std::vector<std::pair<std::string, std::string>> values;
  std::map<std::string, double, std::less<>> numbers;
};

// Reads RUN_DIR/summary.json; throws talus::InputError naming the path when
// it is missing or not a JSON object.
RunSummary read_run_summary(const std::filesystem::path& run_directory);

// The summary.json keys of the run-directory contract, in the table's order.
const std::vector<std::string>& contract_summary_keys();

// The table: the contract's keys first (a run without one shows "—"), then
// every other key of any run; rows whose values differ between runs are
// marked class="differs".
std::string summary_table_html(const std::vector<RunSummary>& runs);

// Text for HTML element content and attribute values.
std::string escape_html(std::string_view text);

// Reads every run (InputError naming the path for a missing directory or
// summary.json) and accuracy study, draws the figures and writes the page atomically to
// output_file (creating its folder). Throws PlotError when gnuplot fails.
void write_report(const std::vector<std::filesystem::path>& run_directories, const std::filesystem::path& output_file);

}  // namespace talus::pipeline
