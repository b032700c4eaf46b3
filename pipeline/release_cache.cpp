// See release_cache.hpp. An entry is a text file: a header line, the packing
// summary, then one line per ball with 17 significant digits (exact doubles).
#include "pipeline/release_cache.hpp"

#include "pipeline/atomic_file.hpp"

#include <fmt/format.h>

#include <cstring>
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
  h.text(crs_wkt);
  hash_grid(h, terrain);
  hash_grid(h, detachment);
  h.bytes(release_mask.data(), release_mask.size());
  h.value(options.minimum_radius);
  h.value(options.maximum_radius);
  h.value(options.target_count);
  h.value(options.rock_density);
  h.value(options.seed);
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

}  // namespace talus::pipeline
