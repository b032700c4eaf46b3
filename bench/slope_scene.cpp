// The slope scene of the run-out benchmark. Geometry (metres, z up):
//   slope:   descends along +x from x = 0 (z = 100 m) at 30 degrees over
//            200 m of slope length (x up to 200 cos 30 = 173.2 m, z = 0),
//            y in [0, 100]; 20 x 10 quads of 10 m x 10 m, 400 triangles;
//   run-out: flat, z = 0, x from 173.2 to 273.2 m, y in [0, 100];
//            20 x 10 quads of 5 m x 10 m, 400 triangles.
// Both are written as ASCII STL into a temporary directory and read back with
// mesh::read_triangle_mesh, so the benchmark goes through the STL path.
// Balls: the points of the simple-cubic lattice (1.25 i, 1.25 j, 1.25 k) with
// x in [6, 54], y in [30, 70] and 0.7 to 9.4 m above the slope (distance
// normal to it): 10,362 balls, radii uniform in [0.4, 0.6] m, 2650 kg/m^3.
// options.scale s (the size sweep) grows the block in plan only, so that
// every column of balls sees the same fall and the same contacts: its length
// by min(sqrt(s), 2), its width by the rest, and the scene (both meshes,
// still 400 triangles each) is widened to leave 30 m either side.
#include "bench/scenes.hpp"

#ifndef TALUS_BENCH_WITHOUT_MESH_IO
#include "mesh/mesh_io.hpp"
#endif

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace talus::bench {

namespace {
constexpr double slope_angle = std::numbers::pi / 6.0;  // 30 degrees
constexpr double slope_length = 200.0, base_width = 100.0, runout_length = 100.0;
constexpr double spacing = 1.25;

// A grid of nx x ny quads, each split into two triangles counter-clockwise
// seen from above (normals up); corner(u, v) with u, v in [0, 1].
template <class Corner>
dem::TriangleMesh quad_grid(int nx, int ny, Corner corner) {
  dem::TriangleMesh mesh;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) mesh.vertices.push_back(corner(static_cast<double>(i) / nx, static_cast<double>(j) / ny));
  const auto index = [nx](int i, int j) { return static_cast<std::int32_t>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      mesh.triangles.push_back({index(i, j), index(i + 1, j), index(i + 1, j + 1)});
      mesh.triangles.push_back({index(i, j), index(i + 1, j + 1), index(i, j + 1)});
    }
  return mesh;
}

double slope_top() { return slope_length * std::sin(slope_angle); }
double slope_foot_x() { return slope_length * std::cos(slope_angle); }

#ifndef TALUS_BENCH_WITHOUT_MESH_IO
// Writes the mesh as ASCII STL and reads it back; checks the round trip is exact.
dem::TriangleMesh through_stl(const dem::TriangleMesh& mesh, const std::filesystem::path& file) {
  mesh::write_ascii_stl(mesh, file.string(), file.stem().string());
  dem::TriangleMesh read = mesh::read_triangle_mesh(file.string());
  bool same = read.triangle_count() == mesh.triangle_count();
  for (std::size_t t = 0; same && t < mesh.triangle_count(); ++t)
    for (int c = 0; c < 3; ++c) same = same && read.vertex(t, c) == mesh.vertex(t, c);
  if (!same) throw std::runtime_error("benchmark mesh " + file.string() + " did not survive the STL round trip");
  return read;
}
#endif

std::vector<dem::TriangleMesh> scene_meshes(double width) {
  std::vector<dem::TriangleMesh> meshes{slope_mesh(width), runout_mesh(width)};
#ifndef TALUS_BENCH_WITHOUT_MESH_IO
  static std::atomic<int> counter{0};
  const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
  const std::filesystem::path directory =
      std::filesystem::temp_directory_path() / ("talus-bench-" + std::to_string(stamp) + "-" + std::to_string(counter++));
  std::filesystem::create_directories(directory);
  try {
    meshes[0] = through_stl(meshes[0], directory / "slope.stl");
    meshes[1] = through_stl(meshes[1], directory / "runout.stl");
  } catch (...) {
    std::filesystem::remove_all(directory);
    throw;
  }
  std::filesystem::remove_all(directory);
#endif
  return meshes;
}
}  // namespace

