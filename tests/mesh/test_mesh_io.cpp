// Round trips and readers of mesh_io: what is written comes back with the
// same triangles, shared vertices and normals, in every supported format.
#include "known_meshes.hpp"
#include "mesh/mesh_io.hpp"
#include "support/file_text.hpp"
#include "support/scratch_directory.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

using talus::dem::TriangleMesh;
using talus::dem::Vector3;
using talus::mesh::read_triangle_mesh;
using talus::test::ScratchDirectory;
using talus::test::text_of;

namespace {

// Every triangle has the same corner coordinates, exactly, in the same
// order, and the same normal (to 1e-12, relative to the unit normal).
void require_same_geometry(const TriangleMesh& actual, const TriangleMesh& expected) {
  REQUIRE(actual.triangle_count() == expected.triangle_count());
  for (std::size_t triangle = 0; triangle < expected.triangle_count(); ++triangle) {
    for (int corner = 0; corner < 3; ++corner) {
      REQUIRE(actual.vertex(triangle, corner) == expected.vertex(triangle, corner));
    }
    CHECK((actual.face_normal(triangle) - expected.face_normal(triangle)).norm() < 1e-12);
  }
}

}  // namespace

TEST_CASE("ASCII STL round trip merges corners back into the original shared vertices", "[fast]") {
  const ScratchDirectory directory("mesh-io");
  const TriangleMesh original = talus::test::terrain_grid_mesh();
  const std::string path = directory.file("grid.stl");
  talus::mesh::write_ascii_stl(original, path, "grid");

  const TriangleMesh read_back = read_triangle_mesh(path);
  CHECK(read_back.triangle_count() == 8);
  CHECK(read_back.vertices.size() == original.vertices.size());  // 24 corners merged into 9
  CHECK(talus::test::edges_used_by(read_back, 2) == 8);           // interior edges shared
  CHECK(talus::test::edges_used_by(read_back, 1) == 8);           // boundary edges
  require_same_geometry(read_back, original);
}

TEST_CASE("ASCII STL is written as named facets with unit normals", "[fast]") {
  const ScratchDirectory directory("mesh-io");
  TriangleMesh flat;
  flat.vertices = {Vector3(0, 0, 0), Vector3(2, 0, 0), Vector3(0, 3, 0)};
  flat.triangles = {{0, 1, 2}};
  const std::string path = directory.file("flat.stl");
  talus::mesh::write_ascii_stl(flat, path, "slope_7");

  const std::string text = text_of(path);
  CHECK(text.rfind("solid slope_7\n", 0) == 0);
  CHECK_THAT(text, Catch::Matchers::ContainsSubstring("facet normal 0 0 1\n"));
  CHECK_THAT(text, Catch::Matchers::ContainsSubstring("vertex 2 0 0\n"));
  CHECK_THAT(text, Catch::Matchers::EndsWith("endsolid slope_7\n"));
  CHECK_FALSE(std::filesystem::exists(path + ".partial"));

  const std::string unnamed_path = directory.file("unnamed.stl");
  talus::mesh::write_ascii_stl(flat, unnamed_path, "");
  CHECK(text_of(unnamed_path).rfind("solid \n", 0) == 0);
  CHECK(read_triangle_mesh(unnamed_path).triangle_count() == 1);
}

TEST_CASE("binary PLY round trip keeps vertices, triangles and normals exactly", "[fast]") {
  const ScratchDirectory directory("mesh-io");
  const TriangleMesh original = talus::test::terrain_grid_mesh();
  const std::string path = directory.file("grid.ply");
  talus::mesh::write_ply(original, path);
  CHECK_FALSE(std::filesystem::exists(path + ".partial"));

  // Header as ParaView and MeshLab expect it, with double coordinates (UTM
  // northings of ~9.1e6 m would lose ~1 m to float).
  const std::string bytes = text_of(path);
  CHECK(bytes.rfind("ply\nformat binary_little_endian 1.0\n", 0) == 0);
  CHECK_THAT(bytes, Catch::Matchers::ContainsSubstring("element vertex 9\n"));
  CHECK_THAT(bytes, Catch::Matchers::ContainsSubstring("property double x\n"));
  CHECK_THAT(bytes, Catch::Matchers::ContainsSubstring("element face 8\n"));

  const TriangleMesh read_back = read_triangle_mesh(path);
  CHECK(read_back.vertices.size() == 9);
  CHECK(read_back.triangles == original.triangles);  // PLY keeps the indices as written
  require_same_geometry(read_back, original);
}

