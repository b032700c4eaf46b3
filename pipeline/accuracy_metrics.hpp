// What the accuracy study measures of one demo run and how two runs differ
// (issue 8): from summary.json the wall time and the run-out figures, from
// water_entry_series.csv the entered-mass curve; against the knob's
// reference run (the finest setting) the L1 difference of the entered-mass
// curves normalised by the total mass, and the absolute changes of the first
// entry time, the run-out duration (95 % of the mass at rest, in the water or
// removed) and the travel angle of the mass centre, each also relative to
// the reference's value for the error-versus-time plots.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace talus::pipeline {

// NaN marks a figure the run does not have (no water entry, never settled).
struct RunOutcome {
  double wall_seconds = 0.0;  // s, summary.json wall_time_s: the stepping of the run-out (set-up and cached stages excluded)
  double steps = 0.0;
  double ball_count = 0.0;
  double total_mass_kg = 0.0;
  double time_step_s = 0.0;
  double first_entry_time_s = 0.0;
  double runout_duration_s = 0.0;   // runout_duration_95_s
  double travel_angle_deg = 0.0;    // travel_angle_mass_centre_deg
  double entered_mass_kg = 0.0;
  std::string stop_reason;
  std::string engine_fingerprint;  // of the build that ran it (summary.json); empty: not recorded (before it was)
  std::vector<double> entry_times_s, entered_mass_series_kg;  // water_entry_series.csv (empty without water)
};

// Reads RUN_DIR/summary.json and, when present, RUN_DIR/water_entry_series.csv
// (InputError naming the file when one is missing or malformed).
RunOutcome read_run_outcome(const std::filesystem::path& run_directory);

struct RunDifferences {
  double entered_mass_l1 = 0.0;          // (1/T) ∫ |M(t) - M_ref(t)| dt / M_total, T the longer series' end
  double entered_mass_end = 0.0;         // |M_end - M_ref,end| / M_total
  double first_entry_time_s = 0.0;       // |Δ|, s
  double runout_duration_s = 0.0;        // |Δ|, s
  double travel_angle_deg = 0.0;         // |Δ|, degrees
  double first_entry_time_relative = 0.0;   // |Δ| / reference value
  double runout_duration_relative = 0.0;
  double travel_angle_relative = 0.0;
};

RunDifferences compare_runs(const RunOutcome& run, const RunOutcome& reference);

// (1/T) ∫_0^T |a(t) - b(t)| dt / scale for two cumulative series sampled at
// increasing times (linear between samples, held at the last value after
// the end; T the later end), integrated by the trapezoidal rule on the merged
// sample times. NaN when either series is empty.
double normalised_l1_difference(const std::vector<double>& times_a, const std::vector<double>& values_a, const std::vector<double>& times_b,
                                const std::vector<double>& values_b, double scale);

}  // namespace talus::pipeline
