// A ball wedged in an acute V (10 degree opening) of two walls, as planes
// and as one mesh: undamped, no energy appears (the ledger's total stays
// within 1e-4 m g r); damped, the mechanical energy only decreases and the
// ledger still closes. The mesh V also checks that a contact on one face is
// never taken for the other face's contact turned over (the faces are
// nearly antiparallel).
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

constexpr double radius = 0.5, density = 2650.0, stiffness = 1e7;
const double half_angle = 5.0 * M_PI / 180.0;
const Vector3 left_normal(std::cos(half_angle), 0, std::sin(half_angle));    // wall rising to -x, facing +x
const Vector3 right_normal(-std::cos(half_angle), 0, std::sin(half_angle));  // wall rising to +x, facing -x

std::vector<Wall> v_walls(bool mesh) {
  std::vector<Wall> walls;
  if (!mesh) {
    walls.push_back(make_plane_wall("left", Vector3::Zero(), left_normal));
    walls.push_back(make_plane_wall("right", Vector3::Zero(), right_normal));
    return walls;
  }
  // Both faces in one mesh, sharing the apex edge along y; 12 m up the slope, 40 m long.
  const Vector3 up_left = Vector3(-std::sin(half_angle), 0, std::cos(half_angle)) * 12.0;
  const Vector3 up_right = Vector3(std::sin(half_angle), 0, std::cos(half_angle)) * 12.0;
  TriangleMesh v;
  v.vertices = {{0, -20, 0}, {0, 20, 0}, Vector3(0, -20, 0) + up_left, Vector3(0, 20, 0) + up_left,
                Vector3(0, -20, 0) + up_right, Vector3(0, 20, 0) + up_right};
  v.triangles = {{0, 1, 3}, {0, 3, 2}, {0, 4, 5}, {0, 5, 1}};
  walls.push_back(make_mesh_wall("v", v));
  REQUIRE((walls[0].mesh->normal(0) - left_normal).norm() < 1e-12);
  REQUIRE((walls[0].mesh->normal(2) - right_normal).norm() < 1e-12);
  return walls;
}

struct WedgeRun {
  double worst_error = 0;     // |total - total(0)|, J
  double worst_increase = 0;  // largest rise of the mechanical energy between samples, J
  double mechanical_start = 0, mechanical_end = 0;
  int min_contacts = 99, max_contacts = 0;
  Vector3 final_position;
};

WedgeRun run_wedge(bool mesh, const ContactSetup& setup, const Vector3& velocity, const Vector3& spin,
                   std::vector<std::unique_ptr<Effect>> extra, std::uint64_t steps) {
  Particles particles;
  // Touching both walls with zero overlap, then dropping into the wedge under gravity.
  particles.add(ball({0, 0, radius / std::sin(half_angle)}, radius, velocity, spin, density));
  auto effects = effects_of(gravity());
  for (auto& e : extra) effects.push_back(std::move(e));
  Simulation sim(std::move(particles), v_walls(mesh), setup, std::move(effects), SimulationSettings{});
  WedgeRun run;
  const double initial = sim.energy().total();
  run.mechanical_start = mechanical(sim.energy());
  double last_sample = run.mechanical_start;
  for (std::uint64_t s = 0; s < steps; ++s) {
    sim.step(true);
    const EnergyReport e = sim.energy();
    run.worst_error = std::max(run.worst_error, std::abs(e.total() - initial));
    if (s % 200 == 199) {
      run.worst_increase = std::max(run.worst_increase, mechanical(e) - last_sample);
      last_sample = mechanical(e);
    }
    if (s > 200) {
      run.min_contacts = std::min<int>(run.min_contacts, sim.contact_model().wall_contacts().count[0]);
      run.max_contacts = std::max<int>(run.max_contacts, sim.contact_model().wall_contacts().count[0]);
    }
  }
  run.mechanical_end = mechanical(sim.energy());
  run.final_position = sim.particles().position[0];
  return run;
}

}  // namespace

