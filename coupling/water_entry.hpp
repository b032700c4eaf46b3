// Water entry (issue 5): the effects that watch balls cross the surface of
// the scene's water body and what happens to them after. Registered in the
// engine's effect registry from here (register_coupling_effects), so a scene
// names them like the engine's own effects and an effect that is off is never
// constructed:
//   water_entry   (after-step hook) records each ball's first entry as an
//                 event and, by default, removes the ball (reason "water") as
//                 the paper counts the mass reaching the water (Figs. 8-11);
//   water_forces  (body-force and force-modifier hooks) buoyancy and
//                 quadratic drag on the part of a ball under water, only when
//                 the scene lets balls continue below the surface.
#pragma once

#include "coupling/water_body.hpp"
#include "dem/effects.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace talus::coupling {

// When a ball has entered: its centre, or its lowest point (centre - radius),
// at or below the water level, over a wet cell.
enum class EntryRule { centre, lowest_point };

struct WaterEntryEvent {
  double time = 0.0;                           // s since release (end of the step it was seen)
  std::int64_t id = 0;                         // the ball's stable id
  dem::Vector3 position = dem::Vector3::Zero();  // m, centre
  double radius = 0.0;                         // m
  double mass = 0.0;                           // kg
  double volume = 0.0;                         // m³, solid volume: mass / material density
  dem::Vector3 velocity = dem::Vector3::Zero();  // m/s
  dem::Vector3 spin = dem::Vector3::Zero();      // rad/s
};

// The events of a run, filled by the water_entry effect and read by whoever
// writes the source files (shared: the Simulation owns the effect).
struct WaterEntryRecord {
  std::vector<WaterEntryEvent> events;  // in time order
};

struct WaterEntrySettings {
  std::shared_ptr<const WaterBody> body;
  EntryRule rule = EntryRule::centre;
  bool remove = true;                    // false: balls continue under water
  std::vector<double> material_densities;  // kg/m³ by Particles::material, for the solid volume
  std::shared_ptr<WaterEntryRecord> record;
};

struct WaterForcesSettings {
  std::shared_ptr<const WaterBody> body;
  std::vector<double> material_densities;  // kg/m³ by Particles::material, for the solid volume
  double water_density = 1000.0;           // kg/m³
  double drag_coefficient = 0.47;          // C_d of a sphere
  dem::Vector3 gravity{0.0, 0.0, -9.81};   // m/s²
};

// Fraction of a sphere of radius r below a plane that its lowest point lies
// `depth` under (m): the cap volume pi h²(3r - h)/3 over 4/3 pi r³, h = depth
// clamped to [0, 2r].
double submerged_fraction(double depth, double radius);
// Its integral over depth divided by r, so that the buoyancy potential of a
// ball of solid volume V is rho_w g V r integral_fraction: 0 above water, h - r
// over r when fully under (the potential of the upward force rho_w g V).
double submerged_fraction_integral(double depth, double radius);

// The effects themselves (also reachable by name through the registry).
std::unique_ptr<dem::Effect> make_water_entry(WaterEntrySettings settings);
std::unique_ptr<dem::Effect> make_water_forces(WaterForcesSettings settings);

// Adds "water_entry" (object parameter "settings": WaterEntrySettings) and
// "water_forces" ("settings": WaterForcesSettings) to the engine's registry;
// idempotent and thread-safe.
void register_coupling_effects();

}  // namespace talus::coupling
