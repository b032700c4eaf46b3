// See release_cache.hpp. A release entry is a text file: a header line, the
// packing summary, then one line per ball with 17 significant digits (exact
// doubles). A mesh entry is binary: a header line, the mesh summary line, the
// vertex and triangle counts, then the raw vertex doubles and index triples.
#include "pipeline/release_cache.hpp"

#include "pipeline/atomic_file.hpp"

#include <fmt/format.h>

#include <cstring>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <fstream>
#include <sstream>

namespace talus::pipeline {

namespace {

class Fnv1a {
 public:
  void bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) hash_ = (hash_ ^ p[i]) * 1099511628211ull;
  }
  template <class T>
  void value(const T& v) { bytes(&v, sizeof v); }
  void text(const std::string& s) {
    value(s.size());
    bytes(s.data(), s.size());
  }
  std::uint64_t result() const { return hash_; }

 private:
  std::uint64_t hash_ = 14695981039346656037ull;
};

void hash_grid(Fnv1a& h, const dem::HeightGrid& grid) {
  h.value(grid.origin_x);
  h.value(grid.origin_y);
  h.value(grid.dx);
  h.value(grid.dy);
  h.value(grid.width);
  h.value(grid.height);
  h.bytes(grid.elevations.data(), grid.elevations.size() * sizeof(double));
}

std::filesystem::path entry_path(const std::filesystem::path& directory, std::uint64_t key) {
  return directory / fmt::format("release-{:016x}.txt", key);
}

constexpr const char* header = "talus packed release v1";

}  // namespace

std::uint64_t release_cache_key(const dem::HeightGrid& terrain, const dem::HeightGrid& detachment,
                                const std::vector<std::uint8_t>& release_mask, const std::string& crs_wkt,
                                const mesh::PackingOptions& options) {
  Fnv1a h;
  h.text(TALUS_VERSION);
  h.text(std::string(engine_fingerprint()));
  h.text(crs_wkt);
  hash_grid(h, terrain);
  hash_grid(h, detachment);
  h.bytes(release_mask.data(), release_mask.size());
  h.value(options.minimum_radius);
  h.value(options.maximum_radius);
  h.value(options.target_count);
  h.value(options.rock_density);
  h.value(options.seed);
  h.value(options.max_settling_steps);
  h.value(options.safety_factor);
  h.value(options.threads);  // settling is reproducible for a given thread count only
  h.value(options.radii.size());
  if (!options.radii.empty()) h.bytes(options.radii.data(), options.radii.size() * sizeof(double));
  return h.result();
}

std::optional<CachedRelease> load_cached_release(const std::filesystem::path& cache_directory, std::uint64_t key) {
  std::ifstream stream(entry_path(cache_directory, key));
  if (!stream) return std::nullopt;
  std::string line;
  if (!std::getline(stream, line) || line != header) return std::nullopt;
  CachedRelease release;
  std::size_t count = 0;
  if (!(stream >> count)) return std::nullopt;
  std::getline(stream, line);
  std::getline(stream, release.summary);
  for (std::size_t b = 0; b < count; ++b) {
    dem::BallDefinition ball;
    if (!(stream >> ball.position.x() >> ball.position.y() >> ball.position.z() >> ball.radius >> ball.density)) return std::nullopt;
    release.balls.push_back(ball);
  }
  return release;
}

void store_cached_release(const std::filesystem::path& cache_directory, std::uint64_t key, const CachedRelease& release) {
  std::filesystem::create_directories(cache_directory);
  AtomicFile file(entry_path(cache_directory, key));
  file.stream() << header << '\n' << release.balls.size() << '\n' << release.summary << '\n';
  for (const auto& ball : release.balls)
    file.stream() << fmt::format("{:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", ball.position.x(), ball.position.y(), ball.position.z(),
                                 ball.radius, ball.density);
  file.commit();
}

CacheEntryLock::CacheEntryLock(const std::filesystem::path& cache_directory, const std::string& entry_name) {
  std::error_code error;
  std::filesystem::create_directories(cache_directory, error);
  if (error) return;
  descriptor_ = ::open((cache_directory / (entry_name + ".lock")).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (descriptor_ >= 0 && ::flock(descriptor_, LOCK_EX) != 0) {
    ::close(descriptor_);
    descriptor_ = -1;
  }
}

CacheEntryLock::~CacheEntryLock() {
  if (descriptor_ < 0) return;
  ::flock(descriptor_, LOCK_UN);
  ::close(descriptor_);
}

std::uint64_t mesh_cache_key(const dem::HeightGrid& surface, const std::vector<std::uint8_t>& keep_full_resolution,
                             double vertical_tolerance, std::int64_t max_triangle_count) {
  Fnv1a h;
  h.text(TALUS_VERSION);
  h.text(std::string(engine_fingerprint()));
  h.text("sliding surface mesh");
  hash_grid(h, surface);
  h.value(keep_full_resolution.size());
  h.bytes(keep_full_resolution.data(), keep_full_resolution.size());
  h.value(vertical_tolerance);
  h.value(max_triangle_count);
  return h.result();
}

namespace {

std::filesystem::path mesh_entry_path(const std::filesystem::path& directory, std::uint64_t key) {
  return directory / fmt::format("mesh-{:016x}.bin", key);
}

constexpr const char* mesh_header = "talus sliding surface mesh v1";

}  // namespace

std::optional<CachedMesh> load_cached_mesh(const std::filesystem::path& cache_directory, std::uint64_t key) {
  std::ifstream stream(mesh_entry_path(cache_directory, key), std::ios::binary);
  if (!stream) return std::nullopt;
  std::string line;
  CachedMesh cached;
  if (!std::getline(stream, line) || line != mesh_header || !std::getline(stream, cached.summary)) return std::nullopt;
  std::uint64_t counts[2] = {0, 0};
  if (!stream.read(reinterpret_cast<char*>(counts), sizeof counts)) return std::nullopt;
  if (counts[0] > (1ull << 32) || counts[1] > (1ull << 32)) return std::nullopt;
  cached.mesh.vertices.resize(counts[0]);
  cached.mesh.triangles.resize(counts[1]);
  for (auto& vertex : cached.mesh.vertices)
    if (!stream.read(reinterpret_cast<char*>(vertex.data()), 3 * sizeof(double))) return std::nullopt;
  if (!stream.read(reinterpret_cast<char*>(cached.mesh.triangles.data()),
                   static_cast<std::streamsize>(counts[1] * sizeof(std::array<std::int32_t, 3>))))
    return std::nullopt;
  for (const auto& triangle : cached.mesh.triangles)
    for (const auto index : triangle)
      if (index < 0 || static_cast<std::uint64_t>(index) >= counts[0]) return std::nullopt;
  return cached;
}

void store_cached_mesh(const std::filesystem::path& cache_directory, std::uint64_t key, const CachedMesh& cached) {
  std::filesystem::create_directories(cache_directory);
  AtomicFile file(mesh_entry_path(cache_directory, key));
  auto& out = file.stream();
  out << mesh_header << '\n' << cached.summary << '\n';
  const std::uint64_t counts[2] = {cached.mesh.vertices.size(), cached.mesh.triangles.size()};
  out.write(reinterpret_cast<const char*>(counts), sizeof counts);
  for (const auto& vertex : cached.mesh.vertices) out.write(reinterpret_cast<const char*>(vertex.data()), 3 * sizeof(double));
  out.write(reinterpret_cast<const char*>(cached.mesh.triangles.data()),
            static_cast<std::streamsize>(counts[1] * sizeof(std::array<std::int32_t, 3>)));
  file.commit();
}

}  // namespace talus::pipeline