dem::TriangleMesh slope_mesh(double width) {
  return quad_grid(20, 10, [width](double u, double v) {
    const double s = u * slope_length;
    return dem::Vector3(s * std::cos(slope_angle), v * width, slope_top() - s * std::sin(slope_angle));
  });
}

dem::TriangleMesh runout_mesh(double width) {
  return quad_grid(20, 10, [width](double u, double v) { return dem::Vector3(slope_foot_x() + u * runout_length, v * width, 0.0); });
}

Scene make_slope_scene(const BenchmarkOptions& options, RollingModel rolling) {
  if (!(options.scale > 0.0)) throw std::invalid_argument("scale must be > 0");
  Scene scene;
  scene.contact = bench_contact_setup(options, rolling);
  scene.effects = bench_effects(options, rolling);
  // The block grown in plan by the scale; the scene widened to hold it.
  const double length_factor = std::min(std::sqrt(options.scale), 2.0);
  const double width_factor = options.scale / length_factor;
  const double block_width = 40.0 * width_factor;
  const double width = std::max(base_width, block_width + 60.0);
  const double x_low = 6.0, x_high = 6.0 + 48.0 * length_factor;
  const double y_low = 0.5 * width - 0.5 * block_width, y_high = 0.5 * width + 0.5 * block_width;
  const double d_low = 0.7, d_high = 9.4;
  const auto meshes = scene_meshes(width);
  scene.walls.push_back(dem::make_mesh_wall("slope", meshes[0]));
  scene.walls.push_back(dem::make_mesh_wall("runout", meshes[1]));
  const dem::Vector3 normal(std::sin(slope_angle), 0.0, std::cos(slope_angle));
  const dem::Vector3 top(0.0, 0.0, slope_top());
  const double tolerance = 1e-9;
  std::uint64_t seed = 20240601;
  const auto lattice_range = [&](double low, double high) {
    return std::pair{static_cast<long>(std::ceil(low / spacing - tolerance)), static_cast<long>(std::floor(high / spacing + tolerance))};
  };
  const auto [i0, i1] = lattice_range(x_low, x_high);
  const auto [j0, j1] = lattice_range(y_low, y_high);
  for (long k = 0;; ++k) {
    const double z = spacing * static_cast<double>(k);
    if (z > slope_top() + d_high + tolerance) break;
    for (long j = j0; j <= j1; ++j)
      for (long i = i0; i <= i1; ++i) {
        const dem::Vector3 p(spacing * static_cast<double>(i), spacing * static_cast<double>(j), z);
        const double d = (p - top).dot(normal);
        if (d < d_low - tolerance || d > d_high + tolerance) continue;
        dem::BallDefinition ball;
        ball.position = p;
        ball.radius = 0.4 + 0.2 * unit_random(seed);
        ball.density = 2650.0;
        scene.particles.add(ball);
      }
  }
  scene.settings.time_step = 1e-4;
  scene.settings.domain = dem::Box{dem::Vector3(-20.0, -20.0, -20.0),
                                   dem::Vector3(slope_foot_x() + runout_length + 20.0, width + 20.0, slope_top() + d_high + 50.0)};
  scene.timed_steps = 20000;
  std::ostringstream description;
  description << "slope: " << scene.particles.size() << " balls (r 0.4-0.6 m) on a 30 deg slope, 200 m long, " << width
              << " m wide, " << meshes[0].triangle_count() << " + " << meshes[1].triangle_count() << " STL triangles; dt 1e-4 s";
  scene.description = description.str();
  return scene;
}

}  // namespace talus::bench
