// The stage cache: packed and settled release volumes, and sliding-surface
// meshes. Packing is the costly stage before a run-out, meshing the next, and
// scenarios that differ only in run-out parameters (friction, damping,
// duration, ...) start from the same mesh and settled balls. Each key is a
// hash of what the stage depends on, plus the Talus version and the engine
// fingerprint (a hash of the dem/ and mesh/ code and of the build settings,
// scripts/engine-fingerprint.cmake: a packing settled by another engine
// differs in its last bits, so it is not reused by this one): for the packing
// the ingested grids (terrain, detachment, release mask, their geometry and
// CRS) and the packing options, so a changed DTM, release area or radius
// re-packs; for the mesh the sliding-surface grid, the cells kept at full
// resolution and the tolerance, so a changed DTM or tolerance re-meshes.
#pragma once

#include "dem/height_grid.hpp"
#include "dem/particles.hpp"
#include "dem/triangle_mesh.hpp"
#include "mesh/release_packing.hpp"
#include "pipeline/build_identity.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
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

// An exclusive lock (flock) on one cache entry, held while the entry is
// looked up and, when missing, computed and stored: parallel scenario
// processes then compute each entry once and the others reuse it. Without a
// writable cache folder there is no lock (and no cache).
class CacheEntryLock {
 public:
  CacheEntryLock(const std::filesystem::path& cache_directory, const std::string& entry_name);
  ~CacheEntryLock();
  CacheEntryLock(const CacheEntryLock&) = delete;
  CacheEntryLock& operator=(const CacheEntryLock&) = delete;

 private:
  int descriptor_ = -1;
};

// FNV-1a 64-bit hash of the mesher's inputs.
std::uint64_t mesh_cache_key(const dem::HeightGrid& surface, const std::vector<std::uint8_t>& keep_full_resolution,
                             double vertical_tolerance, std::int64_t max_triangle_count);

struct CachedMesh {
  dem::TriangleMesh mesh;
  std::string summary;  // the mesher's one-line report
};

// The cached mesh for the key, if the cache folder holds a complete entry (exact doubles).
std::optional<CachedMesh> load_cached_mesh(const std::filesystem::path& cache_directory, std::uint64_t key);
void store_cached_mesh(const std::filesystem::path& cache_directory, std::uint64_t key, const CachedMesh& mesh);

}  // namespace talus::pipeline
