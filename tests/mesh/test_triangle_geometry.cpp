// TriangleMesh::face_normal and doubled_area (dem/triangle_mesh.cpp) against
// hand-computed values; they live in dem/ but are owned and tested with mesh/.
#include "dem/triangle_mesh.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>

#include <cmath>

using Catch::Matchers::WithinAbs;
using talus::dem::TriangleMesh;
using talus::dem::Vector3;

TEST_CASE("face normal follows the right-hand rule and has unit length", "[fast]") {
  TriangleMesh mesh;
  mesh.vertices = {Vector3(0, 0, 0), Vector3(4, 0, 0), Vector3(0, 3, 0), Vector3(0, 0, 5)};
  mesh.triangles = {{0, 1, 2}, {0, 2, 1}, {0, 1, 3}};
  CHECK(mesh.face_normal(0) == Vector3(0, 0, 1));
  CHECK(mesh.face_normal(1) == Vector3(0, 0, -1));
  CHECK(mesh.face_normal(2) == Vector3(0, -1, 0));
  CHECK_THAT(mesh.doubled_area(0), WithinAbs(12.0, 1e-12));  // legs 4 m and 3 m
  CHECK_THAT(mesh.doubled_area(2), WithinAbs(20.0, 1e-12));  // legs 4 m and 5 m
}

TEST_CASE("an inclined face has the normal of its plane", "[fast]") {
  // Plane z = x (a 45 degree slope facing -x): normal (-1, 0, 1) / sqrt(2).
  TriangleMesh mesh;
  mesh.vertices = {Vector3(0, 0, 0), Vector3(1, 0, 1), Vector3(0, 1, 0)};
  mesh.triangles = {{0, 1, 2}};
  const Vector3 normal = mesh.face_normal(0);
  CHECK_THAT(normal.x(), WithinAbs(-1.0 / std::sqrt(2.0), 1e-15));
  CHECK_THAT(normal.y(), WithinAbs(0.0, 1e-15));
  CHECK_THAT(normal.z(), WithinAbs(1.0 / std::sqrt(2.0), 1e-15));
  CHECK_THAT(mesh.doubled_area(0), WithinAbs(std::sqrt(2.0), 1e-15));
}

TEST_CASE("a degenerate triangle has zero area and a zero (not NaN) normal", "[fast]") {
  TriangleMesh mesh;
  mesh.vertices = {Vector3(0, 0, 0), Vector3(1, 1, 1), Vector3(2, 2, 2)};
  mesh.triangles = {{0, 1, 2}};
  CHECK(mesh.doubled_area(0) == 0.0);
  CHECK(mesh.face_normal(0) == Vector3(0, 0, 0));
}