TEST_CASE("a ball wedged in a 10 degree V gains no energy, planes and mesh", "[fast][hard][mesh]") {
  const double scale = sphere_mass(radius, density) * 9.81 * radius;  // m g r, J
  struct Variant {
    const char* name;
    double friction;
    Vector3 velocity, spin;
  };
  const std::vector<Variant> variants = {
      {"dropped in, frictionless", 0.0, Vector3::Zero(), Vector3::Zero()},
      {"dropped in, frictionless, rattling", 0.0, {0.05, 0, 0}, Vector3::Zero()},
      {"dropped in, friction 0.5, jammed", 0.5, Vector3::Zero(), Vector3::Zero()},
      {"friction 0.5, rattling, spinning, rolling along the V", 0.5, {0.05, 0.05, 0}, {2, 2, 1}},
  };
  for (const auto& variant : variants) {
    for (const bool mesh : {false, true}) {
      const WedgeRun run = run_wedge(mesh, linear_setup(stiffness, variant.friction), variant.velocity, variant.spin, {}, 20000);
      INFO(variant.name << (mesh ? ", mesh" : ", planes") << ": worst |total - total(0)| = " << run.worst_error << " J = "
                        << run.worst_error / scale << " m g r; contacts " << run.min_contacts << ".." << run.max_contacts);
      TALUS_REPORT("wedge " << variant.name << (mesh ? ", mesh" : ", planes") << ": worst energy error "
                            << run.worst_error / scale << " m g r (" << run.worst_error << " J), contacts "
                            << run.min_contacts << ".." << run.max_contacts);
      CHECK(run.worst_error < 1e-4 * scale);
      CHECK(run.max_contacts <= 2);
      CHECK(run.min_contacts >= 1);
      // Still in the wedge, above the apex.
      CHECK(std::abs(run.final_position.x()) < 0.1);
      CHECK(run.final_position.z() > 5.0);
    }
  }
}

TEST_CASE("a ball wedged in a 10 degree V with damping loses energy monotonically", "[fast][hard][mesh]") {
  const double scale = sphere_mass(radius, density) * 9.81 * radius;
  for (const bool mesh : {false, true}) {
    for (const bool local : {false, true}) {
      ContactSetup setup = linear_setup(stiffness, 0.5);
      std::vector<std::unique_ptr<Effect>> extra;
      if (local) {
        extra.push_back(local_damping(0.3));
      } else {
        setup.viscous_damping = true;
        setup.ball_wall.normal_damping_ratio = 0.1;
        setup.ball_wall.shear_damping_ratio = 0.1;
      }
      const WedgeRun run = run_wedge(mesh, setup, {0.05, 0.05, 0}, {2, 2, 1}, std::move(extra), 20000);
      INFO((local ? "local damping" : "viscous damping") << (mesh ? ", mesh" : ", planes") << ": mechanical "
                                                         << run.mechanical_start << " -> " << run.mechanical_end
                                                         << " J, worst rise " << run.worst_increase << " J, ledger error "
                                                         << run.worst_error / scale << " m g r");
      TALUS_REPORT("damped wedge " << (local ? "local" : "viscous") << (mesh ? ", mesh" : ", planes") << ": mechanical energy lost "
                                   << run.mechanical_start - run.mechanical_end << " J, worst rise between samples "
                                   << run.worst_increase << " J, ledger error " << run.worst_error / scale << " m g r");
      const double lost = run.mechanical_start - run.mechanical_end;
      CHECK(lost > 0.05 * scale);                    // it settled deeper into the V
      CHECK(run.worst_increase <= 1e-9 * scale);     // never rises between samples (beyond rounding at rest)
      // The ledger: local damping's tally closes it; the dashpots' tally (force at the half-step
      // velocity times that velocity) misses a second-order term, a few % of the loss here.
      if (local) CHECK(run.worst_error < 1e-3 * scale);
      else CHECK(run.worst_error < 0.1 * lost);
      CHECK(std::abs(run.final_position.x()) < 0.1);
    }
  }
}
