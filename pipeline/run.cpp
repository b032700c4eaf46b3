// `talus run` for one scene: builds the engine from the scene (for terrain
// scenes: ingest, mesh, pack and settle, each reused from the stage cache
// when its inputs did not change), then steps the run-out until every ball
// is at rest, in the water or out of the domain ([stop]), or to the
// duration, while writing the energy series, trajectories and snapshots at
// their intervals and reporting progress. At the end: final_balls.csv,
// removed_balls.csv and summary.json with the run-out figures, and the
// contributions' own files. The log goes to the console and to run.log.
#include "pipeline/run.hpp"

#include "mesh/mesh_io.hpp"
#include "pipeline/atomic_file.hpp"
#include "pipeline/config.hpp"
#include "pipeline/run_contribution.hpp"
#include "pipeline/run_outputs.hpp"
#include "pipeline/run_progress.hpp"
#include "pipeline/run_statistics.hpp"
#include "pipeline/scene_builder.hpp"
#include "pipeline/snapshot_writer.hpp"
#include "pipeline/water_coupling.hpp"

#include <fmt/format.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <cctype>
#include <chrono>
#include <cmath>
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

struct RunLoggers {
  std::shared_ptr<spdlog::logger> both;       // console and run.log
  std::shared_ptr<spdlog::logger> file_only;  // run.log
};

RunLoggers run_loggers(const std::filesystem::path& log_file) {
  auto file_sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_file.string(), true);
  auto both = std::make_shared<spdlog::logger>("run", spdlog::default_logger()->sinks().begin(), spdlog::default_logger()->sinks().end());
  both->sinks().push_back(file_sink);
  auto file_only = std::make_shared<spdlog::logger>("run-file", file_sink);
  for (auto* logger : {both.get(), file_only.get()}) logger->set_pattern("[%Y-%m-%d %H:%M:%S] %l: %v");
  return {both, file_only};
}

// Everything recorded during one run-out, from the first to the last step.
class RunRecorder {
 public:
  RunRecorder(const SceneConfig& config, const std::filesystem::path& directory, dem::Simulation& sim, std::optional<WaterCoupling> water,
              const RunLoggers& logs)
      : config_(config), directory_(directory), sim_(sim), outputs_(directory, config.output.trajectory_interval > 0.0),
        energy_clock_{config.output.energy_interval}, trajectory_clock_{config.output.trajectory_interval},
        snapshot_clock_{config.output.snapshot_interval}, contributions_(make_run_contributions(config, sim, std::move(water))),
        tracker_(sim.particles(), config.stop.rest_speed, config.stop.rest_time, water_test()),
        progress_(config.time.duration, isatty(STDERR_FILENO) != 0, isatty(STDERR_FILENO) ? logs.file_only : logs.both) {
    if (config.output.snapshot_interval > 0.0) snapshots_ = std::make_unique<SnapshotWriter>(directory);
    for (const dem::Wall& wall : sim.walls())  // balls at rest before a gate opens have not finished
      if (std::isfinite(wall.removal_time)) earliest_stop_ = std::max(earliest_stop_, wall.removal_time);
    initial_energy_ = sim.energy().total();
    record();
    peak_speed_ = tracker_.update(sim.particles(), sim.time()).max_speed;
  }

  // Steps to the stop criterion or the duration; returns the stop reason.
  std::string run() {
    const auto steps = static_cast<std::uint64_t>(std::ceil(config_.time.duration / sim_.time_step() - 1e-9));
    start_ = Clock::now();
    for (std::uint64_t s = 0; s < steps; ++s) {
      const bool energy_due = energy_clock_.interval > 0.0 && sim_.time() + sim_.time_step() + 1e-12 >= energy_clock_.next;
      sim_.step(energy_due);
      for (auto& contribution : contributions_) contribution->after_step(sim_);
      const RestTracker::StepState state = tracker_.update(sim_.particles(), sim_.time());
      peak_speed_ = std::max(peak_speed_, state.max_speed);
      record();
      progress_.update(sim_.time(), s + 1);
      if (sim_.time() < earliest_stop_) continue;
      if (auto reason = stop_reason(state, config_.stop.when_settled)) return finish_stepping(*reason);
    }
    return finish_stepping("duration");
  }

  void finish(const std::string& reason, spdlog::logger& log) {
    const std::vector<BallOutcome> outcomes = tracker_.outcomes(sim_);
    write_final_balls(directory_ / "final_balls.csv", outcomes);
    if (snapshots_) snapshots_->commit();
    SummaryFigures figures = base_figures(reason);
    add_runout_figures(outcomes, figures);
    for (auto& contribution : contributions_) contribution->finish(sim_, directory_, figures);
    outputs_.finish(sim_, figures.json());
    log.info("stopped at t = {:.4g} s ({}): {} steps in {:.3g} s, {} balls removed, {} snapshots; outputs in {}", sim_.time(), reason,
             sim_.step_count(), wall_seconds_, sim_.removed_balls().size(), snapshots_ ? snapshots_->snapshot_count() : 0,
             directory_.string());
  }

 private:
  std::function<bool(std::int64_t)> water_test() const {
    if (contributions_.empty()) return {};
    return [this](std::int64_t id) {
      for (const auto& contribution : contributions_)
        if (contribution->entered_water(id)) return true;
      return false;
    };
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
    f.set("energy_initial_J", initial_energy_);
    f.set("energy_final_J", e.total());
    f.set("kinetic_energy_final_J", e.kinetic_translation + e.kinetic_rotation);
    f.set("snapshot_count", static_cast<std::int64_t>(snapshots_ ? snapshots_->snapshot_count() : 0));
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
  std::filesystem::path directory_;
  dem::Simulation& sim_;
  RunOutputs outputs_;
  IntervalClock energy_clock_, trajectory_clock_, snapshot_clock_;
  std::vector<std::unique_ptr<RunContribution>> contributions_;
  RestTracker tracker_;
  ProgressReporter progress_;
  std::unique_ptr<SnapshotWriter> snapshots_;
  double initial_energy_ = 0.0, peak_speed_ = 0.0, wall_seconds_ = 0.0;
  double earliest_stop_ = 0.0;  // s: no stop before the last wall removal
  Clock::time_point start_ = Clock::now();
};

}  // namespace

void run_scene(const SceneConfig& config, const RunOptions& options) {
  const std::filesystem::path directory = options.run_directory.empty() ? config.output.directory : std::filesystem::path(options.run_directory);
  std::filesystem::create_directories(directory);
  write_file_atomically(directory / "resolved_config.toml", config.resolved_toml);
  const auto log_partial = directory / "run.log.partial";
  RunLoggers logs = run_loggers(log_partial);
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

  for (const dem::Wall& wall : sim.walls())  // the wall meshes, for ParaView and MeshLab
    if (wall.kind == dem::Wall::Kind::mesh) mesh::write_ply(wall.mesh->mesh(), (directory / (file_name_of(wall.name) + ".ply")).string());
  RunRecorder recorder(config, directory, sim, std::move(water), logs);
  const std::string reason = recorder.run();
  recorder.finish(reason, *log);
  log->flush();
  logs = {};
  log.reset();
  std::filesystem::rename(log_partial, directory / "run.log");
}

}  // namespace talus::pipeline
