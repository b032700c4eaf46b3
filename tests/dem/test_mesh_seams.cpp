// A triangulated plane must be indistinguishable from the analytic plane:
// balls rolling across many edges and vertices of a mixed-diagonal grid
// (flat and tilted) follow the plane's trajectories, and a ball resting
// exactly on a shared edge or vertex feels the plane's force through one
// contact.
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

constexpr double radius = 0.5, density = 2650.0, stiffness = 1e7;
const double ball_mass = sphere_mass(radius, density);

struct Pair {
  Simulation plane, mesh;
};

Pair make_pair(const std::vector<BallDefinition>& balls, const Placement& placement, int cells) {
  auto build = [&](bool use_mesh) {
    Particles particles;
    for (const auto& b : balls) particles.add(b);
    std::vector<Wall> walls;
    if (use_mesh) walls.push_back(make_mesh_wall("grid", mixed_diagonal_grid(cells, cells, 1.0, 2024, placement)));
    else walls.push_back(make_plane_wall("plane", placement.translation, placement.normal()));
    ContactSetup setup = linear_setup(stiffness, 0.5);
    SimulationSettings settings;
    settings.safety_factor = 0.2;
    return Simulation(std::move(particles), std::move(walls), setup, effects_of(gravity()), settings);
  };
  return {build(false), build(true)};
}

struct Deviation {
  double position = 0, velocity = 0, spin = 0;
  std::size_t contact_count_errors = 0;
};

