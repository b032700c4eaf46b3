// The scene of the checkpoint and spatial-sorting tests: 6 x 6 x 5 balls
// falling on a mixed-diagonal mesh floor inside four plane walls, the front
// one (a gate) removed at t = 0.3 s; some balls are thrown out of the
// domain. Linear law with dashpots and shear springs, gravity and (by
// default) rolling resistance by sag: every per-ball and per-pair column of
// the engine is in use.
#pragma once

#include "test_hard_support.hpp"

#include <random>

namespace talus::dem::test {

inline std::unique_ptr<Effect> sag_rolling_resistance(double sag) {
  EffectParameters parameters;
  parameters.numbers["sag"] = sag;
  return make_effect("rolling_resistance", parameters);
}

// sort_interval: SimulationSettings::sort_interval (0: the balls stay in the order they were added).
inline Simulation gate_scene(bool with_rolling_resistance = true, std::uint32_t sort_interval = 0) {
  Particles particles;
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> jitter(-0.05, 0.05);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 5; ++k) {
        const Vector3 position(1.0 + 0.5 * i + jitter(random), 1.0 + 0.5 * j + jitter(random), 0.3 + 0.5 * k);
        const Vector3 velocity = (i == 5 && k == 4) ? Vector3(0, 0, 2.0 + 5.0 * j) : Vector3(jitter(random), jitter(random), 0);
        particles.add(ball(position, 0.2 + 0.5 * std::abs(jitter(random)), velocity));
      }
  std::vector<Wall> walls{make_mesh_wall("floor", mixed_diagonal_grid(10, 10, 0.5, 3)),
                          make_plane_wall("back", {0.5, 0, 0}, {1, 0, 0}), make_plane_wall("left", {0, 0.5, 0}, {0, 1, 0}),
                          make_plane_wall("right", {0, 4.5, 0}, {0, -1, 0}), make_plane_wall("gate", {4.5, 0, 0}, {-1, 0, 0})};
  walls.back().removal_time = 0.3;  // s
  ContactSetup setup = linear_setup(1e6, 0.5);
  setup.viscous_damping = true;
  for (auto* family : {&setup.ball_ball, &setup.ball_wall}) family->normal_damping_ratio = family->shear_damping_ratio = 0.2;
  SimulationSettings settings;
  settings.domain = Box{Vector3(-1, -1, -1), Vector3(6, 6, 6)};
  settings.skin = 0.05;  // m: several rebuilds over the run
  settings.sort_interval = sort_interval;
  return Simulation(std::move(particles), std::move(walls), setup,
                    effects_of(gravity(), with_rolling_resistance ? sag_rolling_resistance(0.01) : nullptr), settings);
}

}  // namespace talus::dem::test
