// From a scene's [terrain] and [water] tables to the ingest stage: the
// IngestRequest they describe and a one-line summary of what was read, so
// that `talus validate` (and later `talus run`) check terrain inputs the same
// way. IngestError becomes InputError (exit code 2) here.
#pragma once

#include "ingest/terrain_ingest.hpp"
#include "pipeline/config.hpp"

#include <string>

namespace talus::pipeline {

// The request for config.terrain (which must be set) and config.water.
ingest::IngestRequest terrain_ingest_request(const SceneConfig& config);

// ingest_terrain on the scene's request; throws InputError with the ingest message.
ingest::TerrainInputs ingest_scene_terrain(const SceneConfig& config);

// E.g. "terrain: 111 x 111 cells of 89.99 m in UTM Zone 25, Southern Hemisphere;
// release 1200 cells, 4.3e+05 m³ (thickness 0.2 to 31.0 m); water at 0 m on 2210 cells".
std::string summarize_terrain(const ingest::TerrainInputs& inputs);

}  // namespace talus::pipeline
