// The report's figures (see report.hpp), each an HTML <section> with a
// fixed id so that tests and readers find it: a plot drawn by gnuplot and
// embedded as a base64 PNG, one panel per run, or a note saying why there is
// no plot. Time series of all runs share one plot (report_series_figures.cpp);
// maps and energy budgets get one panel per run (report_map_figures.cpp,
// report_series_figures.cpp).
#pragma once

#include "pipeline/gnuplot.hpp"
#include "pipeline/report_data.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace talus::pipeline::report {

struct Figure {
  std::string id;       // HTML id of the section, e.g. "fig-cumulative-mass"
  std::string title;    // plain text
  std::string caption;  // plain text: what is drawn, from which file, in which units
  std::string body;     // HTML: images, panels or a note
};

// Where figures are drawn: the temporary directory and a counter for unique file names.
class PlotWorkspace {
 public:
  explicit PlotWorkspace(const TemporaryDirectory& directory) : directory_(directory) {}
  const TemporaryDirectory& directory() const { return directory_; }
  // A file name stem not used before, e.g. "energy-3".
  std::string unique_name(const std::string& stem) { return stem + "-" + std::to_string(++counter_); }

 private:
  const TemporaryDirectory& directory_;
  int counter_ = 0;
};

// Cumulative entered mass against time, all runs in one plot (paper Figs. 9 and 11).
Figure cumulative_mass_figure(const std::vector<RunData>& runs, PlotWorkspace& workspace);
// Entry rate against time, all runs in one plot.
Figure entry_rate_figure(const std::vector<RunData>& runs, PlotWorkspace& workspace);
// Intact bonds against time, all runs in one plot.
Figure bonds_figure(const std::vector<RunData>& runs, PlotWorkspace& workspace);
// The energy budget of each run against time.
Figure energy_figure(const std::vector<RunData>& runs, PlotWorkspace& workspace);
// Entry points over the hillshade at the first entry and at the end, per run (paper Figs. 8 and 10).
Figure entry_map_figure(const std::vector<RunData>& runs, PlotWorkspace& workspace);
// Deposit thickness over the hillshade, per run.
Figure deposit_figure(const std::vector<RunData>& runs, PlotWorkspace& workspace);

// A directory written by `talus bench accuracy` (accuracy_study.json, no summary.json).
bool is_accuracy_study(const std::filesystem::path& directory);
// One section per knob of the study: its figure and table (report_accuracy.cpp).
std::vector<Figure> accuracy_study_figures(const std::filesystem::path& directory);

// Shared HTML pieces of the figures.
std::string image_html(const std::string& png_bytes, const std::string& alt_text);
std::string note_html(const std::string& text);
// One panel of a per-run figure: `content` with the run's name under it.
std::string panel_html(const std::string& id, const RunData& run, const std::string& content);
std::string panels_html(const std::string& panels);
// Why no run has the input: one sentence when all runs give the same reason, else one per run.
std::string absent_everywhere_note(const std::vector<RunData>& runs, const std::vector<std::string>& reasons);

}  // namespace talus::pipeline::report
