// `talus run` for one scene: builds the engine from the scene (for terrain
// scenes: ingest, mesh, pack and settle, each reused from the stage cache
// when its inputs did not change), then steps the run-out until every ball
// is at rest, in the water or out of the domain ([stop]), or to the
// duration, while writing the energy series, trajectories and snapshots at
// their intervals and reporting progress. At the end: final_balls.csv,
// removed_balls.csv and summary.json with the run-out figures, and the
// contributions' own files. The log goes to the console and to run.log.
// Every output but resolved_config.toml is written under a .partial name
// and renamed with the others only when the run is complete (StagedOutputs),
// summary.json and run.log last.
#include "pipeline/run.hpp"

#include "mesh/mesh_io.hpp"
#include "pipeline/atomic_file.hpp"
#include "pipeline/build_identity.hpp"
#include "pipeline/config.hpp"
#include "pipeline/run_contribution.hpp"
#include "pipeline/run_outputs.hpp"
#include "pipeline/run_interruption.hpp"
#include "pipeline/run_progress.hpp"
#include "pipeline/run_statistics.hpp"
#include "pipeline/scene_builder.hpp"
#include "pipeline/snapshot_writer.hpp"
#include "pipeline/water_coupling.hpp"

#include <fmt/format.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <cctype>
#include <csignal>
#include <cstdlib>
#include <chrono>
#include <cmath>
#include <iostream>
#include <set>
#include <unistd.h>

namespace talus::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

// Fires once each time the simulated time passes a multiple of the interval.
struct IntervalClock {
  double interval;  // s, 0 = never
  double next = 0.0;
  bool due(double time) {
    if (!(interval > 0.0) || time + 1e-12 * interval < next) return false;
    next = (std::floor(time / interval + 1e-9) + 1.0) * interval;
    return true;
  }
};

// A wall name as a file name: anything but letters, digits, '-' and '_' becomes '_'.
std::string file_name_of(std::string name) {
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return name;
}

// The mesh walls as PLY files, for ParaView and MeshLab: <wall name>.ply (with
// _2, _3, ... when two names give the same file name, as "a b" and "a_b").
void write_wall_meshes(const dem::Simulation& sim, StagedOutputs& staged) {
  std::set<std::string> used;
  for (const dem::Wall& wall : sim.walls()) {
    if (wall.kind != dem::Wall::Kind::mesh) continue;
    std::string name = file_name_of(wall.name);
    for (int copy = 2; !used.insert(name).second; ++copy) name = fmt::format("{}_{}", file_name_of(wall.name), copy);
    mesh::write_ply(wall.mesh->mesh(), staged.stage(name + ".ply").string());
  }
}

struct RunLoggers {
  std::shared_ptr<spdlog::logger> both;       // console and run.log
  std::shared_ptr<spdlog::logger> file_only;  // run.log
  std::shared_ptr<std::atomic<bool>> file_failed = std::make_shared<std::atomic<bool>>(false);  // a write to run.log failed
  std::filesystem::path file;
  // Flushes run.log.partial; throws InputError naming it when a write to it failed (a full disk).
  void check_written() const {
    both->flush();
    if (*file_failed) throw InputError(fmt::format("writing '{}' failed (disk full?)", file.string()));
  }
};

RunLoggers run_loggers(const std::filesystem::path& log_file, bool append) {
  auto file_sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_file.string(), !append);
  auto both = std::make_shared<spdlog::logger>("run", spdlog::default_logger()->sinks().begin(), spdlog::default_logger()->sinks().end());
  both->sinks().push_back(file_sink);
  auto file_only = std::make_shared<spdlog::logger>("run-file", file_sink);
  RunLoggers loggers;
  loggers.both = both;
  loggers.file_only = file_only;
  loggers.file = log_file;
  for (auto* logger : {both.get(), file_only.get()}) {
    logger->set_pattern("[%Y-%m-%d %H:%M:%S] %l: %v");
    // spdlog reports a failed write to its error handler only; remember it, so the run fails before summary.json.
    logger->set_error_handler([failed = loggers.file_failed](const std::string& message) {
      if (!failed->exchange(true)) std::cerr << "talus: error: " << message << '\n';
    });
  }
  return loggers;
}

