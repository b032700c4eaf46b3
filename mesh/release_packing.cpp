// Filling the release volume with balls: random sequential placement
// (release_placement.cpp), settling with the dem engine between the detachment
// wall and the cap, and the density scaling that conserves mass. See the header
// for the contract.
#include "mesh/release_packing.hpp"

#include "dem/effects.hpp"
#include "dem/simulation.hpp"
#include "mesh/release_geometry.hpp"
#include "mesh/release_placement.hpp"
#include "mesh/terrain_mesh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <numeric>
#include <random>
#include <stdexcept>

namespace talus::mesh {

namespace {

using dem::Vector3;
using detail::initial_state;
using detail::PackingState;
using detail::place_round;
using detail::ReleaseVolume;

// Neumaier's compensated sum: the mass check holds to rounding for any ball count.
class CompensatedSum {
 public:
  void add(double value) {
    const double total = sum_ + value;
    correction_ += std::abs(sum_) >= std::abs(value) ? (sum_ - total) + value : (value - total) + sum_;
    sum_ = total;
  }
  double value() const { return sum_ + correction_; }

 private:
  double sum_ = 0.0, correction_ = 0.0;
};

bool positive_finite(double value) { return value > 0.0 && std::isfinite(value); }

void require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument("pack_release_volume: " + message);
}

void validate_options(const PackingOptions& options) {
  if (options.radii.empty()) {
    require(positive_finite(options.minimum_radius), fmt::format("r_min = {} m must be > 0", options.minimum_radius));
    require(std::isfinite(options.maximum_radius) && options.maximum_radius >= options.minimum_radius,
            fmt::format("r_min = {} m must not exceed r_max = {} m", options.minimum_radius, options.maximum_radius));
  } else {
    for (const double radius : options.radii) require(positive_finite(radius), fmt::format("radius {} m must be > 0", radius));
  }
  require(options.target_count >= 0, "target_count must be >= 0");
  require(positive_finite(options.rock_density), "rock_density must be > 0 kg/m³");
  require(options.local_damping >= 0.0 && options.local_damping < 1.0, "local_damping must be in [0, 1)");
  require(positive_finite(options.gravity), "gravity must be > 0 m/s²");
  require(options.fill_rounds >= 1, "fill_rounds must be >= 1");
  require(options.overfill_ratio >= 0.0 && std::isfinite(options.overfill_ratio), "overfill_ratio must be >= 0");
  require(options.max_consecutive_failures >= 1, "max_consecutive_failures must be >= 1");
  require(options.check_interval >= 1 && options.max_settling_steps >= 0, "check_interval must be >= 1, max_settling_steps >= 0");
  require(positive_finite(options.design_relative_overlap), "design_relative_overlap must be > 0");
  require(options.kinetic_energy_ratio >= 0.0, "kinetic_energy_ratio must be >= 0");
  require(options.safety_factor > 0.0 && options.safety_factor <= 1.0, "safety_factor must be in (0, 1]");
}

ReleaseVolume describe_release(const dem::HeightGrid& terrain, const dem::HeightGrid& detachment,
                               const std::vector<std::uint8_t>& mask) {
  const bool same_geometry = terrain.origin_x == detachment.origin_x && terrain.origin_y == detachment.origin_y &&
                             terrain.dx == detachment.dx && terrain.dy == detachment.dy &&
                             terrain.width == detachment.width && terrain.height == detachment.height;
  require(same_geometry && terrain.dx > 0.0 && terrain.dy > 0.0, "terrain and detachment must share one grid geometry");
  require(terrain.elevations.size() == terrain.cell_count() && detachment.elevations.size() == terrain.cell_count(),
          "grid elevations must have one entry per cell");
  require(mask.size() == terrain.cell_count(),
          fmt::format("release mask has {} entries for {} cells", mask.size(), terrain.cell_count()));
  ReleaseVolume release;
  release.upper = &terrain;
  release.mask = &mask;
  release.lower = terrain;
  double volume = 0.0;
  for (std::size_t cell = 0; cell < mask.size(); ++cell) {
    if (!mask[cell]) continue;
    require(!std::isnan(terrain.elevations[cell]) && !std::isnan(detachment.elevations[cell]),
            "terrain and detachment must be valid on every release cell");
    const double thickness = std::max(terrain.elevations[cell] - detachment.elevations[cell], 0.0);
    release.lower.elevations[cell] = terrain.elevations[cell] - thickness;
    volume += thickness * terrain.cell_area();  // the ingest formula, ReleaseStatistics::volume
    release.maximum_thickness = std::max(release.maximum_thickness, thickness);
    release.cells.push_back(static_cast<std::int64_t>(cell));
    release.cumulative_volume.push_back(volume);
  }
  require(!release.cells.empty(), "release mask selects no cell");
  require(volume > 0.0, "release volume is zero (detachment not below the terrain)");
  release.volume = volume;
  return release;
}

double ball_volume_of(const std::vector<dem::BallDefinition>& balls) {
  CompensatedSum volume;
  for (const auto& ball : balls) volume.add(4.0 / 3.0 * std::numbers::pi * ball.radius * ball.radius * ball.radius);
  return volume.value();
}

// The walls of both settling stages, full resolution as placement interpolates them: the
// detachment (closed to the terrain at the rim) over the release area and one ring of cells
// around it; the cap; and, for the overfilled heap, vertical walls on the cap's rim.
struct ConfinementWalls {
  dem::Wall detachment, cap, rim;
};

ConfinementWalls confinement_walls(const ReleaseVolume& release, double rim_height) {
  const dem::HeightGrid& terrain = *release.upper;
  dem::HeightGrid detachment_wall = dem::HeightGrid::filled(terrain.geometry());
  for (const std::int64_t cell : release.cells) {
    const int column = static_cast<int>(cell % terrain.width), row = static_cast<int>(cell / terrain.width);
    for (int r = std::max(row - 1, 0); r <= std::min(row + 1, terrain.height - 1); ++r)
      for (int c = std::max(column - 1, 0); c <= std::min(column + 1, terrain.width - 1); ++c)
        detachment_wall.elevation(c, r) = release.lower.elevation(c, r);
  }
  MeshOptions full_resolution;
  ConfinementWalls walls;
  walls.detachment = dem::make_mesh_wall("detachment", mesh_height_grid(detachment_wall, full_resolution).mesh);
  dem::TriangleMesh cap = cap_mesh(terrain, *release.mask);
  if (rim_height > 0.0) walls.rim = dem::make_mesh_wall("rim", detail::extruded_boundary(cap, rim_height));
  walls.cap = dem::make_mesh_wall("cap", std::move(cap));
  return walls;
}

// Balls leaving this box (m) are removed: the release's extent plus `margin` (m) all round.
dem::Box settling_domain(const ReleaseVolume& release, double margin) {
  const dem::HeightGrid& grid = *release.upper;
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const std::int64_t cell : release.cells) {
    low = std::min(low, release.lower.elevations[static_cast<std::size_t>(cell)]);
    high = std::max(high, grid.elevations[static_cast<std::size_t>(cell)]);
  }
  return {{grid.origin_x - margin, grid.south_edge() - margin, low - margin},
          {grid.east_edge() + margin, grid.origin_y + margin, high + margin}};
}

