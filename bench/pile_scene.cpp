// The pile: the contact-dominated benchmark. Balls on the simple-cubic
// lattice (1.25 i, 1.25 j, 1.25 k) filling x, y in [0.7, 24.3] m and z in
// [0.7, 33] m (19 x 19 x 26 = 9,386 balls, radii uniform in [0.4, 0.6] m,
// 2650 kg/m^3) fall into a 25 m x 25 m box (a floor and four side walls, all
// planes), settle for 40,000 steps (untimed), then 20,000 steps are timed.
// options.scale s grows the box's side by sqrt(s) (same height). On the
// exact lattice the balls fall straight down into 361 standing columns
// (19 x 19, 25 contacts each, all vertical); pile_jittered moves each ball
// up to 0.02 m sideways first, so that they topple into a real heap.
#include "bench/scenes.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace talus::bench {

Scene make_pile_scene(const BenchmarkOptions& options, RollingModel rolling, double jitter) {
  // Neighbours 1.25 m apart, radii at most 0.6 m: a jitter up to 0.025 m never makes them overlap.
  if (!(jitter >= 0.0 && jitter <= 0.025)) throw std::invalid_argument("pile jitter must be in [0, 0.025] m");
  if (!(options.scale > 0.0)) throw std::invalid_argument("scale must be > 0");
  Scene scene;
  scene.contact = bench_contact_setup(options, rolling);
  scene.effects = bench_effects(options, rolling);
  const double side = 25.0 * std::sqrt(options.scale);
  scene.walls.push_back(dem::make_plane_wall("floor", dem::Vector3::Zero(), dem::Vector3::UnitZ()));
  scene.walls.push_back(dem::make_plane_wall("x_low", dem::Vector3::Zero(), dem::Vector3::UnitX()));
  scene.walls.push_back(dem::make_plane_wall("x_high", dem::Vector3(side, 0.0, 0.0), -dem::Vector3::UnitX()));
  scene.walls.push_back(dem::make_plane_wall("y_low", dem::Vector3::Zero(), dem::Vector3::UnitY()));
  scene.walls.push_back(dem::make_plane_wall("y_high", dem::Vector3(0.0, side, 0.0), -dem::Vector3::UnitY()));
  constexpr double spacing = 1.25, tolerance = 1e-9;
  const auto first = static_cast<long>(std::ceil(0.7 / spacing - tolerance));
  const auto last_xy = static_cast<long>(std::floor((side - 0.7) / spacing + tolerance));
  const auto last_z = static_cast<long>(std::floor(33.0 / spacing + tolerance));
  std::uint64_t seed = 20240602, jitter_seed = 20240603;
  for (long k = first; k <= last_z; ++k)
    for (long j = first; j <= last_xy; ++j)
      for (long i = first; i <= last_xy; ++i) {
        dem::BallDefinition ball;
        ball.position = dem::Vector3(spacing * static_cast<double>(i), spacing * static_cast<double>(j), spacing * static_cast<double>(k));
        ball.radius = 0.4 + 0.2 * unit_random(seed);
        if (jitter > 0.0) {
          ball.position.x() += jitter * (2.0 * unit_random(jitter_seed) - 1.0);
          ball.position.y() += jitter * (2.0 * unit_random(jitter_seed) - 1.0);
        }
        ball.density = 2650.0;
        scene.particles.add(ball);
      }
  scene.settings.time_step = 1e-4;
  scene.settle_steps = 40000;
  scene.timed_steps = 20000;
  std::ostringstream description;
  description << "pile: " << scene.particles.size() << " balls (r 0.4-0.6 m) in a " << side << " m x " << side
              << " m box of 5 planes; lattice jitter " << jitter << " m; settle 40000 steps, dt 1e-4 s";
  scene.description = description.str();
  return scene;
}

}  // namespace talus::bench
