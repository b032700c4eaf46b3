// Shared helpers of the hard-case, mesh, neighbour and effects tests:
// grid meshes of a plane with mixed diagonals, scene assembly and an OpenMP
// thread-count guard.
#pragma once

#include "dem/simulation.hpp"
#include "dem/wall_contact_geometry.hpp"

#include <omp.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace talus::dem::test {

// Restores OpenMP's thread count when a test changed it.
class ThreadCountGuard {
 public:
  ThreadCountGuard() : saved_(omp_get_max_threads()) {}
  ~ThreadCountGuard() { omp_set_num_threads(saved_); }
  ThreadCountGuard(const ThreadCountGuard&) = delete;
  ThreadCountGuard& operator=(const ThreadCountGuard&) = delete;

 private:
  int saved_;
};

// A rigid motion applied to mesh vertices (and plane points): p -> R p + t.
struct Placement {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Vector3 translation = Vector3::Zero();
  Vector3 apply(const Vector3& p) const { return rotation * p + translation; }
  Vector3 normal() const { return rotation * Vector3::UnitZ(); }
};

// nx x ny squares of side `cell` in the plane z = 0 (from the origin), each
// split along a diagonal chosen at random (fixed seed), counter-clockwise
// seen from +z, then placed.
inline TriangleMesh mixed_diagonal_grid(int nx, int ny, double cell, std::uint32_t seed, const Placement& placement = {}) {
  TriangleMesh mesh;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) mesh.vertices.push_back(placement.apply(Vector3(i * cell, j * cell, 0.0)));
  std::mt19937 random(seed);
  std::bernoulli_distribution flip(0.5);
  auto index = [nx](int i, int j) { return static_cast<std::int32_t>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::int32_t a = index(i, j), b = index(i + 1, j), c = index(i + 1, j + 1), d = index(i, j + 1);
      if (flip(random)) {
        mesh.triangles.push_back({a, b, c});
        mesh.triangles.push_back({a, c, d});
      } else {
        mesh.triangles.push_back({a, b, d});
        mesh.triangles.push_back({b, c, d});
      }
    }
  return mesh;
}

// A fan of `sectors` triangles around a centre vertex at the origin (z = 0):
// `sectors` triangles meet at the centre, each edge from it is shared by two.
inline TriangleMesh fan(int sectors, double radius) {
  TriangleMesh mesh;
  mesh.vertices.push_back(Vector3::Zero());
  for (int k = 0; k < sectors; ++k) {
    const double angle = 2.0 * M_PI * k / sectors + 0.1;
    mesh.vertices.push_back(Vector3(radius * std::cos(angle), radius * std::sin(angle), 0.0));
  }
  for (int k = 0; k < sectors; ++k)
    mesh.triangles.push_back({0, static_cast<std::int32_t>(1 + k), static_cast<std::int32_t>(1 + (k + 1) % sectors)});
  return mesh;
}

inline std::unique_ptr<Effect> gravity(const Vector3& g = Vector3(0, 0, -9.81)) {
  EffectParameters parameters;
  parameters.vectors["acceleration"] = g;
  return make_effect("gravity", parameters);
}

inline std::unique_ptr<Effect> local_damping(double coefficient) {
  EffectParameters parameters;
  parameters.numbers["coefficient"] = coefficient;
  return make_effect("local_damping", parameters);
}

inline std::vector<std::unique_ptr<Effect>> effects_of(std::unique_ptr<Effect> a, std::unique_ptr<Effect> b = nullptr) {
  std::vector<std::unique_ptr<Effect>> effects;
  if (a) effects.push_back(std::move(a));
  if (b) effects.push_back(std::move(b));
  return effects;
}

inline ContactSetup linear_setup(double stiffness, double friction = 0.5) {
  ContactSetup setup;
  setup.ball_ball.normal_stiffness = stiffness;
  setup.ball_ball.shear_stiffness = stiffness;
  setup.ball_ball.friction = friction;
  setup.ball_wall = setup.ball_ball;
  return setup;
}

inline BallDefinition ball(const Vector3& position, double radius, const Vector3& velocity = Vector3::Zero(),
                           const Vector3& spin = Vector3::Zero(), double density = 2650.0) {
  BallDefinition b;
  b.position = position;
  b.velocity = velocity;
  b.spin = spin;
  b.radius = radius;
  b.density = density;
  return b;
}

// Mechanical energy (kinetic, potential, elastic) of a report.
inline double mechanical(const EnergyReport& e) { return e.kinetic_translation + e.kinetic_rotation + e.potential + e.elastic; }

// Prints measured figures when TALUS_TEST_VERBOSE is set (quiet otherwise).
inline std::ostream* report() {
  static std::ostream null(nullptr);
  return std::getenv("TALUS_TEST_VERBOSE") ? &std::cout : &null;
}
#define TALUS_REPORT(what) (*::talus::dem::test::report() << "[figure] " << what << std::endl)

inline double relative_difference(const Vector3& a, const Vector3& b, double scale) { return (a - b).norm() / scale; }

}  // namespace talus::dem::test