struct SettlingOutcome {
  std::int64_t steps = 0, escaped = 0;
  double time_step = 0.0, simulated_time = 0.0, kinetic_energy = 0.0;
  bool settled = false;
};

// Translation only: a ball spinning about its contact normal (no twisting resistance in the
// contact laws) keeps its spin forever without moving.
double kinetic_energy(const dem::Simulation& simulation) { return simulation.energy().kinetic_translation; }

std::vector<std::unique_ptr<dem::Effect>> settling_effects(const PackingOptions& options) {
  dem::EffectParameters gravity, damping;
  gravity.vectors["acceleration"] = Vector3(0.0, 0.0, -options.gravity);
  damping.numbers["coefficient"] = options.local_damping;
  std::vector<std::unique_ptr<dem::Effect>> effects;
  effects.push_back(dem::make_effect("gravity", gravity));
  effects.push_back(dem::make_effect("local_damping", damping));
  return effects;
}

// Settles the balls (at rest, with `density`) until the kinetic energy stays under the
// threshold for three checks or the step limit; writes the positions back, drops escapees.
SettlingOutcome settle(std::vector<dem::BallDefinition>& balls, double density, const std::vector<dem::Wall>& walls,
                       const dem::ContactSetup& setup, const dem::Box& domain, const PackingOptions& options) {
  dem::Particles particles;
  CompensatedSum lifting_work;  // J, Σ m g r
  for (auto& ball : balls) {
    ball.density = density;
    particles.add(ball);
    lifting_work.add(dem::sphere_mass(ball.radius, density) * options.gravity * ball.radius);
  }
  dem::SimulationSettings settings;
  settings.safety_factor = options.safety_factor;
  double smallest = balls.front().radius;
  for (const auto& ball : balls) smallest = std::min(smallest, ball.radius);
  settings.skin = 0.2 * smallest;  // m
  settings.domain = domain;
  settings.threads = options.threads;
  dem::Simulation simulation(std::move(particles), walls, setup, settling_effects(options), settings);
  SettlingOutcome outcome;
  const double threshold = options.kinetic_energy_ratio * lifting_work.value();
  for (int quiet = 0; outcome.steps < options.max_settling_steps && quiet < 3;) {
    const std::int64_t block = std::min(options.check_interval, options.max_settling_steps - outcome.steps);
    simulation.run_steps(static_cast<std::uint64_t>(block));
    outcome.steps += block;
    quiet = kinetic_energy(simulation) < threshold ? quiet + 1 : 0;
    outcome.settled = quiet >= 3;
  }
  outcome.kinetic_energy = kinetic_energy(simulation);
  outcome.time_step = simulation.time_step();
  outcome.simulated_time = simulation.time();
  const dem::Particles& settled = simulation.particles();
  std::vector<dem::BallDefinition> kept;
  std::vector<std::int64_t> slot(balls.size(), -1);  // ids are the indices of `balls`
  for (std::size_t i = 0; i < settled.size(); ++i) slot[static_cast<std::size_t>(settled.id[i])] = static_cast<std::int64_t>(i);
  for (std::size_t id = 0; id < balls.size(); ++id) {
    if (slot[id] < 0) continue;
    balls[id].position = settled.position[static_cast<std::size_t>(slot[id])];
    kept.push_back(balls[id]);
  }
  outcome.escaped = static_cast<std::int64_t>(balls.size() - kept.size());
  balls = std::move(kept);
  return outcome;
}

