// `talus run` for a scene: builds the engine from the scene, steps it to the
// scene's duration while writing the energy series and trajectories at their
// intervals, logs progress, and writes summary.json (with the water-entry
// figures when the scene has the coupling, whose files it writes too). The
// log goes to the console and to run.log in the run directory.
#include "pipeline/run.hpp"

#include "dem/bonds.hpp"
#include "mesh/mesh_io.hpp"
#include "pipeline/atomic_file.hpp"
#include "pipeline/config.hpp"
#include "pipeline/run_outputs.hpp"
#include "pipeline/scene_builder.hpp"
#include "pipeline/water_coupling.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <cctype>
#include <chrono>
#include <cmath>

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

double max_speed(const dem::Particles& p) {
  double speed = 0.0;
  for (const auto& v : p.velocity) speed = std::max(speed, v.norm());
  return speed;
}

// The water-entry figures (issue 5); null where a figure has no value.
void add_water_entry_figures(nlohmann::ordered_json& j, const coupling::EntryTotals& totals) {
  j["entered_mass_kg"] = totals.mass;
  j["entered_volume_m3"] = totals.volume;
  j["first_entry_time_s"] = totals.first_time ? nlohmann::ordered_json(*totals.first_time) : nlohmann::ordered_json(nullptr);
  j["peak_entry_rate_kg_s"] = totals.peak_rate;
  j["water_entry_events"] = totals.event_count;
}

std::string summary_json(const SceneConfig& config, const dem::Simulation& sim, std::size_t initial_balls, double wall_seconds,
                         double initial_energy, double peak_speed, const std::optional<coupling::EntryTotals>& water) {
  nlohmann::ordered_json j;
  const dem::EnergyReport e = sim.energy();
  j["scene"] = config.scene.name;
  j["talus_version"] = TALUS_VERSION;
  j["ball_count"] = initial_balls;
  j["balls_remaining"] = sim.particles().size();
  j["balls_removed"] = sim.removed_balls().size();
  j["steps"] = sim.step_count();
  j["dt_s"] = sim.time_step();
  j["critical_dt_s"] = sim.critical_time_step();
  j["simulated_time_s"] = sim.time();
  j["wall_time_s"] = wall_seconds;
  j["particle_steps_per_s"] = wall_seconds > 0 ? static_cast<double>(initial_balls) * static_cast<double>(sim.step_count()) / wall_seconds : 0.0;
  j["max_ball_speed_m_s"] = peak_speed;
  j["contact_model"] = sim.contact_model().name();
  j["effects"] = sim.effect_names();
  j["neighbour_rebuilds"] = sim.neighbour_search().rebuild_count();
  j["energy_initial_J"] = initial_energy;
  j["energy_final_J"] = e.total();
  j["kinetic_energy_final_J"] = e.kinetic_translation + e.kinetic_rotation;
  if (water) add_water_entry_figures(j, *water);
  if (const auto* bonds = dynamic_cast<const dem::BondEffect*>(sim.find_effect("bonds"))) {
    j["intact_bonds_start"] = bonds->initial_count();
    j["intact_bonds_end"] = bonds->intact_count();
    j["bond_breaks"] = bonds->breaks().size();
  }
  return j.dump(2) + "\n";
}

std::shared_ptr<spdlog::logger> run_logger(const std::filesystem::path& log_file) {
  auto logger = std::make_shared<spdlog::logger>("run", spdlog::default_logger()->sinks().begin(), spdlog::default_logger()->sinks().end());
  logger->sinks().push_back(std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_file.string(), true));
  logger->set_pattern("[%Y-%m-%d %H:%M:%S] %l: %v");
  return logger;
}

}  // namespace

