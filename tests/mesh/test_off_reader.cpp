// Talus's own OFF reader (mesh/off_reader.cpp), through read_triangle_mesh:
// what a valid plain OFF file may contain (comments, blank lines, CR LF,
// counts on the keyword line, unused vertices, quads) and that it comes back
// with exactly the coordinates and triangles written; and that every damaged
// record is refused with the file, the line and what is wrong. The fuzzing
// findings that led to this reader are in test_mesh_errors.cpp.
#include "known_meshes.hpp"
#include "mesh_error_support.hpp"
#include "mesh/mesh_io.hpp"
#include "support/scratch_directory.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <fmt/format.h>

#include <array>
#include <cstdint>

using Catch::Matchers::ContainsSubstring;
using talus::dem::TriangleMesh;
using talus::dem::Vector3;
using talus::mesh::MeshError;
using talus::mesh::read_triangle_mesh;
using talus::mesh::test::read_error;
using talus::test::ScratchDirectory;

TEST_CASE("OFF: comments, blank lines, CR LF and an unused vertex are read, a quad split", "[fast]") {
  const ScratchDirectory directory("off-reader");
  // File vertex 1 is used by no face and dropped, so file vertices 0, 2, 3, 4, 5 become 0 to 4.
  const std::string path = directory.write("commented.off",
                                           "# a wall, written by hand\r\n"
                                           "OFF 6 2 0  # counts on the keyword line\r\n"
                                           "\r\n"
                                           "0 0 0\r\n"
                                           "7 7 7  # unused\r\n"
                                           "\t2e0 +0 -0\r\n"
                                           "2 2 0\r\n"
                                           "   # a comment line between vertices\r\n"
                                           "0 2 0\r\n"
                                           "1 -1 0\r\n"
                                           "4 0 2 3 4 # the square\r\n"
                                           "\r\n"
                                           "3 0 5 2\r\n"
                                           "# trailing comment\r\n\r\n");
  const TriangleMesh mesh = read_triangle_mesh(path);
  REQUIRE(mesh.vertices.size() == 5);
  CHECK(mesh.vertices[0] == Vector3(0, 0, 0));
  CHECK(mesh.vertices[1] == Vector3(2, 0, 0));
  CHECK(mesh.vertices[2] == Vector3(2, 2, 0));
  CHECK(mesh.vertices[3] == Vector3(0, 2, 0));
  CHECK(mesh.vertices[4] == Vector3(1, -1, 0));
  REQUIRE(mesh.triangle_count() == 3);
  // The convex square along its diagonal 0-2 (file 0-3), then the triangle.
  CHECK(mesh.triangles[0] == std::array<std::int32_t, 3>{0, 1, 2});
  CHECK(mesh.triangles[1] == std::array<std::int32_t, 3>{0, 2, 3});
  CHECK(mesh.triangles[2] == std::array<std::int32_t, 3>{0, 4, 1});
  // Square 2 m x 2 m (doubled area 8 m^2) and triangle of base 2 m, height 1 m (doubled area 2 m^2).
  CHECK_THAT(mesh.doubled_area(0) + mesh.doubled_area(1), Catch::Matchers::WithinAbs(8.0, 1e-12));
  CHECK_THAT(mesh.doubled_area(2), Catch::Matchers::WithinAbs(2.0, 1e-12));
  for (std::size_t triangle = 0; triangle < 3; ++triangle) CHECK(mesh.face_normal(triangle) == Vector3(0, 0, 1));
}

TEST_CASE("OFF: a mesh written with 17 digits reads back to the same doubles and triangles", "[fast]") {
  const ScratchDirectory directory("off-reader");
  TriangleMesh written = talus::test::terrain_grid_mesh();
  written.vertices[0] += Vector3(0.1, 1.0 / 3.0, -2.0e-7);  // values with no short decimal form
  std::string text = fmt::format("OFF\n{} {} 0\n", written.vertices.size(), written.triangle_count());
  for (const Vector3& vertex : written.vertices) text += fmt::format("{:.17g} {:.17g} {:.17g}\n", vertex.x(), vertex.y(), vertex.z());
  for (const auto& triangle : written.triangles) text += fmt::format("3 {} {} {}\n", triangle[0], triangle[1], triangle[2]);
  const TriangleMesh read = read_triangle_mesh(directory.write("grid.off", text));
  CHECK((read.vertices == written.vertices));  // exact: 17 significant digits identify a double
  CHECK((read.triangles == written.triangles));
}

