// Cache of packed and settled release volumes. Packing is the costly stage
// before a run-out, and scenarios that differ only in run-out parameters
// (friction, damping, duration, ...) start from the same settled balls. The
// key is a hash of what the packing depends on: the ingested grids (terrain,
// detachment, release mask, their geometry and CRS), the packing options and
// the Talus version; so a changed DTM, release area or radius re-packs.
#pragma once

#include "dem/height_grid.hpp"
#include "dem/particles.hpp"
#include "mesh/release_packing.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace talus::pipeline {

// FNV-1a 64-bit hash of the packing's inputs.
std::uint64_t release_cache_key(const dem::HeightGrid& terrain, const dem::HeightGrid& detachment,
                                const std::vector<std::uint8_t>& release_mask, const std::string& crs_wkt,
                                const mesh::PackingOptions& options);

struct CachedRelease {
  std::vector<dem::BallDefinition> balls;
  std::string summary;
};

// The cached balls for the key, if the cache folder holds a complete entry.
std::optional<CachedRelease> load_cached_release(const std::filesystem::path& cache_directory, std::uint64_t key);

// Stores an entry (written under a temporary name and renamed: never partial).
void store_cached_release(const std::filesystem::path& cache_directory, std::uint64_t key, const CachedRelease& release);

}  // namespace talus::pipeline