// Everything recorded during one run-out, from the first to the last step.
class RunRecorder {
 public:
  // `resume`: null for a new run; else the checkpoint to continue from (the
  // engine, the rest record, the output clocks and the files' lengths).
  RunRecorder(const SceneConfig& config, const std::filesystem::path& directory, dem::Simulation& sim, std::optional<WaterCoupling> water,
              const RunLoggers& logs, const RunOptions& options, const ResumePoint* resume)
      : config_(config), options_(options), directory_(directory), sim_(sim),
        outputs_(resume ? RunOutputs(directory, config.output.trajectory_interval > 0.0, resume->metadata.output_lengths)
                        : RunOutputs(directory, config.output.trajectory_interval > 0.0)),
        energy_clock_{config.output.energy_interval}, trajectory_clock_{config.output.trajectory_interval},
        snapshot_clock_{config.output.snapshot_interval}, checkpoint_clock_{config.output.checkpoint_interval},
        contributions_(make_run_contributions(config, sim, std::move(water))),
        tracker_(sim.particles(), config.stop.rest_speed, config.stop.rest_time, water_test()),
        progress_(config.time.duration, isatty(STDERR_FILENO) != 0, isatty(STDERR_FILENO) ? logs.file_only : logs.both) {
    for (const dem::Wall& wall : sim.walls())  // balls at rest before a gate opens have not finished
      if (std::isfinite(wall.removal_time)) earliest_stop_ = std::max(earliest_stop_, wall.removal_time);
    if (resume) {
      restore(*resume);
      return;
    }
    if (config.output.snapshot_interval > 0.0) snapshots_ = std::make_unique<SnapshotWriter>(directory);
    initial_energy_ = sim.energy().total();
    record();
    peak_speed_ = tracker_.update(sim.particles(), sim.time(), asleep_column()).max_speed;
    checkpoint_clock_.due(sim.time());  // not at t = 0
  }

  // Steps to the stop criterion or the duration; returns the stop reason.
  std::string run() {
    const auto steps = static_cast<std::uint64_t>(std::ceil(config_.time.duration / sim_.time_step() - 1e-9));
    start_ = Clock::now();
    const char* test_interrupt = std::getenv("TALUS_TEST_INTERRUPT_AT_STEP");  // tests: as if SIGTERM came after that step
    const std::uint64_t interrupt_step = test_interrupt ? std::strtoull(test_interrupt, nullptr, 10) : 0;
    for (std::uint64_t s = sim_.step_count(); s < steps; ++s) {
      const bool energy_due = energy_clock_.interval > 0.0 && sim_.time() + sim_.time_step() + 1e-12 >= energy_clock_.next;
      sim_.step(energy_due);
      for (auto& contribution : contributions_) contribution->after_step(sim_);
      const RestTracker::StepState state = tracker_.update(sim_.particles(), sim_.time(), asleep_column());
      peak_speed_ = std::max(peak_speed_, state.max_speed);
      record();
      progress_.update(sim_.time(), s + 1);
      if (interrupt_step != 0 && s + 1 == interrupt_step) simulate_interrupt(SIGTERM);
      if (checkpoint_clock_.due(sim_.time())) write_checkpoint_file();
      if (const int signal_number = interrupt_signal()) {
        write_checkpoint_file();
        throw RunInterrupted(signal_number, fmt::format("interrupted by signal {} at t = {:.6g} s (step {}): checkpoint written to {}; "
                                                        "continue with: talus run --resume {}",
                                                        signal_number, sim_.time(), sim_.step_count(),
                                                        (directory_ / checkpoint_file_name).string(), directory_.string()));
      }
      if (sim_.time() < earliest_stop_) continue;
      if (auto reason = stop_reason(state, config_.stop.when_settled)) return finish_stepping(*reason);
    }
    return finish_stepping("duration");
  }

  // Writes the end-of-run files and stages them in `staged`, summary.json last.
  void finish(const std::string& reason, const RunLoggers& logs, StagedOutputs& staged) {
    spdlog::logger& log = *logs.both;
    const std::vector<BallOutcome> outcomes = tracker_.outcomes(sim_);
    write_final_balls(outcomes, staged);
    if (snapshots_) snapshots_->finish(staged);
    SummaryFigures figures = base_figures(reason);
    add_runout_figures(outcomes, figures);
    for (auto& contribution : contributions_) contribution->finish(sim_, staged, figures);
    log.info("stopped at t = {:.4g} s ({}): {} steps in {:.3g} s, {} balls removed, {} snapshots; outputs in {}", sim_.time(), reason,
             sim_.step_count(), wall_seconds_, sim_.removed_balls().size(), snapshots_ ? snapshots_->snapshot_count() : 0,
             directory_.string());
    if (sim_.dropped_wall_contacts() > 0)
      log.warn("{} shallow wall contacts were left out over the run (a ball touched more than {} patches of the mesh at once, "
               "e.g. resting in a concave fan of a TIN; the deepest were kept)", sim_.dropped_wall_contacts(),
               dem::WallContactTable::capacity);
    logs.check_written();  // a run whose log was lost is not complete: no summary.json
    outputs_.finish(sim_, figures.json(), staged);
  }