// Runs both for `steps`, recording the worst relative deviation of the mesh run from the plane run.
Deviation compare(Pair& pair, std::uint64_t steps, const std::vector<Vector3>& start) {
  Deviation worst;
  for (std::uint64_t s = 0; s < steps; ++s) {
    pair.plane.step();
    pair.mesh.step();
    const Particles& a = pair.plane.particles();
    const Particles& b = pair.mesh.particles();
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      REQUIRE(a.id[i] == b.id[i]);
      const double travel = (a.position[i] - start[i]).norm() + radius;
      worst.position = std::max(worst.position, relative_difference(a.position[i], b.position[i], travel));
      worst.velocity = std::max(worst.velocity, relative_difference(a.velocity[i], b.velocity[i], a.velocity[i].norm()));
      worst.spin = std::max(worst.spin, relative_difference(a.spin[i], b.spin[i], a.spin[i].norm() + a.velocity[i].norm() / radius));
      if (pair.mesh.contact_model().wall_contacts().count[i] != 1) ++worst.contact_count_errors;
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("balls rolling over a flat mixed-diagonal grid follow the analytic plane", "[fast][mesh]") {
  const double rest = radius - ball_mass * 9.81 / stiffness;  // height of the centre at equilibrium
  const Vector3 diagonal = Vector3(1, 1, 0).normalized();
  std::vector<BallDefinition> balls = {
      // Along y = x: through grid vertices and along the diagonals of the squares split that way; rolling.
      ball({1.0, 1.0, rest}, radius, 2.0 * diagonal, Vector3::UnitZ().cross(2.0 * diagonal) / radius, density),
      // Along the grid line y = 16 (shared edges, vertices at every metre), sliding at first.
      ball({3.0, 16.0, rest}, radius, {1.5, 0, 0}, Vector3::Zero(), density),
      // Generic direction with back-spin across the line of motion: a curved path of slip then roll.
      ball({2.3, 12.7, rest}, radius, {1.7, 0.5, 0}, {2.0, 0, 0}, density),
  };
  Pair pair = make_pair(balls, Placement{}, 20);
  std::vector<Vector3> start;
  for (const auto& b : balls) start.push_back(b.position);
  const double dt = pair.plane.time_step();
  const auto steps = static_cast<std::uint64_t>(std::ceil(8.0 / dt));
  const Deviation worst = compare(pair, steps, start);
  // The long roll crossed many seams: every ball went at least 7 m.
  for (std::size_t i = 0; i < balls.size(); ++i) {
    CHECK((pair.plane.particles().position[i] - start[i]).norm() > 7.0);
    CHECK(pair.plane.particles().position[i].head<2>().minCoeff() > 0.5);
    CHECK(pair.plane.particles().position[i].head<2>().maxCoeff() < 19.5);
  }
  INFO("steps " << steps << ", worst relative deviation: position " << worst.position << ", velocity " << worst.velocity
                << ", spin " << worst.spin);
  TALUS_REPORT("flat roll: steps " << steps << ", worst relative deviation: position "
                                                              << worst.position << ", velocity " << worst.velocity << ", spin " << worst.spin);
  CHECK(worst.contact_count_errors == 0);
  CHECK(worst.position < 1e-6);
  CHECK(worst.velocity < 1e-6);
  CHECK(worst.spin < 1e-6);
}

TEST_CASE("balls rolling down a tilted mixed-diagonal grid follow the analytic plane", "[fast][mesh]") {
  const double slope = 20.0 * M_PI / 180.0;
  Placement placement;
  placement.rotation = Eigen::AngleAxisd(slope, Vector3::UnitX()).toRotationMatrix();  // downhill is local -y
  placement.translation = Vector3(-3.0, 2.0, 5.0);
  const double rest = radius - ball_mass * 9.81 * std::cos(slope) / stiffness;
  auto at = [&](double x, double y) { return placement.apply(Vector3(x, y, rest)); };
  std::vector<BallDefinition> balls = {
      ball(at(10.0, 19.0), radius, Vector3::Zero(), Vector3::Zero(), density),                            // down the grid line x = 10
      ball(at(5.37, 19.2), radius, Vector3::Zero(), Vector3::Zero(), density),                            // generic line
      ball(at(14.0, 19.0), radius, placement.rotation * Vector3(1.0, 0, 0), Vector3::Zero(), density),   // diagonal, sliding at first
      ball(at(2.0, 18.0), radius, placement.rotation * Vector3(0.8, -0.8, 0), Vector3::Zero(), density), // through vertices at first
  };
  Pair pair = make_pair(balls, placement, 20);
  std::vector<Vector3> start;
  for (const auto& b : balls) start.push_back(b.position);
  const auto steps = static_cast<std::uint64_t>(std::ceil(3.5 / pair.plane.time_step()));
  const Deviation worst = compare(pair, steps, start);
  for (std::size_t i = 0; i < balls.size(); ++i) {
    const Vector3 local = placement.rotation.transpose() * (pair.plane.particles().position[i] - placement.translation);
    CHECK(start[i].z() - pair.plane.particles().position[i].z() > 4.0);  // rolled more than 11 m downhill
    CHECK(local.head<2>().minCoeff() > 0.5);
    CHECK(local.head<2>().maxCoeff() < 19.5);
  }
  INFO("steps " << steps << ", worst relative deviation: position " << worst.position << ", velocity " << worst.velocity
                << ", spin " << worst.spin);
  TALUS_REPORT("tilted roll: steps " << steps << ", worst relative deviation: position "
                                                              << worst.position << ", velocity " << worst.velocity << ", spin " << worst.spin);
  CHECK(worst.contact_count_errors == 0);
  CHECK(worst.position < 1e-6);
  CHECK(worst.velocity < 1e-6);
  CHECK(worst.spin < 1e-6);
}

namespace {
// A ball with some overlap exactly over `spot` of the mesh, bouncing under gravity: the
// force every step equals the plane's to 1e-9 relative, through exactly one wall contact.
void check_same_force_as_plane(const TriangleMesh& mesh, const Placement& placement, const Vector3& spot_local) {
  const double overlap = 2e-3;
  const Vector3 start = placement.apply(spot_local + Vector3(0, 0, radius - overlap));
  auto build = [&](bool use_mesh) {
    Particles particles;
    particles.add(ball(start, radius, Vector3::Zero(), Vector3::Zero(), density));
    std::vector<Wall> walls;
    if (use_mesh) walls.push_back(make_mesh_wall("mesh", mesh));
    else walls.push_back(make_plane_wall("plane", placement.translation, placement.normal()));
    return Simulation(std::move(particles), std::move(walls), linear_setup(stiffness), effects_of(gravity()), SimulationSettings{});
  };
  Simulation plane = build(false), meshed = build(true);
  INFO("spot " << spot_local.transpose());
  double worst = 0.0;
  for (int s = 0; s < 300; ++s) {
    plane.step();
    meshed.step();
    const Vector3 reference = plane.particles().force[0];
    REQUIRE(reference.norm() > 0.0);
    worst = std::max(worst, (meshed.particles().force[0] - reference).norm() / reference.norm());
    REQUIRE(meshed.contact_model().wall_contacts().count[0] == 1);
    REQUIRE(plane.contact_model().wall_contacts().count[0] == 1);
  }
  INFO("worst relative force difference " << worst);
  TALUS_REPORT("edge/vertex spot " << spot_local.transpose() << ": worst relative force difference " << worst);
  CHECK(worst < 1e-9);
}
}  // namespace

TEST_CASE("a ball exactly on a shared edge or vertex feels the plane's force through one contact", "[fast][mesh]") {
  // Fans: 6 and 8 triangles meeting at the origin.
  for (const int sectors : {6, 8}) {
    const TriangleMesh mesh = fan(sectors, 4.0);
    check_same_force_as_plane(mesh, Placement{}, Vector3::Zero());                      // the shared vertex
    check_same_force_as_plane(mesh, Placement{}, 0.5 * mesh.vertices[1]);               // a shared edge
  }
  // A grid: vertices (6 or 8 triangles around, by the random diagonals), axis-aligned and diagonal edges.
  const TriangleMesh grid = mixed_diagonal_grid(6, 6, 1.0, 99);
  for (const Vector3& spot : {Vector3(2, 3, 0), Vector3(3, 3, 0), Vector3(4, 2, 0), Vector3(2.5, 3, 0), Vector3(3, 1.25, 0)})
    check_same_force_as_plane(grid, Placement{}, spot);
  // Diagonal edges: the middle of each square lies on whichever diagonal splits it.
  for (const Vector3& spot : {Vector3(2.5, 2.5, 0), Vector3(3.5, 1.5, 0)}) check_same_force_as_plane(grid, Placement{}, spot);

  // The same on a tilted, shifted grid, where the vertices are only coplanar to rounding.
  Placement tilted;
  tilted.rotation = Eigen::AngleAxisd(0.35, Vector3(1, 0.4, 0).normalized()).toRotationMatrix();
  tilted.translation = Vector3(0.3, -0.2, 1.7);
  const TriangleMesh tilted_grid = mixed_diagonal_grid(6, 6, 1.0, 99, tilted);
  for (const Vector3& spot : {Vector3(2, 3, 0), Vector3(3, 3, 0), Vector3(4, 2, 0), Vector3(2.5, 3, 0), Vector3(2.5, 2.5, 0)})
    check_same_force_as_plane(tilted_grid, tilted, spot);
}
