// Unit tests of the ball-wall contact geometry: the Voronoi regions of
// closest_point_on_triangle and the one-contact-per-patch rule of
// mesh_contacts on valleys, ridges, apexes, corners and flat fans/grids.
#include "test_hard_support.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>

#include <random>

using namespace talus::dem;
using namespace talus::dem::test;
using Catch::Matchers::WithinAbs;

namespace {

std::vector<WallContactGeometry> contacts_of(const Wall& wall, const Vector3& centre, double radius) {
  std::vector<std::int32_t> all(wall.mesh->mesh().triangle_count());
  for (std::size_t t = 0; t < all.size(); ++t) all[t] = static_cast<std::int32_t>(t);
  std::vector<WallContactGeometry> out;
  MeshContactScratch scratch;
  mesh_contacts(*wall.mesh, all, centre, radius, 0, out, scratch);
  return out;
}

// Two triangles sharing the edge along the y axis, the outer corners at height h (h > 0: valley, h < 0: ridge).
Wall fold(double h) {
  TriangleMesh mesh;
  mesh.vertices = {{0, -5, 0}, {0, 5, 0}, {-5, 0, h}, {5, 0, h}};
  mesh.triangles = {{0, 1, 2}, {1, 0, 3}};
  const Wall wall = make_mesh_wall("fold", mesh);
  REQUIRE(wall.mesh->normal(0).z() > 0.0);
  REQUIRE(wall.mesh->normal(1).z() > 0.0);
  return wall;
}

}  // namespace

TEST_CASE("closest_point_on_triangle finds each Voronoi region", "[fast][mesh]") {
  const Vector3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  struct Case {
    Vector3 p, expected;
    TriangleFeature feature;
    int index;
  };
  const std::vector<Case> cases = {
      {{0.2, 0.3, 0.5}, {0.2, 0.3, 0}, TriangleFeature::face, 0},
      {{0.2, 0.3, -0.5}, {0.2, 0.3, 0}, TriangleFeature::face, 0},
      {{-1, -1, 0.3}, a, TriangleFeature::vertex, 0},
      {{2, -0.5, 1}, b, TriangleFeature::vertex, 1},
      {{-0.5, 2, 0}, c, TriangleFeature::vertex, 2},
      {{0.5, -1, 0.2}, {0.5, 0, 0}, TriangleFeature::edge, 0},
      {{0.75, 0.75, 0.1}, {0.5, 0.5, 0}, TriangleFeature::edge, 1},
      {{-1, 0.4, 0}, {0, 0.4, 0}, TriangleFeature::edge, 2},
  };
  for (const auto& k : cases) {
    const TriangleClosestPoint q = closest_point_on_triangle(k.p, a, b, c);
    INFO("p = " << k.p.transpose());
    CHECK(q.feature == k.feature);
    CHECK(q.index == k.index);
    CHECK((q.point - k.expected).norm() < 1e-15);
  }
}

TEST_CASE("closest_point_on_triangle is the closest point for random queries", "[fast][mesh]") {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3 a(u(random), u(random), u(random)), b(u(random), u(random), u(random)), c(u(random), u(random), u(random));
    if ((b - a).cross(c - a).norm() < 0.1) continue;
    const Vector3 p(u(random), u(random), u(random));
    const TriangleClosestPoint q = closest_point_on_triangle(p, a, b, c);
    // Barycentric coordinates of the result: inside the triangle, on the reported feature.
    const Vector3 n = (b - a).cross(c - a);
    const double area = n.squaredNorm();
    const double wb = (q.point - a).cross(c - a).dot(n) / area, wc = (b - a).cross(q.point - a).dot(n) / area, wa = 1 - wb - wc;
    const std::array<double, 3> w{wa, wb, wc};
    constexpr double eps = 1e-12;
    for (double x : w) CHECK(x > -eps);
    const int zeros = (std::abs(wa) < eps) + (std::abs(wb) < eps) + (std::abs(wc) < eps);
    if (q.feature == TriangleFeature::face) CHECK(zeros == 0);
    if (q.feature == TriangleFeature::edge) {
      CHECK(zeros == 1);
      CHECK(std::abs(w[static_cast<std::size_t>((q.index + 2) % 3)]) < eps);  // edge k misses corner k+2
    }
    if (q.feature == TriangleFeature::vertex) {
      CHECK(zeros == 2);
      CHECK(std::abs(w[static_cast<std::size_t>(q.index)] - 1.0) < eps);
    }
    // No sampled point of the triangle is closer.
    const double best = (p - q.point).norm();
    for (int i = 0; i <= 40; ++i)
      for (int j = 0; i + j <= 40; ++j) {
        const Vector3 s = a + (b - a) * (i / 40.0) + (c - a) * (j / 40.0);
        CHECK((p - s).norm() >= best - 1e-12);
      }
  }
}

