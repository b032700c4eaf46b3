// Many mesh patches at once: a ball resting in a concave fan of faces (a
// conical pit, as a TIN makes at a local low) touches every face. With 12
// faces (the wall-contact slots of a ball) it rests on the pit's axis at the
// height where 12 contacts carry its weight (analytic, from the faces'
// planes). With 16 faces the run must not stop: the 12 deepest contacts are
// kept, the shallow rest is left out and counted, and the ball stays at the
// bottom (the kept set may switch as it settles: bounded, not exact). A
// contact left out that is deep (more than 5 % of the radius) still stops
// the run.
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

constexpr double rim_radius = 3.0, depth = 0.3, radius = 0.5, stiffness = 1e7;  // m, m, m, N/m

TriangleMesh pit(int sectors) {
  TriangleMesh mesh = fan(sectors, rim_radius);
  mesh.vertices[0].z() = -depth;  // the centre sunk: every face slopes down to it
  return mesh;
}

Simulation ball_in_pit(int sectors, const Vector3& start) {
  Particles particles;
  particles.add(ball(start, radius));
  ContactSetup setup = linear_setup(stiffness, 0.5);
  setup.viscous_damping = true;
  for (auto* family : {&setup.ball_ball, &setup.ball_wall}) family->normal_damping_ratio = family->shear_damping_ratio = 0.3;
  SimulationSettings settings;
  settings.time_step = 2e-5;  // s, 0.04 of sqrt(m / k)
  settings.skin = 0.05;
  return Simulation(std::move(particles), {make_mesh_wall("pit", pit(sectors))}, setup, effects_of(gravity()), settings);
}

// The height of the centre on the axis where `carrying` contacts of the pit's faces hold the ball:
// each face plane at r - overlap from the centre, overlap = m g / (carrying k n_z).
double rest_height(int sectors, int carrying, double mass) {
  const TriangleMesh mesh = pit(sectors);
  const Vector3 apex = mesh.vertices[0];
  const Vector3 normal = (mesh.vertex(0, 1) - apex).cross(mesh.vertex(0, 2) - apex).normalized();
  const double overlap = mass * 9.81 / (carrying * stiffness * normal.z());
  return (radius - overlap) / normal.z() + apex.z();
}

}  // namespace

TEST_CASE("a ball in a 12-face pit touches all 12 faces and rests where they carry it", "[fast][mesh]") {
  Simulation simulation = ball_in_pit(12, Vector3(0.0, 0.0, 0.2));
  simulation.run_steps(100000);  // 2 s
  const Particles& p = simulation.particles();
  CHECK(simulation.dropped_wall_contacts() == 0);
  CHECK(simulation.last_step_tally().ball_wall_contacts == 12);
  CHECK(p.velocity[0].norm() < 1e-3);                              // at rest (m/s)
  CHECK(std::hypot(p.position[0].x(), p.position[0].y()) < 1e-3);  // on the axis within 1 mm
  CHECK(std::abs(p.position[0].z() - rest_height(12, 12, p.mass[0])) < 2e-4);  // within 0.2 mm
}

TEST_CASE("a ball in a 16-face pit keeps its 12 deepest contacts and stays at the bottom", "[fast][mesh]") {
  Simulation simulation = ball_in_pit(16, Vector3(0.0, 0.0, 0.2));
  const double start_energy = simulation.energy().total();
  double largest_kinetic = 0.0;
  for (int s = 0; s < 100; ++s) {  // 2 s
    simulation.run_steps(1000);
    largest_kinetic = std::max(largest_kinetic, simulation.energy().kinetic_translation);
  }
  const Particles& p = simulation.particles();
  TALUS_REPORT("16-face pit: " << simulation.dropped_wall_contacts() << " left out, off axis " << std::hypot(p.position[0].x(), p.position[0].y())
                               << " m, height error " << p.position[0].z() - rest_height(16, 12, p.mass[0]) << " m, speed " << p.velocity[0].norm());
  CHECK(simulation.dropped_wall_contacts() > 0);  // the 16 faces did touch at once
  // Bounded: never more kinetic energy than the fall from the start released (no energy from the
  // switching of the kept contacts), and at the end at the bottom: within 1 cm of the axis and
  // 2 mm of the height that 12 contacts give.
  CHECK(largest_kinetic < start_energy - simulation.energy().potential);
  CHECK(std::hypot(p.position[0].x(), p.position[0].y()) < 1e-2);
  CHECK(std::abs(p.position[0].z() - rest_height(16, 12, p.mass[0])) < 2e-3);
}

TEST_CASE("a deep wall contact beyond the 6 slots still stops the run", "[fast][mesh]") {
  // Started a quarter radius inside the faces of a 16-face pit: all overlap by far more than 5 % of r.
  const TriangleMesh mesh = pit(16);
  const Vector3 apex = mesh.vertices[0];
  const Vector3 normal = (mesh.vertex(0, 1) - apex).cross(mesh.vertex(0, 2) - apex).normalized();
  Simulation* simulation = nullptr;
  CHECK_THROWS_WITH(simulation = new Simulation(ball_in_pit(16, Vector3(0, 0, 0.75 * radius / normal.z() + apex.z()))),
                    Catch::Matchers::ContainsSubstring("wall patches at once"));
  delete simulation;
}
