// A terrain-driven scene made ready for the run-out: the inputs ingested onto
// one grid, the sliding surface (the detachment inside the release area, the
// terrain outside) meshed as the wall, and the release volume filled with
// balls that settled under the cap. Under the water, the bed is the
// bathymetry raster where [water] gives one (else the DTM). The cap itself is not part of the
// run-out: deleting it is the release (paper 3.1), so the run starts at the
// moment of release.
#pragma once

#include "dem/particles.hpp"
#include "dem/simulation.hpp"
#include "dem/walls.hpp"
#include "ingest/terrain_ingest.hpp"
#include "pipeline/config.hpp"

#include <string>
#include <vector>

namespace talus::pipeline {

struct TerrainScene {
  std::vector<dem::BallDefinition> balls;  // settled, with the scaled density
  std::vector<dem::Wall> walls;            // the sliding surface
  dem::Box domain;                         // the terrain's footprint, generous in z
  std::vector<std::string> report_lines;   // ingest, mesh and packing summaries for the log
  ingest::TerrainInputs inputs;            // the common grid, its CRS and the water body (for the coupling)
};

// Throws InputError naming the key or file for bad input.
TerrainScene build_terrain_scene(const SceneConfig& config, int threads);

}  // namespace talus::pipeline