TEST_CASE("mesh_contacts: a concave V-valley gives two face contacts", "[fast][mesh]") {
  const Wall wall = fold(2.0);
  const auto contacts = contacts_of(wall, {0.0, 0.3, 0.5}, 0.5);
  REQUIRE(contacts.size() == 2);
  for (const auto& contact : contacts) {
    const bool left = (contact.normal - wall.mesh->normal(0)).norm() < 1e-12;
    const bool right = (contact.normal - wall.mesh->normal(1)).norm() < 1e-12;
    CHECK(left != right);
    const Vector3 n = left ? wall.mesh->normal(0) : wall.mesh->normal(1);
    // Distance to the face's plane (which passes through the origin).
    CHECK_THAT(contact.distance, WithinAbs(Vector3(0.0, 0.3, 0.5).dot(n), 1e-14));
  }
  CHECK(contacts[0].normal.dot(contacts[1].normal) < 0.99);
}

TEST_CASE("mesh_contacts: a convex ridge gives one edge contact between the faces", "[fast][mesh]") {
  const Wall wall = fold(-2.0);
  const Vector3 n0 = wall.mesh->normal(0), n1 = wall.mesh->normal(1);
  for (const double x : {0.0, 0.05, -0.1}) {
    const Vector3 centre(x, 1.0, 0.4);
    const auto contacts = contacts_of(wall, centre, 0.5);
    INFO("x = " << x);
    REQUIRE(contacts.size() == 1);
    const auto& contact = contacts[0];
    CHECK((contact.point - Vector3(0, 1.0, 0)).norm() < 1e-14);  // on the ridge
    CHECK_THAT(contact.distance, WithinAbs((centre - Vector3(0, 1, 0)).norm(), 1e-14));
    CHECK((contact.normal - (centre - Vector3(0, 1, 0)).normalized()).norm() < 1e-14);
    // Between the faces: in the cone spanned by the two face normals.
    const Vector3 axis = n0.cross(n1).normalized();
    CHECK(std::abs(contact.normal.dot(axis)) < 1e-14);
    CHECK(n0.cross(contact.normal).dot(axis) >= 0.0);
    CHECK(contact.normal.cross(n1).dot(axis) >= 0.0);
  }
  // Off the ridge, over one face: that face alone.
  const auto contacts = contacts_of(wall, {0.3, 1.0, 0.4}, 0.5);
  REQUIRE(contacts.size() == 1);
  CHECK((contacts[0].normal - n1).norm() < 1e-12);
}

TEST_CASE("mesh_contacts: a convex apex gives one vertex contact, a concave corner three", "[fast][mesh]") {
  TriangleMesh pyramid;
  pyramid.vertices = {{0, 0, 0}, {3, 0, -1}, {0, 3, -1}, {-3, 0, -1}, {0, -3, -1}};
  pyramid.triangles = {{0, 4, 1}, {0, 1, 2}, {0, 2, 3}, {0, 3, 4}};
  const Wall apex = make_mesh_wall("apex", pyramid);
  for (std::size_t t = 0; t < 4; ++t) REQUIRE(apex.mesh->normal(t).z() > 0.0);
  for (const Vector3& centre : {Vector3(0, 0, 0.4), Vector3(0.03, -0.02, 0.4)}) {
    const auto contacts = contacts_of(apex, centre, 0.5);
    REQUIRE(contacts.size() == 1);
    CHECK(contacts[0].point.norm() < 1e-15);
    CHECK((contacts[0].normal - centre.normalized()).norm() < 1e-14);
  }

  // The inside corner of a box: floor z = 0, walls x = 0 and y = 0 (each a pair of triangles).
  TriangleMesh corner;
  corner.vertices = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}, {0, 0, 4}, {4, 0, 4}, {0, 4, 4}};
  corner.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 4, 5}, {0, 5, 1}, {0, 3, 6}, {0, 6, 4}};
  const Wall box = make_mesh_wall("corner", corner);
  const auto contacts = contacts_of(box, {0.45, 0.4, 0.42}, 0.5);
  REQUIRE(contacts.size() == 3);
  std::array<int, 3> seen{0, 0, 0};
  for (const auto& contact : contacts)
    for (int axis = 0; axis < 3; ++axis)
      if ((contact.normal - Vector3::Unit(axis)).norm() < 1e-14) ++seen[static_cast<std::size_t>(axis)];
  CHECK(seen == std::array<int, 3>{1, 1, 1});
}