 private:
  const std::uint8_t* asleep_column() const { return sim_.sleep_control() ? sim_.sleep_control()->asleep() : nullptr; }

  std::function<bool(std::int64_t)> water_test() const {
    if (contributions_.empty()) return {};
    return [this](std::int64_t id) {
      for (const auto& contribution : contributions_)
        if (contribution->entered_water(id)) return true;
      return false;
    };
  }

  // The checkpoint: the engine's state and the recorder's, the growing files' lengths.
  void write_checkpoint_file() {
    dem::StateArchive archive;
    sim_.save_state(archive);
    tracker_.save_state(archive);
    archive.put_value("run/energy_next", energy_clock_.next);
    archive.put_value("run/trajectory_next", trajectory_clock_.next);
    archive.put_value("run/snapshot_next", snapshot_clock_.next);
    archive.put_value("run/checkpoint_next", checkpoint_clock_.next);
    archive.put_value("run/peak_speed", peak_speed_);
    archive.put_value("run/initial_energy", initial_energy_);
    std::vector<double> snapshot_times;
    std::vector<std::uint64_t> snapshot_counts;
    if (snapshots_) snapshots_->flush(snapshot_times, snapshot_counts);
    archive.put("run/snapshot_times", snapshot_times);
    archive.put("run/snapshot_counts", snapshot_counts);
    CheckpointMetadata metadata;
    metadata.config_hash = scene_fingerprint(config_.resolved_toml);
    metadata.talus_version = TALUS_VERSION;
    metadata.engine_fingerprint = engine_fingerprint();
    metadata.threads = options_.threads;
    metadata.steps = sim_.step_count();
    metadata.time = sim_.time();
    metadata.config_path = std::filesystem::absolute(options_.config_path).string();
    metadata.overrides = options_.overrides;
    metadata.scenario = config_.scenario.value_or("");
    outputs_.record_lengths(metadata.output_lengths);
    write_checkpoint(directory_ / checkpoint_file_name, archive, metadata);
  }

  void restore(const ResumePoint& resume) {
    const dem::StateArchive& archive = resume.archive;
    sim_.restore_state(archive);
    tracker_.restore_state(archive);
    energy_clock_.next = archive.get_value<double>("run/energy_next");
    trajectory_clock_.next = archive.get_value<double>("run/trajectory_next");
    snapshot_clock_.next = archive.get_value<double>("run/snapshot_next");
    checkpoint_clock_.next = archive.get_value<double>("run/checkpoint_next");
    peak_speed_ = archive.get_value<double>("run/peak_speed");
    initial_energy_ = archive.get_value<double>("run/initial_energy");
    if (config_.output.snapshot_interval > 0.0)
      snapshots_ = std::make_unique<SnapshotWriter>(directory_, archive.get<double>("run/snapshot_times"),
                                                    archive.get<std::uint64_t>("run/snapshot_counts"));
    for (auto& contribution : contributions_) contribution->after_step(sim_);  // catch up with the restored records
  }

  void record() {
    if (energy_clock_.due(sim_.time())) outputs_.write_energy(sim_);
    if (trajectory_clock_.due(sim_.time())) outputs_.write_trajectories(sim_);
    if (snapshot_clock_.due(sim_.time()) && snapshots_) snapshots_->write(sim_.particles(), sim_.time());
  }

  // The last state is always in the snapshots.
  std::string finish_stepping(const std::string& reason) {
    wall_seconds_ = std::chrono::duration<double>(Clock::now() - start_).count();
    progress_.finish();
    if (snapshots_ && snapshot_clock_.next - snapshot_clock_.interval < sim_.time() - 1e-12) snapshots_->write(sim_.particles(), sim_.time());
    return reason;
  }

