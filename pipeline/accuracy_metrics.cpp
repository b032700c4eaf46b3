// Reading a demo run's figures and comparing two runs, for the accuracy study
// (see accuracy_metrics.hpp). summary.json is read with the report's reader,
// water_entry_series.csv with its CSV reader.
#include "pipeline/accuracy_metrics.hpp"

#include "pipeline/errors.hpp"
#include "pipeline/report.hpp"
#include "pipeline/report_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace talus::pipeline {
namespace {

constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

double figure(const RunSummary& summary, const char* key) {
  const auto found = summary.numbers.find(key);
  return found == summary.numbers.end() ? not_a_number : found->second;
}

// The series at time t: linear between samples, the first value before the first sample, the last after the last.
double value_at(const std::vector<double>& times, const std::vector<double>& values, double t) {
  if (t <= times.front()) return values.front();
  if (t >= times.back()) return values.back();
  const auto upper = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin());
  const double t0 = times[upper - 1], t1 = times[upper];
  return t1 > t0 ? values[upper - 1] + (values[upper] - values[upper - 1]) * (t - t0) / (t1 - t0) : values[upper];
}

double absolute_difference(double a, double b) { return std::abs(a - b); }  // NaN when either is NaN

}  // namespace

RunOutcome read_run_outcome(const std::filesystem::path& run_directory) {
  const RunSummary summary = read_run_summary(run_directory);
  RunOutcome outcome;
  outcome.wall_seconds = figure(summary, "wall_time_s");
  outcome.steps = figure(summary, "steps");
  outcome.ball_count = figure(summary, "ball_count");
  outcome.total_mass_kg = figure(summary, "total_mass_kg");
  outcome.time_step_s = figure(summary, "time_step_s");
  outcome.first_entry_time_s = figure(summary, "first_entry_time_s");
  outcome.runout_duration_s = figure(summary, "runout_duration_95_s");
  outcome.travel_angle_deg = figure(summary, "travel_angle_mass_centre_deg");
  outcome.entered_mass_kg = figure(summary, "entered_mass_kg");
  for (const auto& [key, value] : summary.values)
    if (key == "stop_reason") outcome.stop_reason = value;
    else if (key == "engine_fingerprint") outcome.engine_fingerprint = value;
  const auto series = run_directory / "water_entry_series.csv";
  if (std::filesystem::exists(series)) {
    const report::CsvTable table = report::read_csv_table(series, {"time_s", "cumulative_mass_kg"});
    outcome.entry_times_s = table.column("time_s");
    outcome.entered_mass_series_kg = table.column("cumulative_mass_kg");
  }
  return outcome;
}

double normalised_l1_difference(const std::vector<double>& times_a, const std::vector<double>& values_a, const std::vector<double>& times_b,
                                const std::vector<double>& values_b, double scale) {
  if (times_a.empty() || times_b.empty()) return not_a_number;
  std::vector<double> times(times_a);
  times.insert(times.end(), times_b.begin(), times_b.end());
  times.push_back(0.0);
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  double integral = 0.0;
  for (std::size_t k = 1; k < times.size(); ++k) {
    const double left = std::abs(value_at(times_a, values_a, times[k - 1]) - value_at(times_b, values_b, times[k - 1]));
    const double right = std::abs(value_at(times_a, values_a, times[k]) - value_at(times_b, values_b, times[k]));
    integral += 0.5 * (left + right) * (times[k] - times[k - 1]);
  }
  const double span = times.back() - times.front();
  return span > 0.0 ? integral / span / scale : 0.0;
}

RunDifferences compare_runs(const RunOutcome& run, const RunOutcome& reference) {
  RunDifferences d;
  const double mass = reference.total_mass_kg;
  d.entered_mass_l1 = normalised_l1_difference(run.entry_times_s, run.entered_mass_series_kg, reference.entry_times_s,
                                               reference.entered_mass_series_kg, mass);
  d.entered_mass_end = absolute_difference(run.entered_mass_kg, reference.entered_mass_kg) / mass;
  d.first_entry_time_s = absolute_difference(run.first_entry_time_s, reference.first_entry_time_s);
  d.runout_duration_s = absolute_difference(run.runout_duration_s, reference.runout_duration_s);
  d.travel_angle_deg = absolute_difference(run.travel_angle_deg, reference.travel_angle_deg);
  d.first_entry_time_relative = d.first_entry_time_s / std::abs(reference.first_entry_time_s);
  d.runout_duration_relative = d.runout_duration_s / std::abs(reference.runout_duration_s);
  d.travel_angle_relative = d.travel_angle_deg / std::abs(reference.travel_angle_deg);
  return d;
}

}  // namespace talus::pipeline