void run_scene(const SceneConfig& config, const RunOptions& options) {
  const std::filesystem::path directory = options.run_directory.empty() ? config.output.directory : std::filesystem::path(options.run_directory);
  std::filesystem::create_directories(directory);
  write_file_atomically(directory / "resolved_config.toml", config.resolved_toml);
  const auto log_partial = directory / "run.log.partial";
  auto log = run_logger(log_partial);
  // Stages log through the default logger: during the run it also writes run.log.
  struct DefaultLoggerScope {
    std::shared_ptr<spdlog::logger> previous = spdlog::default_logger();
    ~DefaultLoggerScope() { spdlog::set_default_logger(previous); }
  } default_logger_scope;
  spdlog::set_default_logger(log);
  std::optional<WaterCoupling> water;
  auto simulation = build_simulation(config, options.threads, &water);
  dem::Simulation& sim = *simulation;
  const std::size_t initial_balls = sim.particles().size();
  log->info("scene '{}' from {}: {} balls, {} walls, contact model {}, effects [{}]", config.scene.name, config.source_file.string(),
            initial_balls, sim.walls().size(), sim.contact_model().name(), fmt::join(sim.effect_names(), ", "));
  log->info("time step {:.6g} s ({:.3g} of the critical step {:.6g} s), duration {} s", sim.time_step(),
            sim.time_step() / sim.critical_time_step(), sim.critical_time_step(), config.time.duration);

  for (const dem::Wall& wall : sim.walls())  // the wall meshes, for ParaView and MeshLab
    if (wall.kind == dem::Wall::Kind::mesh) mesh::write_ply(wall.mesh->mesh(), (directory / (file_name_of(wall.name) + ".ply")).string());
  RunOutputs outputs(directory, config.output.trajectory_interval > 0.0);
  IntervalClock energy_clock{config.output.energy_interval}, trajectory_clock{config.output.trajectory_interval};
  const double initial_energy = sim.energy().total();
  if (energy_clock.due(0.0)) outputs.write_energy(sim);
  if (trajectory_clock.due(0.0)) outputs.write_trajectories(sim);
  const auto steps = static_cast<std::uint64_t>(std::ceil(config.time.duration / sim.time_step() - 1e-9));
  const auto start = Clock::now();
  auto last_progress = start;
  double peak_speed = max_speed(sim.particles());
  for (std::uint64_t s = 0; s < steps; ++s) {
    const double next_time = sim.time() + sim.time_step();
    const bool energy_due = config.output.energy_interval > 0.0 && next_time + 1e-12 >= energy_clock.next;
    sim.step(energy_due);
    if (energy_clock.due(sim.time())) outputs.write_energy(sim);
    if (trajectory_clock.due(sim.time())) outputs.write_trajectories(sim);
    if ((s & 63u) == 0) peak_speed = std::max(peak_speed, max_speed(sim.particles()));
    if (const auto now = Clock::now(); now - last_progress > std::chrono::seconds(5)) {
      last_progress = now;
      const double elapsed = std::chrono::duration<double>(now - start).count();
      log->info("t = {:.4g} s ({:.1f} %), {:.0f} steps/s, ETA {:.0f} s", sim.time(), 100.0 * static_cast<double>(s + 1) / static_cast<double>(steps),
                static_cast<double>(s + 1) / elapsed, elapsed * static_cast<double>(steps - s - 1) / static_cast<double>(s + 1));
    }
  }
  const double wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  peak_speed = std::max(peak_speed, max_speed(sim.particles()));
  std::optional<coupling::EntryTotals> water_totals;
  if (water) {
    water_totals = write_water_entry_outputs(*water, directory, sim.time());
    log->info("water entry: {} balls, {:.6g} kg, {:.6g} m³ entered; peak rate {:.6g} kg/s; source in water_entry.nc{}",
              water_totals->event_count, water_totals->mass, water_totals->volume, water_totals->peak_rate,
              water->dtopo ? " and water_entry.dtopo" : "");
  }
  outputs.finish(sim, summary_json(config, sim, initial_balls, wall_seconds, initial_energy, peak_speed, water_totals));
  if (const auto* bonds = dynamic_cast<const dem::BondEffect*>(sim.find_effect("bonds")))
    log->info("bonds ({}): {} made at t = {:.4g} s, {} intact at the end, {} broke", bonds->settings().law, bonds->initial_count(),
              bonds->intact_series().empty() ? 0.0 : bonds->intact_series().front().time, bonds->intact_count(), bonds->breaks().size());
  log->info("done: {} steps in {:.3g} s, {} balls removed; outputs in {}", sim.step_count(), wall_seconds, sim.removed_balls().size(),
            directory.string());
  log->flush();
  log.reset();
  std::filesystem::rename(log_partial, directory / "run.log");
}

}  // namespace talus::pipeline