  SummaryFigures base_figures(const std::string& reason) const {
    SummaryFigures f;
    const dem::EnergyReport e = sim_.energy();
    const auto initial_balls = static_cast<std::int64_t>(sim_.particles().size() + sim_.removed_balls().size());
    f.set("scene", config_.scene.name);
    if (config_.scenario) f.set("scenario", *config_.scenario);
    f.set("talus_version", std::string(TALUS_VERSION));
    f.set("engine_fingerprint", std::string(engine_fingerprint()));
    f.set("ball_count", initial_balls);
    f.set("balls_remaining", static_cast<std::int64_t>(sim_.particles().size()));
    f.set("balls_removed", static_cast<std::int64_t>(sim_.removed_balls().size()));
    f.set("steps", static_cast<std::int64_t>(sim_.step_count()));
    f.set("time_step_s", sim_.time_step());
    f.set("dt_s", sim_.time_step());
    f.set("critical_dt_s", sim_.critical_time_step());
    f.set("simulated_time_s", sim_.time());
    f.set("stop_reason", reason);
    f.set("wall_time_s", wall_seconds_);
    f.set("particle_steps_per_s", wall_seconds_ > 0 ? static_cast<double>(initial_balls) * static_cast<double>(sim_.step_count()) / wall_seconds_ : 0.0);
    f.set("max_ball_speed_m_s", peak_speed_);
    f.set("contact_model", sim_.contact_model().name());
    f.set("effects", sim_.effect_names());
    f.set("neighbour_rebuilds", static_cast<std::int64_t>(sim_.neighbour_search().rebuild_count()));
    f.set("wall_contacts_dropped", static_cast<std::int64_t>(sim_.dropped_wall_contacts()));  // shallow ones beyond a ball's slots
    f.set("energy_initial_J", initial_energy_);
    f.set("energy_final_J", e.total());
    f.set("kinetic_energy_final_J", e.kinetic_translation + e.kinetic_rotation);
    f.set("snapshot_count", static_cast<std::int64_t>(snapshots_ ? snapshots_->snapshot_count() : 0));
    if (const dem::SleepControl* sleep = sim_.sleep_control()) {  // only when [sleep] is enabled
      f.set("balls_asleep_end", static_cast<std::int64_t>(sleep->asleep_count()));
      f.set("sleep_events", static_cast<std::int64_t>(sleep->sleep_count()));
      f.set("wake_events", static_cast<std::int64_t>(sleep->wake_count()));
    }
    return f;
  }

  void add_runout_figures(const std::vector<BallOutcome>& outcomes, SummaryFigures& f) const {
    const RunoutFigures r = runout_figures(outcomes, config_.output.deposit_cell_size);
    std::int64_t counts[4] = {0, 0, 0, 0};
    for (const auto& ball : outcomes) ++counts[static_cast<int>(ball.state)];
    f.set("balls_moving", counts[static_cast<int>(BallState::moving)]);
    f.set("balls_at_rest", counts[static_cast<int>(BallState::rest)]);
    f.set("balls_in_water", counts[static_cast<int>(BallState::water)]);
    f.set("total_mass_kg", tracker_.total_mass());
    f.set_optional("runout_duration_95_s", r.duration_95);
    f.set_optional("runout_duration_100_s", r.duration_100);
    f.set_optional("travel_angle_mass_centre_deg", r.travel_angle_mass_centre);
    f.set_optional("travel_angle_farthest_5pct_deg", r.travel_angle_farthest_5pct);
    f.set("deposit_area_m2", r.deposit_area);
    f.set("deposit_cell_size_m", r.deposit_cell_size);
    f.set("rest_speed_m_s", config_.stop.rest_speed);
    f.set("rest_time_s", config_.stop.rest_time);
  }

  const SceneConfig& config_;
  const RunOptions& options_;
  std::filesystem::path directory_;
  dem::Simulation& sim_;
  RunOutputs outputs_;
  IntervalClock energy_clock_, trajectory_clock_, snapshot_clock_, checkpoint_clock_;
  std::vector<std::unique_ptr<RunContribution>> contributions_;
  RestTracker tracker_;
  ProgressReporter progress_;
  std::unique_ptr<SnapshotWriter> snapshots_;
  double initial_energy_ = 0.0, peak_speed_ = 0.0, wall_seconds_ = 0.0;
  double earliest_stop_ = 0.0;  // s: no stop before the last wall removal
  Clock::time_point start_ = Clock::now();
};

}  // namespace