// Largest overlap of a ball with either surface, relative to its radius (a centre on the
// wrong side counts as more than its radius).
double max_relative_wall_overlap(const ReleaseVolume& release, const std::vector<dem::BallDefinition>& balls) {
  double worst = 0.0;
  for (const auto& ball : balls) {
    const Vector3& centre = ball.position;
    const double bottom = detail::surface_height(release.lower, centre.x(), centre.y());
    const double top = detail::surface_height(*release.upper, centre.x(), centre.y());
    if (!(centre.z() > bottom && centre.z() < top)) {
      worst = std::max(worst, 2.0);
      continue;
    }
    for (const dem::HeightGrid* surface : {&release.lower, release.upper}) {
      const double distance = detail::distance_to_surface(*surface, centre, ball.radius);
      if (distance < ball.radius) worst = std::max(worst, (ball.radius - std::max(distance, 0.0)) / ball.radius);
    }
  }
  return worst;
}

std::int64_t centres_outside(const ReleaseVolume& release, const std::vector<dem::BallDefinition>& balls) {
  std::int64_t outside = 0;
  for (const auto& ball : balls) {
    const std::int64_t cell = detail::cell_at(*release.upper, ball.position.x(), ball.position.y());
    outside += (cell < 0 || !(*release.mask)[static_cast<std::size_t>(cell)]) ? 1 : 0;
  }
  return outside;
}

// Density scale, porosity and the mass check (relative 1e-12).
void conserve_mass(const ReleaseVolume& release, const PackingOptions& options, PackingResult& result) {
  result.ball_volume = ball_volume_of(result.balls);
  result.density_scale = release.volume / result.ball_volume;
  result.porosity = 1.0 - result.ball_volume / release.volume;
  result.ball_density = result.density_scale * options.rock_density;
  CompensatedSum mass;
  for (auto& ball : result.balls) {
    ball.density = result.ball_density;
    ball.velocity = Vector3::Zero();
    ball.spin = Vector3::Zero();
    mass.add(dem::sphere_mass(ball.radius, ball.density));
  }
  result.total_mass = mass.value();
  const double expected = release.volume * options.rock_density;
  if (!(std::abs(result.total_mass - expected) <= 1e-12 * expected)) {
    throw std::logic_error(fmt::format("pack_release_volume: ball mass {} kg differs from rock mass {} kg", result.total_mass,
                                       expected));
  }
}

