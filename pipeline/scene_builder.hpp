// Turns a validated scene configuration into a ready-to-step engine: balls,
// walls (planes, or meshes read through the mesh stage), the contact setup
// and only the effects the scene names. Engine-level refusals (a time step
// over the stable limit, a sag too large for the balls) become InputErrors
// that name the config key. The water-entry coupling is added here too.
#pragma once

#include "dem/simulation.hpp"
#include "pipeline/config.hpp"
#include "pipeline/water_coupling.hpp"

#include <memory>
#include <optional>

namespace talus::pipeline {

dem::ContactSetup contact_setup_from(const SceneConfig& config);

// Builds the whole engine; throws InputError for bad input. With `water`, a
// terrain scene with a water body and [effects.water] gets the water-entry
// effects and *water what the run needs to write the source (else nullopt);
// the log says which.
std::unique_ptr<dem::Simulation> build_simulation(const SceneConfig& config, int threads,
                                                  std::optional<WaterCoupling>* water = nullptr);

}  // namespace talus::pipeline
