// The `talus` command line: parses arguments with CLI11 (only here; it is slow
// to compile), dispatches to the stages, and turns failures into short
// messages and exit codes: 0 success, 2 bad input (config, data, arguments,
// including CLI11 parse errors), 1 anything else.
#include "pipeline/cli.hpp"

#include "bench/benchmarks.hpp"
#include "pipeline/accuracy_study.hpp"
#include "pipeline/config.hpp"
#include "pipeline/config_schema.hpp"
#include "pipeline/errors.hpp"
#include "pipeline/release_cache.hpp"
#include "pipeline/gnuplot.hpp"
#include "pipeline/report.hpp"
#include "pipeline/run.hpp"
#include "pipeline/scenario_runner.hpp"
#include "pipeline/terrain_inputs.hpp"

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>

namespace talus::pipeline {
namespace {

struct Arguments {
  std::string config;
  std::vector<std::string> overrides;
  std::string run_directory;
  int threads = 0;
  int jobs = 0;
  std::string scenario;  // empty: every [[scenario]] (or the base scene when there are none)
  std::string resume;    // talus run --resume RUN_DIR
  bool print_schema = false;
  std::vector<std::string> report_runs;
  std::string report_output;
  std::string benchmark;
  bench::BenchmarkOptions benchmark_options;
  AccuracyStudyOptions accuracy;  // talus bench accuracy
};

void setup_logging() {
  auto logger = spdlog::get("talus");
  if (!logger) logger = spdlog::stderr_color_mt("talus");
  logger->set_pattern("talus: %^%l%$: %v");
  spdlog::set_default_logger(logger);
}

void print_warnings(const SceneConfig& config) {
  for (const auto& warning : config.warnings) std::cerr << warning << '\n';
}

std::optional<std::string> selected_scenario(const Arguments& arguments) {
  return arguments.scenario.empty() ? std::nullopt : std::optional<std::string>(arguments.scenario);
}

int command_run(const Arguments& arguments) {
  if (!arguments.resume.empty()) {
    if (!arguments.config.empty() || !arguments.overrides.empty() || !arguments.scenario.empty() || arguments.threads != 0)
      throw InputError("talus run --resume RUN_DIR takes the scene, overrides, scenario and threads from the checkpoint: give no others");
    resume_run(arguments.resume);
    return 0;
  }
  if (arguments.config.empty()) throw InputError("talus run: give a scene file (CONFIG), or --resume RUN_DIR");
  auto overrides = arguments.overrides;
  if (!arguments.run_directory.empty()) {
    overrides.push_back("output.directory=" + schema::toml_string(arguments.run_directory));
  }
  const SceneConfig config = load_scene_config(arguments.config, overrides, selected_scenario(arguments));
  print_warnings(config);
  const auto run_directory = config.output.directory;
  std::error_code error;
  std::filesystem::create_directories(run_directory, error);
  if (error) throw InputError(fmt::format("cannot create run directory '{}': {}", run_directory.string(), error.message()));
  if (!config.scenario && !config.scenario_names.empty())  // every scenario, each in its own process
    return run_scenarios({arguments.config, arguments.overrides, run_directory, arguments.threads, arguments.jobs, {}});
  // run_scene writes resolved_config.toml (config.resolved_toml) first thing.
  run_scene(config, RunOptions{arguments.config, run_directory.string(), arguments.threads, overrides});
  return 0;
}

void command_validate(const Arguments& arguments) {
  if (arguments.print_schema) {
    std::cout << config_reference_markdown();
    return;
  }
  if (arguments.config.empty()) throw InputError("validate: CONFIG is required (unless --print-schema-markdown)");
  const SceneConfig config = load_scene_config(arguments.config, arguments.overrides, selected_scenario(arguments));
  print_warnings(config);
  // A [terrain] scene's rasters and polygons are read and checked too.
  const std::string terrain = config.terrain ? summarize_terrain(ingest_scene_terrain(config)) + '\n' : "";
  std::cout << "OK: " << config.scene.name << (config.scenario ? " (scenario " + *config.scenario + ")" : "") << '\n'
            << summarize(config) << '\n' << terrain;
  if (config.scenario) return;
  for (const auto& name : config.scenario_names) {  // every scenario validates on its own
    const SceneConfig variant = load_scene_config(arguments.config, arguments.overrides, name);
    std::cout << "OK: scenario " << name << ": " << summarize(variant) << '\n';
  }
}

void command_report(const Arguments& arguments) {
  std::vector<std::filesystem::path> runs(arguments.report_runs.begin(), arguments.report_runs.end());
  write_report(runs, arguments.report_output);
  spdlog::info("wrote {} ({} run{})", arguments.report_output, runs.size(), runs.size() == 1 ? "" : "s");
}

int command_bench(const Arguments& arguments) {
  if (arguments.benchmark == "accuracy") {  // the accuracy–cost study runs whole scenes: it lives in the pipeline
    AccuracyStudyOptions options = arguments.accuracy;
    options.threads = arguments.benchmark_options.threads;
    return run_accuracy_study(options);
  }
  try {
    return bench::run_benchmark(arguments.benchmark, arguments.benchmark_options);
  } catch (const std::invalid_argument& error) {
    throw InputError(error.what());
  }
}

// CLI11's NonNegativeNumber prints the whole double range in its message.
CLI::Validator non_negative_integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        return digits ? std::string() : fmt::format("expected a non-negative integer, got '{}'", text);
      },
      "INT>=0");
}