std::string packing_summary(const PackingResult& result, double minimum_radius, double maximum_radius) {
  std::string rounds;
  for (const std::int64_t placed : result.placed_per_round) {
    if (!rounds.empty()) rounds += '+';
    rounds += std::to_string(placed);
  }
  return fmt::format(
      "packed {} balls (r {:.3g}-{:.3g} m{}) into {:.6g} m³ over {} cells: porosity {:.3f}, density x{:.4f} ({:.1f} kg/m³), "
      "{}{} rounds ({}), {} steps of {:.3g} s, KE {:.3g} J ({}), max overlap {:.3f} % (walls {:.3f} %){}, {:.2f} s",
      result.ball_count, minimum_radius, maximum_radius,
      result.target_count > 0 ? fmt::format(", target {}{}", result.target_count, result.target_met ? "" : " NOT MET") : "",
      result.release_volume, result.release_cell_count, result.porosity, result.density_scale, result.ball_density,
      result.heap_placed > 0 ? fmt::format("heap {} kept of {}, ", result.heap_kept, result.heap_placed) : "", result.rounds,
      rounds, result.settling_steps, result.time_step, result.final_kinetic_energy,
      result.settled ? "settled" : "step limit", 100.0 * result.max_relative_overlap, 100.0 * result.max_relative_wall_overlap,
      result.escaped_count + result.centres_outside_release > 0
          ? fmt::format(", {} escaped, {} outside", result.escaped_count, result.centres_outside_release)
          : "",
      result.seconds);
}

// Everything a settling round needs besides the balls.
struct Stage {
  const ReleaseVolume& release;
  const PackingOptions& options;
  ConfinementWalls walls;
  dem::Box domain;
};

// One settling with the density that makes the balls weigh `volume` (m³) of rock, and the
// default contact setup for a column `thickness` (m) deep unless the options give one.
void run_settling(const Stage& stage, const std::vector<dem::Wall>& walls, double thickness, double volume,
                  PackingState& state, PackingResult& result) {
  const double density = volume / ball_volume_of(state.balls) * stage.options.rock_density;
  const dem::ContactSetup setup = stage.options.contact ? *stage.options.contact
                                                        : default_packing_contact_setup(stage.options, thickness, density);
  result.normal_stiffness = setup.ball_ball.normal_stiffness;
  const SettlingOutcome outcome = settle(state.balls, density, walls, setup, stage.domain, stage.options);
  result.settling_steps += outcome.steps;
  result.settled_time += outcome.simulated_time;
  result.time_step = outcome.time_step;
  result.final_kinetic_energy = outcome.kinetic_energy;
  result.settled = outcome.settled;
  result.escaped_count += outcome.escaped;
}

// The release volume with its top raised by `height` (m) over the release cells.
ReleaseVolume raised_release(const ReleaseVolume& release, const dem::HeightGrid& raised) {
  ReleaseVolume heap = release;
  heap.upper = &raised;
  double volume = 0.0;
  for (std::size_t slot = 0; slot < release.cells.size(); ++slot) {
    const auto cell = static_cast<std::size_t>(release.cells[slot]);
    volume += (raised.elevations[cell] - release.lower.elevations[cell]) * raised.cell_area();
    heap.cumulative_volume[slot] = volume;
  }
  heap.volume = volume;
  return heap;
}

// Overfilling: balls placed up to `height` (m) above the terrain settle between the detachment
// and the rim walls without the cap; those not wholly under the terrain (within 1 % of their
// radius) or not over a release cell are then removed, and the cap rounds fill what is left.
void settle_heap(const Stage& stage, double height, PackingState& state, std::mt19937_64& generator, PackingResult& result) {
  dem::HeightGrid raised = *stage.release.upper;
  for (const std::int64_t cell : stage.release.cells) raised.elevations[static_cast<std::size_t>(cell)] += height;
  const ReleaseVolume heap = raised_release(stage.release, raised);
  result.heap_placed = place_round(heap, stage.options, state, generator);
  if (result.heap_placed == 0) return;
  run_settling(stage, {stage.walls.detachment, stage.walls.rim}, stage.release.maximum_thickness + height, heap.volume, state,
               result);
  const dem::HeightGrid& terrain = *stage.release.upper;
  std::vector<dem::BallDefinition> kept;
  for (const auto& ball : state.balls) {
    const Vector3& centre = ball.position;
    const double clearance = 0.99 * ball.radius;
    const std::int64_t cell = detail::cell_at(terrain, centre.x(), centre.y());
    if (cell < 0 || !(*stage.release.mask)[static_cast<std::size_t>(cell)]) continue;
    if (!(centre.z() + clearance <= detail::surface_height(terrain, centre.x(), centre.y()))) continue;
    if (detail::distance_to_surface(terrain, centre, ball.radius) >= clearance) kept.push_back(ball);
  }
  state.balls = std::move(kept);
  result.heap_kept = static_cast<std::int64_t>(state.balls.size());
}

}  // namespace

