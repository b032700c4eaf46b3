// Running the accuracy–cost study (see accuracy_study.hpp): every setting of
// every knob, one run each (shared where two settings resolve to the same
// scene), in this process and in the order of the plan, then the comparison
// with each knob's reference and the outputs.
#include "pipeline/accuracy_study.hpp"

#include "dem/contact_setup.hpp"
#include "pipeline/build_identity.hpp"
#include "pipeline/config.hpp"
#include "pipeline/config_schema.hpp"
#include "pipeline/errors.hpp"
#include "pipeline/run.hpp"
#include "pipeline/terrain_scene.hpp"

#include <fmt/chrono.h>
#include <fmt/format.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

namespace talus::pipeline {
namespace {

using Clock = std::chrono::steady_clock;

std::string first_line_of(const std::filesystem::path& file, const std::string& prefix = "") {
  std::ifstream stream(file);
  for (std::string line; std::getline(stream, line);)
    if (line.rfind(prefix, 0) == 0) return prefix.empty() ? line : line.substr(line.find(':') + 2);
  return "unknown";
}

StudyContext study_context(int threads) {
  StudyContext context;
  const std::time_t now = std::time(nullptr);
  context.date_utc = fmt::format("{:%Y-%m-%d %H:%M} UTC", fmt::gmtime(now));
  context.machine = fmt::format("{}, {} hardware threads", first_line_of("/proc/cpuinfo", "model name"), std::thread::hardware_concurrency());
  context.talus_version = TALUS_VERSION;
  context.engine_fingerprint = engine_fingerprint();
  context.load_average_start = first_line_of("/proc/loadavg");
  context.threads = threads;
  return context;
}

// "0.05" -> "0.05", "x0.25" -> "x0.25", "on, 0.1 m/s" -> "on_0.1_m_s": for directory names.
std::string file_name_of(const std::string& text) {
  std::string out;
  for (const char c : text) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-') ? c : '_';
  return out;
}

std::string text_of(const std::filesystem::path& file) {
  std::ifstream stream(file);
  std::stringstream text;
  text << stream.rdbuf();
  return text.str();
}

// CPU time of this process (every thread), s.
double process_cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

RunOutcome failed_outcome() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  RunOutcome o;
  o.wall_seconds = o.steps = o.ball_count = o.total_mass_kg = o.time_step_s = nan;
  o.first_entry_time_s = o.runout_duration_s = o.travel_angle_deg = o.entered_mass_kg = nan;
  o.stop_reason = "failed";
  return o;
}

// The plan's reference, or where its run failed the nearest setting (in the plan's order) whose run did not.
std::size_t usable_reference(KnobResult& result, std::size_t planned) {
  if (result.settings[planned].error.empty()) return planned;
  for (std::size_t distance = 1; distance < result.settings.size(); ++distance)
    for (const std::size_t index : {planned - distance, planned + distance})
      if (index < result.settings.size() && result.settings[index].error.empty()) {
        result.reference_note = fmt::format("the reference {} failed ({}); compared with {} instead", result.settings[planned].setting.label,
                                            result.settings[planned].error, result.settings[index].setting.label);
        return index;
      }
  result.reference_note = "every run failed";
  return planned;
}

class StudyRunner {
 public:
  StudyRunner(const AccuracyStudyOptions& options, const StudyPlan& plan) : options_(options), plan_(plan) {}