CLI::Validator positive_integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
        return digits && text.find_first_not_of('0') != std::string::npos
                   ? std::string()
                   : fmt::format("expected a positive integer, got '{}'", text);
      },
      "INT>0");
}

void add_scene_options(CLI::App& command, Arguments& arguments) {
  command.add_option("--set", arguments.overrides,
                     "Override a key before validation, KEY=VALUE with VALUE a TOML value "
                     "(e.g. contact.ball_wall.friction=0.6, ball[0].radius=0.2); repeatable")
      ->type_name("KEY=VALUE")
      ->take_all();
}

std::string benchmark_list() {
  std::string names = "accuracy";
  for (const auto& name : bench::benchmark_names()) names += (names.empty() ? "" : ", ") + name;
  return names.empty() ? "(none registered yet)" : names;
}

void define_commands(CLI::App& app, Arguments& arguments) {
  auto* run = app.add_subcommand("run", "Validate a scene file and run it, writing the run directory");
  run->add_option("CONFIG", arguments.config, "Scene file (TOML)");
  run->add_option("--resume", arguments.resume,
                  "Continue the interrupted run in RUN_DIR from its checkpoint.h5 (same scene, overrides and threads)");
  run->add_option("-o,--output", arguments.run_directory, "Run directory (default: the scene's output.directory)");
  add_scene_options(*run, arguments);
  run->add_option("--threads", arguments.threads, "Worker threads (0: OpenMP's default; with scenarios: cores / scenarios run at once)")
      ->check(non_negative_integer());
  run->add_option("--scenario", arguments.scenario, "Run only this [[scenario]] of the file (default: all of them, each in RUN_DIR/NAME)");
  run->add_option("--jobs", arguments.jobs, "Scenarios run at once (0: cores / threads)")->check(non_negative_integer());

  auto* validate = app.add_subcommand("validate", "Check a scene file and print a summary, or every error found");
  validate->add_option("CONFIG", arguments.config, "Scene file (TOML)");
  add_scene_options(*validate, arguments);
  validate->add_option("--scenario", arguments.scenario, "Check only this [[scenario]] (default: the base scene and every scenario)");
  validate->add_flag("--print-schema-markdown", arguments.print_schema,
                     "Print the key-by-key reference (configs/README.md) instead");

  auto* report = app.add_subcommand("report", "Write one self-contained HTML page comparing runs side by side "
                                              "(summary table, gnuplot plots); needs gnuplot on PATH");
  report->add_option("RUN_DIR", arguments.report_runs, "Run directories (each with a summary.json)")->required();
  report->add_option("-o,--output", arguments.report_output, "HTML file to write")->required();

  auto* bench_command = app.add_subcommand("bench", "Run a built-in benchmark; benchmarks: " + benchmark_list());
  auto& options = arguments.benchmark_options;
  bench_command->add_option("NAME", arguments.benchmark, "Benchmark name")->required();
  bench_command->add_option("--threads", options.threads, "Worker threads")->check(positive_integer())->capture_default_str();
  bench_command->add_option("--disable", options.disabled_effects,
                            "Switch an effect off (rolling_resistance, shear_spring, viscous_damping); repeatable")
      ->take_all();
  bench_command->add_option("--steps", options.steps, "Steps to time (0: the benchmark's default)")
      ->check(non_negative_integer());
  bench_command->add_option("--scale", options.scale, "Ball-count multiplier")->check(CLI::Range(1e-6, 1e6));
  bench_command->add_option("--skin", options.skin,
                            "Verlet skin of the neighbour lists, m (default: the benchmark's own; the LIGGGHTS deck takes it too)")
      ->check(CLI::Range(1e-6, 1e3));
  bench_command->add_option("--sort", options.sort_interval,
                            "Spatial sort of the balls every this many neighbour rebuilds (0: never; default: the benchmark's own)")
      ->check(non_negative_integer());
  bench_command->add_option("--law", options.contact_law,
                            "Contact laws: linear (spring, Coulomb spring) or hertz (Hertz, Mindlin; E chosen for the linear laws' stiffness at impact)")
      ->check(CLI::IsMember(talus::bench::bench_laws))
      ->capture_default_str();
  bench_command->add_flag("--step-by-step", options.step_by_step,
                          "Time the steps one step() at a time, as a pipeline run steps (default: run_steps, which fuses each second "
                          "half-kick into the next step's first half-step where nothing reads the velocities between them)");
  bench_command->add_option("--liggghts-deck", options.liggghts_deck,
                            "Write the scene as a LIGGGHTS-PUBLIC 3.8 input deck into this directory and run nothing (slope, pile; bench/liggghts_side_by_side.sh)");
  auto& study = arguments.accuracy;
  bench_command->add_option("--plan", study.plan_file, "accuracy: the study's plan (scene and knobs)")->capture_default_str();
  bench_command->add_option("-o,--output", study.output_directory, "accuracy: output directory (tables, figures, runs)")->capture_default_str();
  bench_command->add_option("--knob", study.knobs, "accuracy: run only this knob of the plan; repeatable")->take_all();
  bench_command->add_flag("--reuse-runs", study.reuse_runs,
                          "accuracy: keep run directories of an earlier study whose scene is unchanged (their wall times are the earlier ones)");
  app.require_subcommand(1);
}

