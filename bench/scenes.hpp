// The benchmark scenes (internal to bench/): the slope of the run-out issue
// and the dense pile, built in code with the engine's own types. A scene is
// everything Simulation's constructor takes, plus how many steps to settle
// (untimed) and to time.
#pragma once

#include "bench/benchmarks.hpp"
#include "dem/contact_setup.hpp"
#include "dem/effects.hpp"
#include "dem/particles.hpp"
#include "dem/simulation.hpp"
#include "dem/walls.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace talus::bench {

struct Scene {
  std::string description;               // one line, printed before the figures
  dem::Particles particles;
  std::vector<dem::Wall> walls;
  dem::ContactSetup contact;
  std::vector<std::unique_ptr<dem::Effect>> effects;
  dem::SimulationSettings settings;
  long settle_steps = 0;                 // run before the timing starts
  long timed_steps = 0;
};

// Rolling resistance of the benchmark scenes: the sag law of Poisel & Preh
// (effect "rolling_resistance") with this sag, or the rolling spring part of
// the contact law (PFC rrlinear) with this coefficient.
inline constexpr double bench_sag = 0.05;               // m
inline constexpr double bench_rolling_friction = 0.1;   // mu_r of the rolling spring

enum class RollingModel { sag_effect, rolling_spring };

inline constexpr double bench_gravity = 9.81;  // m/s^2, along -z in both scenes

// Contact parameters shared by both scenes (see bench/RESULTS.md): linear
// 5e8 / 4e8 N/m contacts, friction 0.5, restitution 0.5, rolling resistance;
// `options.disabled_effects` may switch off rolling_resistance, shear_spring
// and viscous_damping. Throws std::invalid_argument for an unknown name.
dem::ContactSetup bench_contact_setup(const BenchmarkOptions& options, RollingModel rolling);
std::vector<std::unique_ptr<dem::Effect>> bench_effects(const BenchmarkOptions& options, RollingModel rolling);

// Uniform double in [0, 1) from a 64-bit generator, the same on every
// standard library (std::uniform_real_distribution is not).
double unit_random(std::uint64_t& state);

// The slope: 30 degree plane 200 m long, 100 m wide (400 triangles) and a
// flat run-out 100 m long (400 triangles), both as ASCII STL read back
// through mesh/ (unless built without mesh IO); a block of 10,362 balls,
// about options.scale times that (in plan; the scene widened as needed).
Scene make_slope_scene(const BenchmarkOptions& options, RollingModel rolling);
// The pile: about 9,400 balls dropped into a 25 m x 25 m box of five planes,
// settled 40,000 steps, then 20,000 steps timed. On the exact lattice the
// balls land in 361 columns that stay standing (their contacts are all
// vertical); `jitter` (m) moves each ball sideways by up to that much in x
// and y, which topples them into a real heap.
Scene make_pile_scene(const BenchmarkOptions& options, RollingModel rolling, double jitter = 0.0);

// The two triangle meshes of the slope scene, built in code (width in m, y from 0).
dem::TriangleMesh slope_mesh(double width = 100.0);
dem::TriangleMesh runout_mesh(double width = 100.0);

struct TimedRun {
  std::size_t balls_at_start = 0, balls_at_end = 0;
  long steps = 0;
  double setup_seconds = 0, settle_seconds = 0, seconds = 0;
  double particle_steps = 0;             // sum over timed steps of the balls present
  std::uint64_t rebuilds = 0;            // during the timed steps
  std::uint64_t fused_half_kicks = 0;    // timed steps whose second half-kick was done in the next step's first half-step
  std::uint64_t kicks_in_force_team = 0; // timed steps whose second half-kick ran in the contact model's team
  std::uint64_t first_half_steps_in_force_team = 0;  // timed steps whose first half-step ran in the last step's contact team
  double mean_ball_ball_contacts = 0, mean_ball_wall_contacts = 0;  // per step, timed steps
  double mean_pairs = 0;                 // ball-ball pairs in the neighbour lists, per step
  double position_checksum = 0;          // sum of all coordinates at the end: equal runs give equal sums
  double kinetic_energy = 0;             // J, at the end
  double particle_steps_per_second() const { return particle_steps / seconds; }
  double nanoseconds_per_particle_step() const { return 1e9 * seconds / particle_steps; }
};

// Writes the scene as a LIGGGHTS-PUBLIC 3.8 input deck into `directory`: in.talus, balls.data and
// one STL file per mesh wall (bench/liggghts_deck.cpp says what is translated and how). Throws
// std::invalid_argument for what the deck cannot express, naming what it supports, and for a
// directory or file it cannot create, naming it.
void write_liggghts_deck(const Scene& scene, const BenchmarkOptions& options, const std::filesystem::path& directory);

// The command line's run options put into the scene: threads, and where given (the option not at
// its "the benchmark's own" value) the settling steps, skin, sort interval and timed steps.
void apply_run_options(Scene& scene, const BenchmarkOptions& options);

// `steps` steps as the engine's callers run many (run_steps, which fuses each step's second
// half-kick into the next step's first half-step where it can), or, where `step_by_step`, one
// step() at a time, as the pipeline's run loop does (it reads the state after every step).
void advance(dem::Simulation& simulation, long steps, bool step_by_step);

// Builds the simulation from the scene (apply_run_options first), settles it, times the stepping.
TimedRun time_scene(Scene scene, const BenchmarkOptions& options);

}  // namespace talus::bench
