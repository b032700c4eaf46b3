// Turns a validated scene configuration into a ready-to-step engine: balls,
// walls (planes, or meshes read through the mesh stage), the contact setup
// and only the effects the scene names. Engine-level refusals (a time step
// over the stable limit, a sag too large for the balls) become InputErrors
// that name the config key.
#pragma once

#include "dem/simulation.hpp"
#include "pipeline/config.hpp"

#include <memory>

namespace talus::pipeline {

dem::ContactSetup contact_setup_from(const SceneConfig& config);

// Builds the whole engine; throws InputError for bad input.
std::unique_ptr<dem::Simulation> build_simulation(const SceneConfig& config, int threads);

}  // namespace talus::pipeline
