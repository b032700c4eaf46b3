// `talus bench accuracy`: the accuracy–cost study of issue 8. Reads a plan
// (accuracy_plan.hpp), then for every knob and setting, one at a time, runs
// the scene (in this process, with the setting's overrides) and the analytic
// cases (bench/accuracy_cases.hpp) with the setting's time step, skin and
// contact parameters; compares each run with the knob's reference run
// (accuracy_metrics.hpp) and writes, in the output directory:
//   accuracy_study.json   everything: machine, date, plan, every setting's figures
//   accuracy_study.md     one markdown table per knob, with its figure
//   accuracy_KNOB.csv     the same table in full
//   accuracy_KNOB.png     error against wall time (Pareto front) per knob
//   runs/KNOB-SETTING/    the run directories (.talus-cache/ beside them, made first for the
//                         scene's own stages; a knob that re-packs the release gives each of its
//                         runs a cache of its own, so each pays for its packing)
// Settings that resolve to the same scene (the scene's default appears in
// every knob) are run once and shared. `talus report STUDY_DIR` shows the
// tables and figures (report_accuracy.cpp).
#pragma once

#include "bench/accuracy_cases.hpp"
#include "pipeline/accuracy_metrics.hpp"
#include "pipeline/accuracy_plan.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace talus::pipeline {

struct AccuracyStudyOptions {
  std::filesystem::path plan_file = "bench/accuracy_study.toml";
  std::filesystem::path output_directory = "runs/accuracy";
  std::vector<std::string> knobs;  // empty: every knob of the plan
  int threads = 1;                 // per run
  bool reuse_runs = false;         // keep a run directory whose summary.json exists and whose scene is unchanged
};

struct SettingResult {
  StudySetting setting;
  std::string run_directory;   // relative to the output directory
  bool shared = false;         // the same scene as an earlier setting: its run is reused
  bool reused = false;         // taken from an earlier study (reuse_runs)
  double total_seconds = 0.0;  // s, wall time of the whole run including set-up (ingest, mesh, packing when not cached)
  double cpu_seconds = 0.0;    // s, CPU time of the whole run (this process): the cost on a shared, loaded machine
  RunOutcome outcome;
  RunDifferences differences;  // against the knob's reference
  std::vector<bench::AnalyticResult> analytic;
  std::string error;  // non-empty: the run failed (the engine's message); its figures are NaN
};

struct KnobResult {
  StudyKnob knob;
  std::vector<SettingResult> settings;  // empty when the knob is unavailable
  std::size_t reference = 0;            // the reference used: the plan's, or where its run failed the nearest setting that ran
  std::string reference_note;           // why the reference differs from the plan's
};

// What the study ran on, recorded with its figures.
struct StudyContext {
  std::string date_utc, machine, talus_version;
  std::string engine_fingerprint;  // of the build that ran the study (64 hex digits)
  std::string load_average_start, load_average_end;  // /proc/loadavg
  int threads = 1;
  double total_seconds = 0.0;
  // The scene's own stages (ingest, mesh, packing), made once before the knobs and cached for them,
  // so that no knob's first run pays for them (NaN: a scene without terrain, nothing to make).
  double stage_seconds = 0.0, stage_cpu_seconds = 0.0;  // s, wall and CPU
};

// The analytic cases' settings from a resolved scene.
bench::AnalyticSettings analytic_settings_of(const struct SceneConfig& config);

// Runs the study and writes its outputs; returns 0. Throws InputError for a
// bad plan (before anything runs) and PlotError when gnuplot fails.
int run_accuracy_study(const AccuracyStudyOptions& options);

// The outputs (accuracy_outputs.cpp), atomically.
void write_study_outputs(const std::filesystem::path& directory, const StudyPlan& plan, const std::vector<KnobResult>& knobs,
                         const StudyContext& context);

}  // namespace talus::pipeline
