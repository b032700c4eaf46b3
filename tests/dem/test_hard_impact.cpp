// 100 m/s impacts on a single-layer wall mesh (two triangles) at the
// automatic time step: the ball never passes through, it rebounds on the
// side it came from, also when the wall is so soft that the peak overlap
// exceeds the radius (the centre goes behind the mesh and the contact
// remembers the side).
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

constexpr double radius = 0.5, density = 2650.0;

// A 10 m x 10 m square in the plane x = 0, split along its (y, z) diagonal into two triangles.
TriangleMesh vertical_square() {
  TriangleMesh mesh;
  mesh.vertices = {{0, -5, -5}, {0, 5, -5}, {0, 5, 5}, {0, -5, 5}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  return mesh;
}

struct ImpactResult {
  double peak_overlap = 0;          // m, radius less the signed distance of the centre on the incoming side
  double final_side = 0;            // signed distance of the centre on the incoming side at the end, m
  Vector3 final_velocity;           // m/s
  double final_kinetic = 0, initial_kinetic = 0;  // J
  int max_contacts = 0;
  bool contact_lost_behind = false; // no contact while the centre was behind the mesh
  std::uint64_t steps = 0;
};

ImpactResult impact(double stiffness, double friction, const Vector3& hit_point, const Vector3& velocity, double side) {
  const Vector3 start = hit_point + Vector3(side * (radius + 0.3), 0, 0) - 0.3 / std::abs(velocity.x()) * Vector3(0, velocity.y(), velocity.z());
  Particles particles;
  particles.add(ball(start, radius, velocity, Vector3::Zero(), density));
  std::vector<Wall> walls{make_mesh_wall("sheet", vertical_square())};
  SimulationSettings settings;
  settings.safety_factor = 0.2;  // the automatic step
  Simulation sim(std::move(particles), std::move(walls), linear_setup(stiffness, friction), {}, settings);
  ImpactResult result;
  result.initial_kinetic = sim.energy().kinetic_translation;
  const double contact_time = M_PI * std::sqrt(sphere_mass(radius, density) / stiffness);
  const auto steps = static_cast<std::uint64_t>((contact_time + 1.0 / std::abs(velocity.x())) / sim.time_step());
  for (std::uint64_t s = 0; s < steps; ++s) {
    sim.step();
    const double signed_distance = side * sim.particles().position[0].x();
    result.peak_overlap = std::max(result.peak_overlap, radius - signed_distance);
    const int contacts = sim.contact_model().wall_contacts().count[0];
    result.max_contacts = std::max(result.max_contacts, contacts);
    if (signed_distance <= 0.0 && contacts == 0) result.contact_lost_behind = true;
  }
  result.steps = steps;
  result.final_side = side * sim.particles().position[0].x();
  result.final_velocity = sim.particles().velocity[0];
  const EnergyReport e = sim.energy();
  result.final_kinetic = e.kinetic_translation + e.kinetic_rotation + e.dissipated.at("slip");
  return result;
}

void check_rebound(const ImpactResult& r, const Vector3& velocity, double side, bool expect_behind) {
  INFO("peak overlap " << r.peak_overlap << " m, final side " << r.final_side << " m, final velocity "
                       << r.final_velocity.transpose() << ", steps " << r.steps);
  TALUS_REPORT("impact " << velocity.transpose() << " side " << side << ": peak overlap " << r.peak_overlap
                         << " m, rebound normal speed " << side * r.final_velocity.x() << " m/s, kinetic+slip energy ratio "
                         << r.final_kinetic / r.initial_kinetic);
  CHECK(r.max_contacts == 1);
  CHECK_FALSE(r.contact_lost_behind);
  CHECK(r.final_side > radius);                        // back on the side it came from, clear of the wall
  CHECK(side * r.final_velocity.x() > 0.0);            // moving away from the wall
  const double normal_speed = std::abs(velocity.x());  // undamped: an elastic rebound
  CHECK(std::abs(side * r.final_velocity.x() - normal_speed) < 0.02 * normal_speed);
  CHECK(std::abs(r.final_kinetic / r.initial_kinetic - 1.0) < 0.02);
  if (expect_behind) CHECK(r.peak_overlap > radius);
  else CHECK(r.peak_overlap < radius);
}

}  // namespace

TEST_CASE("a 100 m/s impact on a two-triangle wall rebounds on its side", "[fast][hard][mesh]") {
  const double stiff = 1e9;  // peak overlap about 0.12 m
  for (const double side : {1.0, -1.0}) {  // from the front and from the back of the triangles
    for (const Vector3& point : {Vector3(0, -1.3, 2.1), Vector3(0, 2.0, 2.0) /* on the shared diagonal */}) {
      const Vector3 normal_impact(-side * 100.0, 0, 0), oblique(-side * 80.0, 60.0 * 0.6, -60.0 * 0.8);
      INFO("side " << side << ", point " << point.transpose());
      check_rebound(impact(stiff, 0.0, point, normal_impact, side), normal_impact, side, false);
      check_rebound(impact(stiff, 0.5, point, oblique, side), oblique, side, false);
    }
  }
}

TEST_CASE("a 100 m/s impact on a soft two-triangle wall, overlap beyond the radius, keeps its side", "[fast][hard][mesh]") {
  // k = 2.5e7 N/m: peak overlap v sqrt(m/k) = 0.75 m > r (the centre passes behind the mesh) but < 2 r.
  const double soft = 2.5e7;
  for (const double side : {1.0, -1.0}) {
    for (const Vector3& point : {Vector3(0, -1.3, 2.1), Vector3(0, 2.0, 2.0)}) {
      INFO("side " << side << ", point " << point.transpose());
      const Vector3 normal_impact(-side * 100.0, 0, 0), oblique(-side * 80.0, 60.0 * 0.6, -60.0 * 0.8);
      check_rebound(impact(soft, 0.0, point, normal_impact, side), normal_impact, side, true);
      check_rebound(impact(soft, 0.5, point, oblique, side), oblique, side, true);
    }
  }
}