TEST_CASE("mesh_contacts: flat fans and grids give exactly one contact with the plane's normal", "[fast][mesh]") {
  const double radius = 0.5, height = 0.499;
  for (const int sectors : {3, 4, 5, 6, 8, 12}) {
    const Wall wall = make_mesh_wall("fan", fan(sectors, 3.0));
    INFO(sectors << " triangles at the vertex");
    // Exactly over the shared vertex.
    auto contacts = contacts_of(wall, {0, 0, height}, radius);
    REQUIRE(contacts.size() == 1);
    CHECK(contacts[0].normal == Vector3::UnitZ());
    CHECK(contacts[0].distance == height);
    // Over each shared edge (a point of the segment) and over each face near the vertex.
    const TriangleMesh& mesh = wall.mesh->mesh();
    for (int k = 1; k <= sectors; ++k) {
      for (const double s : {1e-9, 0.01, 0.3, 1.0}) {
        const Vector3 on_edge = s / 3.0 * mesh.vertices[static_cast<std::size_t>(k)];
        contacts = contacts_of(wall, on_edge + Vector3(0, 0, height), radius);
        REQUIRE(contacts.size() == 1);
        CHECK((contacts[0].normal - Vector3::UnitZ()).norm() < 1e-15);
        CHECK_THAT(contacts[0].distance, WithinAbs(height, 1e-15));
        const Vector3 next = mesh.vertices[static_cast<std::size_t>(1 + k % sectors)];
        const Vector3 in_face = s / 6.0 * (mesh.vertices[static_cast<std::size_t>(k)] + next);
        contacts = contacts_of(wall, in_face + Vector3(0, 0, height), radius);
        REQUIRE(contacts.size() == 1);
        CHECK(contacts[0].normal == Vector3::UnitZ());
      }
    }
  }

  // Random centres over a mixed-diagonal grid, a third of them snapped onto its grid lines and vertices.
  const Wall grid = make_mesh_wall("grid", mixed_diagonal_grid(6, 6, 1.0, 3));
  std::mt19937 random(11);
  std::uniform_real_distribution<double> u(1.0, 5.0), h(0.3, 0.4999);
  std::uniform_int_distribution<int> snap(0, 5);
  for (int trial = 0; trial < 20000; ++trial) {
    Vector3 centre(u(random), u(random), h(random));
    const int mode = snap(random);
    if (mode == 0) centre.x() = std::round(centre.x());
    if (mode == 1) centre.y() = std::round(centre.y());
    if (mode == 2) centre.head<2>() = centre.head<2>().array().round();
    if (mode == 3) centre.y() = centre.x() - std::round(centre.x()) + std::round(centre.y());  // on a diagonal direction
    const auto contacts = contacts_of(grid, centre, radius);
    INFO("centre " << centre.transpose());
    REQUIRE(contacts.size() == 1);
    CHECK((contacts[0].normal - Vector3::UnitZ()).norm() < 1e-15);
    CHECK_THAT(contacts[0].distance, WithinAbs(centre.z(), 1e-15));
  }
}

TEST_CASE("mesh_contacts: a tilted mixed-diagonal grid gives one contact with the plane's normal", "[fast][mesh]") {
  Placement placement;
  placement.rotation = Eigen::AngleAxisd(0.35, Vector3(1, 0.4, 0).normalized()).toRotationMatrix();
  placement.translation = Vector3(0.3, -0.2, 1.7);
  const Wall grid = make_mesh_wall("grid", mixed_diagonal_grid(6, 6, 1.0, 5, placement));
  const Vector3 normal = placement.normal();
  std::mt19937 random(13);
  std::uniform_real_distribution<double> u(1.0, 5.0), h(0.3, 0.4999);
  std::uniform_int_distribution<int> snap(0, 3);
  for (int trial = 0; trial < 20000; ++trial) {
    Vector3 local(u(random), u(random), 0.0);
    const int mode = snap(random);
    if (mode == 0) local.x() = std::round(local.x());
    if (mode == 1) local.y() = std::round(local.y());
    if (mode == 2) local.head<2>() = local.head<2>().array().round();
    const double height = h(random);
    const Vector3 centre = placement.apply(local) + height * normal;
    const auto contacts = contacts_of(grid, centre, 0.5);
    INFO("local " << local.transpose());
    REQUIRE(contacts.size() == 1);
    CHECK((contacts[0].normal - normal).norm() < 1e-9);
    CHECK_THAT(contacts[0].distance, WithinAbs(height, 1e-12));
  }
}
