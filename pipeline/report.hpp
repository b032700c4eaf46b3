// `talus report`: one self-contained HTML page comparing runs side by side.
// For now a table of each run's summary.json key/values; plots come later.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace talus::pipeline {

// Key/value pairs of one run's summary.json, nested objects flattened to
// dotted keys ("energy.kinetic"), in file order.
struct RunSummary {
  std::string label;  // the run directory as given
  std::vector<std::pair<std::string, std::string>> values;
};

// Reads RUN_DIR/summary.json; throws talus::InputError when it is missing or not JSON.
RunSummary read_run_summary(const std::filesystem::path& run_directory);

// The page: no external resources, values that differ between runs marked.
std::string report_html(const std::vector<RunSummary>& runs);

// Reads every run and writes the page to output_file (creating its folder).
void write_report(const std::vector<std::filesystem::path>& run_directories, const std::filesystem::path& output_file);

}  // namespace talus::pipeline