TEST_CASE("binary STL is read, also with a header that starts with 'solid'", "[fast]") {
  const ScratchDirectory directory("mesh-io");
  // Coordinates exactly representable as float, so the comparison is exact.
  const TriangleMesh original = talus::test::terrain_grid_mesh(100.5, -20.25, 1.5);
  const std::string header = GENERATE(std::string("binary STL written by the Talus tests"),
                                      std::string("solid header in a binary file"));
  INFO("header: " << header);
  const std::string path = directory.write("grid.stl", talus::test::binary_stl_bytes(original, header));

  const TriangleMesh read_back = read_triangle_mesh(path);
  CHECK(read_back.vertices.size() == 9);
  CHECK(talus::test::edges_used_by(read_back, 2) == 8);
  require_same_geometry(read_back, original);
}

TEST_CASE("STL corners equal up to the sign of zero merge into one vertex", "[fast]") {
  const ScratchDirectory directory("mesh-io");
  const std::string path = directory.write("zeros.stl",
                                           "solid zeros\n"
                                           " facet normal 0 0 1\n  outer loop\n"
                                           "   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n"
                                           "  endloop\n endfacet\n"
                                           " facet normal 0 0 1\n  outer loop\n"
                                           "   vertex 1 0 0\n   vertex 1 1 0\n   vertex -0 1 -0\n"
                                           "  endloop\n endfacet\n"
                                           "endsolid zeros\n");
  const TriangleMesh mesh = read_triangle_mesh(path);
  CHECK(mesh.vertices.size() == 4);
  CHECK(talus::test::edges_used_by(mesh, 2) == 1);
}

TEST_CASE("OFF, OBJ and ASCII PLY files are read with their indices", "[fast]") {
  const ScratchDirectory directory("mesh-io");
  const std::string off_path = directory.write("square.off",
                                               "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
                                               "3 0 1 2\n3 0 2 3\n");
  const std::string obj_path = directory.write("square.obj",
                                               "# unit square\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                               "vn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n");
  const std::string ply_path = directory.write("square.ply",
                                               "ply\nformat ascii 1.0\nelement vertex 4\n"
                                               "property float x\nproperty float y\nproperty float z\n"
                                               "element face 2\nproperty list uchar int vertex_indices\n"
                                               "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
                                               "3 0 1 2\n3 0 2 3\n");
  for (const std::string& path : {off_path, obj_path, ply_path}) {
    INFO(path);
    const TriangleMesh mesh = read_triangle_mesh(path);
    REQUIRE(mesh.triangle_count() == 2);
    CHECK(mesh.vertices.size() == 4);
    CHECK(mesh.triangles[0] == std::array<std::int32_t, 3>{0, 1, 2});
    CHECK(mesh.triangles[1] == std::array<std::int32_t, 3>{0, 2, 3});
    CHECK(mesh.vertices[2] == Vector3(1, 1, 0));
    CHECK(mesh.face_normal(1) == Vector3(0, 0, 1));
  }
}

TEST_CASE("quadrilaterals are split along their inside diagonal", "[fast]") {
  const ScratchDirectory directory("mesh-io");
  SECTION("convex square: diagonal 0-2") {
    const TriangleMesh mesh = read_triangle_mesh(
        directory.write("quad.off", "OFF\n4 1 0\n0 0 0\n2 0 0\n2 2 0\n0 2 0\n4 0 1 2 3\n"));
    REQUIRE(mesh.triangle_count() == 2);
    CHECK(mesh.triangles[0] == std::array<std::int32_t, 3>{0, 1, 2});
    CHECK(mesh.triangles[1] == std::array<std::int32_t, 3>{0, 2, 3});
    CHECK_THAT(mesh.doubled_area(0) + mesh.doubled_area(1), Catch::Matchers::WithinAbs(8.0, 1e-12));
  }
  SECTION("arrowhead with its reflex corner at 3: diagonal 1-3") {
    // Corners (0,0) (2,1) (0,2) (0.5,1): area 1.5 m^2 by the shoelace formula.
    const TriangleMesh mesh = read_triangle_mesh(
        directory.write("dart.off", "OFF\n4 1 0\n0 0 0\n2 1 0\n0 2 0\n0.5 1 0\n4 0 1 2 3\n"));
    REQUIRE(mesh.triangle_count() == 2);
    CHECK(mesh.triangles[0] == std::array<std::int32_t, 3>{1, 2, 3});
    CHECK(mesh.triangles[1] == std::array<std::int32_t, 3>{1, 3, 0});
    CHECK_THAT(mesh.doubled_area(0) + mesh.doubled_area(1), Catch::Matchers::WithinAbs(3.0, 1e-12));
    CHECK(mesh.face_normal(0) == Vector3(0, 0, 1));
    CHECK(mesh.face_normal(1) == Vector3(0, 0, 1));
  }
}

TEST_CASE("writing replaces an existing file and leaves no temporary file", "[fast]") {
  const ScratchDirectory directory("mesh-io");
  const std::string path = directory.write("grid.ply", "stale content");
  talus::mesh::write_ply(talus::test::terrain_grid_mesh(), path);
  CHECK(read_triangle_mesh(path).triangle_count() == 8);
  CHECK_FALSE(std::filesystem::exists(path + ".partial"));
}