void run_scene(const SceneConfig& config, const RunOptions& options, const ResumePoint* resume) {
  const std::filesystem::path directory = options.run_directory.empty() ? config.output.directory : std::filesystem::path(options.run_directory);
  std::filesystem::create_directories(directory);
  write_file_atomically(directory / "resolved_config.toml", config.resolved_toml);  // kept by a failed run, to read its scene
  StagedOutputs staged(directory);
  const auto log_partial = partial_path_of(directory / "run.log");
  RunLoggers logs = run_loggers(log_partial, resume != nullptr);
  const InterruptHandlerScope interrupt_scope;  // Ctrl-C and SIGTERM: checkpoint and stop at the end of the step
  stop_when_scenario_parent_dies();  // a scenario process: its parent's end (even SIGKILL) stops it with a checkpoint
  auto& log = logs.both;
  // Stages log through the default logger: during the run it also writes run.log.
  struct DefaultLoggerScope {
    std::shared_ptr<spdlog::logger> previous = spdlog::default_logger();
    ~DefaultLoggerScope() { spdlog::set_default_logger(previous); }
  } default_logger_scope;
  spdlog::set_default_logger(log);
  if (config.scenario) log->info("scenario '{}' of {}", *config.scenario, config.source_file.string());
  std::optional<WaterCoupling> water;
  auto simulation = build_simulation(config, options.threads, &water);
  dem::Simulation& sim = *simulation;
  log->info("scene '{}' from {}: {} balls, {} walls, contact model {}, effects [{}]", config.scene.name, config.source_file.string(),
            sim.particles().size(), sim.walls().size(), sim.contact_model().name(), fmt::join(sim.effect_names(), ", "));
  log->info("time step {:.6g} s ({:.3g} of the critical step {:.6g} s), duration {} s; stop {}", sim.time_step(),
            sim.time_step() / sim.critical_time_step(), sim.critical_time_step(), config.time.duration,
            config.stop.when_settled ? fmt::format("when every ball is at rest (speed < {} m/s for {} s), in the water or removed",
                                                   config.stop.rest_speed, config.stop.rest_time)
                                     : std::string("at the duration"));

  write_wall_meshes(sim, staged);
  if (resume)
    log->info("resuming from {} at t = {:.6g} s (step {}), {} thread(s)", (directory / checkpoint_file_name).string(), resume->metadata.time,
              resume->metadata.steps, resume->metadata.threads);
  RunRecorder recorder(config, directory, sim, std::move(water), logs, options, resume);
  const std::string reason = recorder.run();
  recorder.finish(reason, logs, staged);
  logs.check_written();
  logs = {};
  log.reset();
  staged.add(directory / "run.log");
  staged.publish();  // every output under its final name at once
  std::error_code ignored;
  std::filesystem::remove(directory / checkpoint_file_name, ignored);  // the run is complete: nothing to resume
}

void resume_run(const std::string& run_directory) {
  ResumePoint resume;
  resume.archive = read_checkpoint(std::filesystem::path(run_directory) / checkpoint_file_name, resume.metadata);
  const CheckpointMetadata& m = resume.metadata;
  const SceneConfig config =
      load_scene_config(m.config_path, m.overrides, m.scenario.empty() ? std::nullopt : std::optional<std::string>(m.scenario));
  if (scene_fingerprint(config.resolved_toml) != m.config_hash)
    throw InputError(fmt::format("cannot resume {}: its checkpoint was written by another config (the scene {} with its overrides "
                                 "no longer resolves to the same scene: fingerprint {} against the checkpoint's {})",
                                 run_directory, m.config_path, scene_fingerprint(config.resolved_toml), m.config_hash));
  if (m.talus_version != TALUS_VERSION)
    throw InputError(fmt::format("cannot resume {}: its checkpoint was written by talus {}, this is {}", run_directory, m.talus_version,
                                 TALUS_VERSION));
  // Another build of this version may round differently (another compiler, flags or engine code):
  // the resumed run would not continue bit for bit, so it is refused, as a changed scene is.
  if (m.engine_fingerprint != engine_fingerprint())
    throw InputError(fmt::format("cannot resume {}: its checkpoint was written by another build of the engine (fingerprint {}, this "
                                 "build's {}; `talus --version` prints it); the resumed run would not continue bit for bit: run "
                                 "the scene anew, or resume with the build that wrote it",
                                 run_directory, m.engine_fingerprint.empty() ? "not recorded" : m.engine_fingerprint.substr(0, 12),
                                 engine_fingerprint_short()));
  RunOptions options{m.config_path, run_directory, m.threads, m.overrides};
  run_scene(config, options, &resume);
}

}  // namespace talus::pipeline