TEST_CASE("OFF: damaged counts are refused with the line", "[fast]") {
  const ScratchDirectory directory("off-reader");
  const std::string words = directory.write("words.off", "OFF\n# counts next\nfour 1 0\n0 0 0\n");
  CHECK_THAT(read_error(words), ContainsSubstring(words + "', line 3: OFF header has no valid vertex and face counts"));
  const std::string negative = directory.write("negative.off", "OFF\n3 -1 0\n0 0 0\n");
  CHECK_THAT(read_error(negative), ContainsSubstring("line 2: OFF header has no valid vertex and face counts"));
  const std::string edges = directory.write("edges.off", "OFF\n3 1 x\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  CHECK_THAT(read_error(edges), ContainsSubstring("line 2: OFF header has 'x' for its edge count, not a whole number"));
  const std::string few = directory.write("few_vertices.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n");
  CHECK_THAT(read_error(few), ContainsSubstring("OFF file ends inside its 4 vertices"));
  // One face more than announced: the counts are wrong, not silently half read.
  const std::string extra = directory.write("extra_face.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 2 1 0\n");
  CHECK_THAT(read_error(extra), ContainsSubstring(extra + "', line 7: OFF file goes on after its 1 faces with '3'"));
  const std::string no_faces = directory.write("no_faces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n");
  CHECK_THAT(read_error(no_faces), ContainsSubstring(no_faces) && ContainsSubstring("empty mesh, no triangle"));
}

TEST_CASE("OFF: a face with too few or too many corners or an index out of range is refused with the line", "[fast]") {
  const ScratchDirectory directory("off-reader");
  const std::string vertices = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n# the face\n";
  const std::string segment = directory.write("segment.off", vertices + "2 0 1\n");
  CHECK_THAT(read_error(segment), ContainsSubstring(segment + "', line 7: OFF face 0 has 2 corners; only triangles and quadrilaterals"));
  const std::string missing = directory.write("missing.off", vertices + "3 0 1\n");
  CHECK_THAT(read_error(missing), ContainsSubstring("line 7: OFF face 0 has corner 2 '', not a vertex index from 0 to 2"));
  const std::string beyond = directory.write("beyond.off", vertices + "3 0 1 3\n");
  CHECK_THAT(read_error(beyond), ContainsSubstring("line 7: OFF face 0 has corner 2 '3', not a vertex index from 0 to 2"));
  const std::string huge = directory.write("huge_index.off", vertices + "3 0 1 18446744073709551616\n");
  CHECK_THAT(read_error(huge), ContainsSubstring("line 7: OFF face 0 has corner 2 '18446744073709551616'"));
  const std::string fraction = directory.write("fraction.off", vertices + "3 0 1.0 2\n");
  CHECK_THAT(read_error(fraction), ContainsSubstring("line 7: OFF face 0 has corner 1 '1.0'"));
  const std::string count = directory.write("count.off", vertices + "three 0 1 2\n");
  CHECK_THAT(read_error(count), ContainsSubstring("line 7: OFF face 0 starts with 'three', not a corner count"));
}

TEST_CASE("OFF: a non-finite or malformed coordinate is refused with the line", "[fast]") {
  const ScratchDirectory directory("off-reader");
  // 1e999 overflows a double; the others are not finite decimal numbers.
  const std::string value = GENERATE("nan", "-inf", "1e999", "0x10", "1,5", "++1", "1e");
  const std::string path = directory.write("bad_value.off", "OFF\n3 1 0\n0 0 0\n1 0 " + value + "\n0 1 0\n3 0 1 2\n");
  INFO(value);
  CHECK_THAT(read_error(path), ContainsSubstring(path + "', line 4: OFF vertex 1 has coordinate 2 '" + value +
                                                 "', not a finite number"));
}