dem::ContactSetup default_packing_contact_setup(const PackingOptions& options, double maximum_thickness, double ball_density) {
  const double minimum_radius = options.radii.empty() ? options.minimum_radius
                                                      : *std::min_element(options.radii.begin(), options.radii.end());
  const double maximum_radius = options.radii.empty() ? options.maximum_radius
                                                      : *std::max_element(options.radii.begin(), options.radii.end());
  // N: weight of the full rock column over a bottom ball's footprint (bulk density = rock
  // density), or of the heaviest ball alone where the packing is sparse.
  const double column_force = options.rock_density * options.gravity * maximum_thickness * 4.0 * maximum_radius * maximum_radius;
  const double ball_weight = dem::sphere_mass(maximum_radius, ball_density) * options.gravity;
  const double contact_stiffness = std::max(column_force, ball_weight) / (options.design_relative_overlap * minimum_radius);  // N/m
  dem::ContactSetup setup;
  setup.normal_law = "linear";
  setup.tangential_law = "coulomb_spring";
  setup.rolling_spring = options.rolling_friction > 0.0;
  for (dem::ContactFamilyParameters* family : {&setup.ball_ball, &setup.ball_wall}) {
    family->friction = options.friction;
    family->rolling_friction = options.rolling_friction;
  }
  setup.ball_ball.normal_stiffness = 2.0 * contact_stiffness;  // per ball: two in series give contact_stiffness
  setup.ball_ball.shear_stiffness = 0.4 * setup.ball_ball.normal_stiffness;
  setup.ball_wall.normal_stiffness = 2.0 * contact_stiffness;  // a wall is rigid: the ball's own spring
  setup.ball_wall.shear_stiffness = 0.4 * setup.ball_wall.normal_stiffness;
  return setup;
}

PackingResult pack_release_volume(const dem::HeightGrid& terrain, const dem::HeightGrid& detachment,
                                  const std::vector<std::uint8_t>& release_mask, const PackingOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  validate_options(options);
  const ReleaseVolume release = describe_release(terrain, detachment, release_mask);
  std::mt19937_64 generator(options.seed);
  PackingState state = initial_state(options, generator);
  require(release.maximum_thickness >= 2.0 * state.minimum_radius,
          fmt::format("release too thin for r_min: maximum thickness {} m < 2 r_min = {} m", release.maximum_thickness,
                      2.0 * state.minimum_radius));
  const double heap_height = state.unlimited ? options.overfill_ratio * release.maximum_thickness : 0.0;  // m
  const Stage stage{release, options, confinement_walls(release, heap_height + 2.0 * state.maximum_radius),
                    settling_domain(release, heap_height + 10.0 * state.maximum_radius)};

  PackingResult result;
  result.target_count = options.radii.empty() ? options.target_count : static_cast<std::int64_t>(options.radii.size());
  result.release_cell_count = static_cast<std::int64_t>(release.cells.size());
  result.release_volume = release.volume;
  result.maximum_thickness = release.maximum_thickness;
  bool needs_settling = false;  // the heap was trimmed and has not settled under the cap yet
  if (heap_height > 0.0) {
    settle_heap(stage, heap_height, state, generator, result);
    needs_settling = true;
  }
  for (int round = 0; round < options.fill_rounds; ++round) {
    const std::int64_t placed = place_round(release, options, state, generator);
    if (placed == 0 && !needs_settling) break;
    result.placed_per_round.push_back(placed);
    run_settling(stage, {stage.walls.detachment, stage.walls.cap}, release.maximum_thickness, release.volume, state, result);
    needs_settling = false;
    if ((!state.unlimited && state.pending.empty()) || placed == 0) break;
  }
  require(!state.balls.empty(), fmt::format("no ball of radius >= {} m fits in the release volume", state.minimum_radius));
  result.rounds = static_cast<std::int64_t>(result.placed_per_round.size());
  result.balls = std::move(state.balls);
  result.ball_count = static_cast<std::int64_t>(result.balls.size());
  result.target_met = state.unlimited || (state.pending.empty() && result.escaped_count == 0);
  conserve_mass(release, options, result);
  result.max_relative_overlap = detail::max_relative_ball_overlap(result.balls);
  result.max_relative_wall_overlap = max_relative_wall_overlap(release, result.balls);
  result.centres_outside_release = centres_outside(release, result.balls);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.summary = packing_summary(result, state.minimum_radius, state.maximum_radius);
  return result;
}

}  // namespace talus::mesh