  // The scene's own stages, made into the study's cache (runs/.talus-cache) before any knob runs.
  void prepare_scene_stages(StudyContext& context) const {
    std::vector<std::string> overrides = plan_.overrides;
    overrides.push_back("output.directory=" + schema::toml_string((options_.output_directory / "runs" / "scene").string()));
    const SceneConfig config = load_scene_config(plan_.scene, overrides, plan_.scenario);
    if (!config.terrain) {
      context.stage_seconds = context.stage_cpu_seconds = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    const auto start = Clock::now();
    const double cpu_start = process_cpu_seconds();
    TerrainScene scene;
    try {
      scene = build_terrain_scene(config, options_.threads);
    } catch (const std::exception& failure) {  // every run of the scene will fail alike, each recorded with the message
      std::printf("accuracy study: the scene's own stages failed (%s); each run makes its own\n", failure.what());
      context.stage_seconds = context.stage_cpu_seconds = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    context.stage_cpu_seconds = process_cpu_seconds() - cpu_start;
    context.stage_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    std::printf("accuracy study: the scene's own stages in %.2f s wall, %.2f s CPU, cached for the knobs\n", context.stage_seconds,
                context.stage_cpu_seconds);
    for (const auto& line : scene.report_lines) std::printf("  %s\n", line.c_str());
    std::fflush(stdout);
  }

  KnobResult run_knob(const StudyKnob& knob) {
    KnobResult result{knob, {}, knob.reference, {}};
    if (!knob.unavailable.empty()) {
      std::printf("knob %s: skipped (%s)\n", knob.name.c_str(), knob.unavailable.c_str());
      return result;
    }
    for (std::size_t index = 0; index < knob.settings.size(); ++index) {
      result.settings.push_back(run_setting(knob, knob.settings[index]));
      const SettingResult& done = result.settings.back();
      std::printf("knob %s: %s (%zu/%zu): run-out %.2f s wall, whole run %.2f s wall, %.2f s CPU, %.0f steps%s\n", knob.name.c_str(),
                  done.setting.label.c_str(), index + 1, knob.settings.size(), done.outcome.wall_seconds, done.total_seconds, done.cpu_seconds,
                  done.outcome.steps,
                  done.shared ? " (shared with an earlier setting)" : done.reused ? " (reused from an earlier study)" : "");
      std::fflush(stdout);
    }
    result.reference = usable_reference(result, knob.reference);
    const RunOutcome& reference = result.settings[result.reference].outcome;
    for (auto& setting : result.settings) setting.differences = compare_runs(setting.outcome, reference);
    return result;
  }

 private:
  SettingResult run_setting(const StudyKnob& knob, const StudySetting& setting) {
    std::vector<std::string> overrides = plan_.overrides;
    overrides.insert(overrides.end(), setting.overrides.begin(), setting.overrides.end());
    const SceneConfig config = load_scene_config(plan_.scene, overrides, plan_.scenario);
    SettingResult result;
    result.setting = setting;
    result.analytic = bench::run_analytic_cases(analytic_settings_of(config));
    // A knob that re-packs the release (seed, ball count, settling steps) costs mostly its
    // packing: each of its settings runs with a stage cache of its own, so that each pays for
    // its packing, the scene's own setting included, and none is shared with other knobs.
    const bool repacks = repacks_release(knob);
    if (const auto earlier = done_.find(config.resolved_toml); !repacks && earlier != done_.end()) {
      result.run_directory = earlier->second.run_directory;
      result.total_seconds = earlier->second.total_seconds;
      result.cpu_seconds = earlier->second.cpu_seconds;
      result.outcome = earlier->second.outcome;
      result.error = earlier->second.error;
      result.shared = true;
      return result;
    }
    result.run_directory = "runs/" + knob.name + "-" + file_name_of(setting.label);
    const auto directory = options_.output_directory / result.run_directory;
    // The run's own directory as its output.directory, so that the stage cache lies beside the
    // study's runs (runs/.talus-cache), not beside the scene's default output directory, where
    // runs of earlier studies and of the scene itself would hand this study their packings and
    // meshes and hide what they cost. Sharing (above) compares the scenes without it.
    overrides.push_back("output.directory=" + schema::toml_string(directory.string()));
    SceneConfig run_config = load_scene_config(plan_.scene, overrides, plan_.scenario);
    if (repacks) run_config.output.stage_cache = directory / ".talus-cache";
    const auto error_file = directory / "study_error.txt";  // a failed run's message, for a later --reuse-runs
    const bool reusable = options_.reuse_runs &&
                          (std::filesystem::exists(directory / "summary.json") || std::filesystem::exists(error_file)) &&
                          text_of(directory / "resolved_config.toml") == run_config.resolved_toml;
    const auto timing_file = directory / "study_timing.txt";  // the whole run's wall and CPU time, for a later --reuse-runs
    if (reusable) {
      result.reused = true;
      std::ifstream timing(timing_file);
      if (!(timing >> result.total_seconds >> result.cpu_seconds)) result.total_seconds = result.cpu_seconds = std::numeric_limits<double>::quiet_NaN();
      if (std::filesystem::exists(error_file)) result.error = text_of(error_file);
    } else {
      std::filesystem::remove_all(directory);
      const auto start = Clock::now();
      const double cpu_start = process_cpu_seconds();
      try {
        run_scene(run_config, RunOptions{plan_.scene.string(), directory.string(), options_.threads, overrides});
      } catch (const RunInterrupted&) {
        throw;
      } catch (const std::exception& failure) {  // recorded, and the study goes on
        result.error = failure.what();
        std::ofstream(error_file) << result.error;
      }
      result.cpu_seconds = process_cpu_seconds() - cpu_start;
      result.total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
      std::ofstream(timing_file) << fmt::format("{:.6g} {:.6g}\n", result.total_seconds, result.cpu_seconds);
    }
    if (result.error.empty()) result.outcome = read_run_outcome(directory);
    else {
      result.outcome = failed_outcome();
      std::printf("knob %s: %s failed: %s\n", knob.name.c_str(), setting.label.c_str(), result.error.c_str());
    }
    if (!repacks) done_.emplace(config.resolved_toml, result);
    return result;
  }

  // Whether a setting of the knob sets a key of [release] (the packing's inputs).
  static bool repacks_release(const StudyKnob& knob) {
    for (const auto& setting : knob.settings)
      for (const auto& override_text : setting.overrides)
        if (override_text.rfind("release.", 0) == 0) return true;
    return false;
  }

  const AccuracyStudyOptions& options_;
  const StudyPlan& plan_;
  std::map<std::string, SettingResult> done_;  // by resolved scene
};

}  // namespace

bench::AnalyticSettings analytic_settings_of(const SceneConfig& config) {
  bench::AnalyticSettings s;
  s.safety_factor = config.time.safety_factor;
  s.skin = config.neighbour.skin;
  if (config.release) s.radius = 0.5 * (config.release->r_min + config.release->r_max);
  else if (!config.balls.empty()) s.radius = config.balls.front().radius;
  if (!config.materials.empty()) s.density = config.materials.front().density;
  const auto& wall = config.contact.ball_wall;
  const auto& ball = config.contact.ball_ball;
  s.wall_normal_stiffness = wall.normal_stiffness.value_or(s.wall_normal_stiffness);
  s.wall_shear_stiffness = wall.shear_stiffness.value_or(s.wall_normal_stiffness);
  s.ball_normal_stiffness = ball.normal_stiffness.value_or(s.ball_normal_stiffness);
  s.ball_shear_stiffness = ball.shear_stiffness.value_or(s.ball_normal_stiffness);
  const auto restitution = [](const std::optional<ViscousDampingParameters>& damping, double fallback) {
    if (!damping) return fallback;
    return damping->restitution ? *damping->restitution : dem::restitution_from_damping_ratio(damping->normal_ratio.value_or(0.0));
  };
  const auto& damping = config.effects.viscous_damping;
  s.wall_restitution = restitution(damping ? damping->ball_wall : std::nullopt, 0.5);
  s.ball_restitution = restitution(damping ? damping->ball_ball : std::nullopt, 0.5);
  const auto& rolling = config.effects.rolling_resistance;
  s.sag = rolling && rolling->law == RollingResistanceLaw::Sag ? rolling->sag.value_or(0.0) : 0.0;
  return s;
}

int run_accuracy_study(const AccuracyStudyOptions& options) {
  if (options.threads < 1) throw InputError("bench accuracy: --threads must be at least 1");
  const StudyPlan plan = read_study_plan(options.plan_file, options.knobs);
  std::filesystem::create_directories(options.output_directory);
  StudyContext context = study_context(options.threads);
  std::printf("accuracy study: plan %s, scene %s%s, %zu knob(s), output %s\n", plan.file.string().c_str(), plan.scene.string().c_str(),
              plan.scenario ? (" (scenario " + *plan.scenario + ")").c_str() : "", plan.knobs.size(), options.output_directory.string().c_str());
  std::fflush(stdout);
  const auto start = Clock::now();
  StudyRunner runner(options, plan);
  runner.prepare_scene_stages(context);
  std::vector<KnobResult> results;
  for (const auto& knob : plan.knobs) results.push_back(runner.run_knob(knob));
  context.total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  context.load_average_end = first_line_of("/proc/loadavg");
  write_study_outputs(options.output_directory, plan, results, context);
  std::printf("accuracy study: %.0f s in all; wrote %s\n", context.total_seconds,
              (options.output_directory / "accuracy_study.md").string().c_str());
  return 0;
}

}  // namespace talus::pipeline