int dispatch(const CLI::App& app, const Arguments& arguments) {
  if (app.got_subcommand("run")) return command_run(arguments);
  if (app.got_subcommand("validate")) command_validate(arguments);
  if (app.got_subcommand("report")) command_report(arguments);
  if (app.got_subcommand("bench")) return command_bench(arguments);
  return 0;
}

}  // namespace

int run_command_line(int argc, char** argv) {
  CLI::App app{"Talus: DEM run-out of rock-slope failures into water", "talus"};
  Arguments arguments;
  try {
    setup_logging();
    // The version number and the first 12 digits of the engine fingerprint, which tell builds of one version apart.
    app.set_version_flag("--version", fmt::format("talus {} (engine {})", TALUS_VERSION, engine_fingerprint_short()));
    define_commands(app, arguments);
  } catch (const std::exception& error) {
    std::cerr << "talus: internal error: " << error.what() << '\n';
    return 1;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error) == 0 ? 0 : 2;
  }
  try {
    return dispatch(app, arguments);
  } catch (const ConfigError& error) {
    for (const auto& diagnostic : error.diagnostics()) std::cerr << diagnostic.text() << '\n';
    const auto count = error.diagnostics().size();
    std::cerr << fmt::format("talus: {} error{} in {}\n", count, count == 1 ? "" : "s", arguments.config);
    return 2;
  } catch (const InputError& error) {
    spdlog::error("{}", error.what());
    return 2;
  } catch (const RunInterrupted& interrupted) {  // the checkpoint is written: 128 + signal, as a shell reports it
    spdlog::warn("{}", interrupted.what());
    return 128 + interrupted.signal_number();
  } catch (const PlotError& error) {  // gnuplot missing or failing: not bad input
    spdlog::error("{}", error.what());
    return 1;
  } catch (const std::exception& error) {
    spdlog::error("internal error: {}", error.what());
    return 1;
  }
}

}  // namespace talus::pipeline
