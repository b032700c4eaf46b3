// Turns the release volume into balls: the rock between the detachment
// surface and the terrain over the release area (its volume computed from the
// rasters, as ingest reports it) is filled by random sequential placement of
// non-overlapping balls, which then settle under gravity with local damping
// (by default first as a heap overfilled above the terrain, held by rim walls
// and trimmed to the terrain), then between the detachment wall and the cap;
// placement and settling alternate so freed space is filled again. Ball density
// is scaled so that the total ball mass equals rock volume × rock density.
// Takes plain grids and a mask, so mesh/ does not depend on ingest. No CGAL
// in this stage's part (the walls come from terrain_mesh.hpp).
#pragma once

#include "dem/contact_setup.hpp"
#include "dem/height_grid.hpp"
#include "dem/particles.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace talus::mesh {

struct PackingOptions {
  double minimum_radius = 0.0;  // m, r_min > 0
  double maximum_radius = 0.0;  // m, r_max >= r_min
  // Optional radius distribution: maps u uniform in [0, 1) to a radius in
  // [r_min, r_max] (a quantile function). Empty: uniform in [r_min, r_max].
  std::function<double(double)> radius_quantile;
  // Optional explicit radii (m), placed in this order (largest first when
  // largest_first); overrides target_count, r_min and r_max (taken from the list).
  std::vector<double> radii;
  std::int64_t target_count = 0;   // balls; 0: as many as fit
  bool largest_first = true;       // with a target count or explicit radii: place the largest first
  double rock_density = 2650.0;    // kg/m³ of the intact rock
  std::uint64_t seed = 1;          // std::mt19937_64 seed; same seed, same balls
  std::int64_t max_consecutive_failures = 20000;  // rejected candidates in a row that end a placement round
  int fill_rounds = 3;             // placement + settling rounds under the cap (>= 1)
  // Without a target count or explicit radii: first place balls up to this ×
  // the maximum thickness above the terrain, settle that heap between the
  // detachment and vertical rim walls (no cap), and keep the balls wholly
  // under the terrain; the cap rounds then fill the gaps. Far denser than
  // placement under the cap alone. 0: off.
  double overfill_ratio = 1.5;

  // Settling. Contact parameters: empty gives default_packing_contact_setup().
  std::optional<dem::ContactSetup> contact;
  double design_relative_overlap = 0.0025;  // default stiffness: column-weight overlap / r_min it aims at
  double friction = 0.1;                    // Coulomb coefficient of the default setup (low: denser packing)
  // Rolling friction mu_r of the default setup's rolling spring (0: none). Without it,
  // spheres on a floor roll on forever and the kinetic energy never falls.
  double rolling_friction = 0.05;
  double local_damping = 0.7;               // coefficient in [0, 1)
  double gravity = 9.81;                    // m/s², along -z
  std::int64_t max_settling_steps = 200000; // per round
  std::int64_t check_interval = 100;        // steps between kinetic-energy checks
  // Settled when the translational kinetic energy stays below this × Σ m g r
  // (the work of lifting every ball by its radius) for three checks in a row.
  // Rotation is left out: the contact laws have no twisting resistance, so a
  // ball spinning about its contact normal spins on without moving.
  double kinetic_energy_ratio = 1e-6;
  double safety_factor = 0.2;               // time step as a fraction of the critical step
  int threads = 1;                          // OpenMP threads of the settling (0: OpenMP's default)
};

struct PackingResult {
  std::vector<dem::BallDefinition> balls;  // settled positions (m), radii (m), scaled density (kg/m³), at rest
  std::int64_t ball_count = 0;
  std::int64_t target_count = 0;           // 0: as many as fit
  bool target_met = true;                  // false: fewer balls fitted than asked for
  std::int64_t release_cell_count = 0;
  double release_volume = 0.0;             // m³, Σ max(terrain − detachment, 0) × cell area over release cells
  double maximum_thickness = 0.0;          // m, over release cells
  double ball_volume = 0.0;                // m³, Σ 4/3 π r³
  double porosity = 0.0;                   // 1 − ball volume / release volume
  double density_scale = 0.0;              // release volume / ball volume (ball density = scale × rock density)
  double ball_density = 0.0;               // kg/m³, scale × rock density
  double total_mass = 0.0;                 // kg, Σ ball masses = release volume × rock density
  std::int64_t heap_placed = 0;            // balls placed in the overfilled heap (0: no heap)
  std::int64_t heap_kept = 0;              // of those, wholly under the terrain after it settled
  std::vector<std::int64_t> placed_per_round;  // in the rounds under the cap
  std::int64_t rounds = 0;
  std::int64_t settling_steps = 0;         // all rounds
  double time_step = 0.0;                  // s, of the last round
  double settled_time = 0.0;               // s, simulated, all rounds
  double final_kinetic_energy = 0.0;       // J, translation, end of the last settling
  bool settled = false;                    // last round ended below the kinetic-energy threshold
  double normal_stiffness = 0.0;           // N/m, ball-ball (per ball) of the last round's setup
  double max_relative_overlap = 0.0;       // max over ball-ball contacts of overlap / min(r_i, r_j)
  double max_relative_wall_overlap = 0.0;  // max over balls of overlap with either surface / r
  std::int64_t escaped_count = 0;          // balls removed by the settling domain (confinement leak)
  std::int64_t centres_outside_release = 0;  // settled centres not over a release cell
  double seconds = 0.0;                    // wall-clock, whole packing
  std::string summary;                     // one line
};

// The linear contact setup used when options.contact is empty, rebuilt each
// round for that round's ball density (kg/m³): the stiffness keeps the
// overlap of a bottom ball at design_relative_overlap × r_min under the
// larger of the weight of the full column (rock density × g × maximum
// thickness (m) over a (2 r_max)² footprint) and the weight of the heaviest
// ball; ball-ball contacts have that stiffness (each ball twice that, two in
// series), ball-wall contacts twice it (the wall is rigid: the ball's own
// spring); shear = 0.4 × normal; friction and rolling friction from the options.
dem::ContactSetup default_packing_contact_setup(const PackingOptions& options, double maximum_thickness,
                                                double ball_density);

// Fills the release volume. `terrain` and `detachment` share one grid
// geometry; `release_mask` has one entry per cell (nonzero = release). Throws
// std::invalid_argument naming the violated constraint (radii, density,
// damping, grid shapes, empty release mask, release too thin for r_min, no
// ball fitting) and dem::NumericalError if the settling blows up.
PackingResult pack_release_volume(const dem::HeightGrid& terrain, const dem::HeightGrid& detachment,
                                  const std::vector<std::uint8_t>& release_mask, const PackingOptions& options);

}  // namespace talus::mesh
