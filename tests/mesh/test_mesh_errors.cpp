// Every refusal of mesh_io throws MeshError with a message that names the
// file and says what is wrong, so a user can fix the input without a debugger.
#include "known_meshes.hpp"
#include "mesh_error_support.hpp"
#include "mesh/mesh_io.hpp"
#include "support/scratch_directory.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <filesystem>
#include <functional>
#include <limits>
#include <random>

using Catch::Matchers::ContainsSubstring;
using talus::dem::TriangleMesh;
using talus::dem::Vector3;
using talus::mesh::MeshError;
using talus::mesh::read_triangle_mesh;
using talus::mesh::test::mesh_error_message;
using talus::mesh::test::read_error;
using talus::test::ScratchDirectory;

namespace {

std::string garbage_bytes(std::size_t count) {
  std::mt19937 generator(20240611);  // fixed seed: the same bytes on every run
  std::uniform_int_distribution<int> byte(0, 255);
  std::string bytes(count, '\0');
  for (char& value : bytes) value = static_cast<char>(byte(generator));
  return bytes;
}

}  // namespace

TEST_CASE("a missing mesh file is reported by name", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  const std::string path = directory.file("absent.stl");
  const std::string message = read_error(path);
  CHECK_THAT(message, ContainsSubstring(path) && ContainsSubstring("no such file"));
}

TEST_CASE("an unknown mesh extension is reported by name", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  const std::string path = directory.write("terrain.xyz", "0 0 0\n");
  const std::string message = read_error(path);
  CHECK_THAT(message, ContainsSubstring(path) && ContainsSubstring("unknown extension '.xyz'"));
}

TEST_CASE("garbage bytes are refused in every format, naming the file", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  const std::string extension = GENERATE(".stl", ".ply", ".off", ".obj");
  const std::size_t size = GENERATE(std::size_t{40}, std::size_t{5000});
  const std::string path = directory.write("garbage" + extension, garbage_bytes(size));
  INFO(path << ", " << size << " bytes");
  CHECK_THAT(read_error(path), ContainsSubstring(path));
}

TEST_CASE("a truncated binary STL is refused with the size mismatch", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  std::string bytes = talus::test::binary_stl_bytes(talus::test::terrain_grid_mesh(0, 0, 1), "binary");
  bytes.resize(bytes.size() - 30);  // 84 + 8 * 50 = 484 bytes expected
  const std::string path = directory.write("cut.stl", bytes);
  CHECK_THAT(read_error(path), ContainsSubstring(path) && ContainsSubstring("announces 8 triangles") &&
                                   ContainsSubstring("454 bytes"));
}

TEST_CASE("empty files and meshes without triangles are refused", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  const std::string empty_file = directory.write("empty.off", "");
  CHECK_THAT(read_error(empty_file), ContainsSubstring(empty_file) && ContainsSubstring("empty"));
  const std::string empty_solid = directory.write("empty.stl", "solid nothing\nendsolid nothing\n");
  CHECK_THAT(read_error(empty_solid), ContainsSubstring(empty_solid) && ContainsSubstring("empty mesh"));
}

TEST_CASE("degenerate triangles are counted and the first one named", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  // Triangle 0 is fine; 1 has collinear corners; 2 repeats a vertex.
  const std::string path = directory.write("flat.off",
                                           "OFF\n4 3 0\n0 0 0\n1 0 0\n0 1 0\n2 0 0\n"
                                           "3 0 1 2\n3 0 1 3\n3 0 2 2\n");
  CHECK_THAT(read_error(path), ContainsSubstring(path) && ContainsSubstring("2 degenerate") &&
                                   ContainsSubstring("first is triangle 1"));
}

TEST_CASE("indices out of range are refused", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  // OBJ indices start at 1; index 4 of 3 vertices is one past the end.
  const std::string path = directory.write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  CHECK_THAT(read_error(path), ContainsSubstring(path) && ContainsSubstring("out of range"));
}

TEST_CASE("an OFF face with a negative or out-of-range vertex index is refused before CGAL reads it", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  // Found by fuzz/fuzz_mesh_read.cpp (kept in its corpus): "13 0-2 3" made CGAL's scanner cast -2 to
  // size_t, undefined behaviour under UBSan.
  const std::string fuzzed = directory.write("fuzzed.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n13 0-2 3\n");
  CHECK_THAT(read_error(fuzzed), ContainsSubstring(fuzzed) && ContainsSubstring("OFF face 1 has corner 0 '0-2'"));
  const std::string negative = directory.write("negative.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n");
  CHECK_THAT(read_error(negative), ContainsSubstring("OFF face 0 has corner 1 '-1', not a vertex index from 0 to 2"));
  const std::string beyond = directory.write("beyond.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
  CHECK_THAT(read_error(beyond), ContainsSubstring("OFF face 0 has corner 2 '3'"));
  const std::string short_file = directory.write("short.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  CHECK_THAT(read_error(short_file), ContainsSubstring("ends after 1 of its 2 faces"));
}

TEST_CASE("a PLY line that only starts with end_header does not end the header", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  // Found by fuzz/fuzz_mesh_read.cpp in CI (kept in its corpus): Talus's header check took
  // "end_headerelement vertex 1" for the end of the header, CGAL did not and read on into the
  // property line that followed, calling back() on its empty element list (UB under UBSan).
  const std::string fuzzed = directory.write("fuzzed.ply", "ply\nformat ascii 1.0\nend_headerelement vertex 1\nproperty float x\n"
                                                           "property float y\nproperty float z\nend_header\n0 0 0\n");
  CHECK_THAT(read_error(fuzzed), ContainsSubstring(fuzzed) && ContainsSubstring("PLY header line 4: property before any element"));
}

TEST_CASE("a PLY element without entries or properties and a vertex without x are refused, not divided by", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  // Found by exploratory fuzzing (kept in its corpus as regression_ply_empty_element): a binary PLY whose
  // misspelt property lines ("prhperty", "pMoperty") left the vertex element without x and the face
  // element (0 entries) without any property; Talus's body walk divided by its entry size of 0 bytes.
  const std::string fuzzed = directory.write("fuzzed.ply", std::string("ply\nformat binary_little_endian 1.0\nelement vertex 4\n"
                                                                       "prhperty float x\nproperty float y\npropey\xe0\x97tfloat z\n"
                                                                       "element face 0\npMoperty list uchar int vertex_indices\n"
                                                                       "end_header\n") + std::string(48, '\0'));
  CHECK_THAT(read_error(fuzzed), ContainsSubstring(fuzzed) && ContainsSubstring("PLY element 'vertex' has no property 'x'"));
  // The division alone: a complete vertex element and a face element of no entries and no property.
  const std::string no_faces = directory.write("no_faces.ply", std::string("ply\nformat binary_little_endian 1.0\nelement vertex 3\n"
                                                                           "property float x\nproperty float y\nproperty float z\n"
                                                                           "element face 0\nend_header\n") + std::string(36, '\0'));
  CHECK_THAT(read_error(no_faces), ContainsSubstring(no_faces) && ContainsSubstring("not a readable PLY file"));  // CGAL finds no face list
}

TEST_CASE("OFF variants other than plain OFF are refused with their name", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  // Found by fuzz/fuzz_mesh_read.cpp in CI (kept in its corpus): a damaged COFF file overflowed a
  // stack buffer in CGAL's scanner (AddressSanitizer).
  const std::string colour = directory.write("colour.off", "COFF\n3 2 0\n\n1 0 01ply\nformat ascii   2\n1 0 0\n1 0 1\n3 0 2 3\n");
  CHECK_THAT(read_error(colour), ContainsSubstring(colour) && ContainsSubstring("'COFF' files are not read"));
  const std::string binary = directory.write("binary.off", "OFF BINARY\n");
  CHECK_THAT(read_error(binary), ContainsSubstring("binary OFF files are not read"));
}

TEST_CASE("an OFF file whose lines hold anything but one record is refused", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  // Found by fuzz/fuzz_mesh_read.cpp in CI (kept in its corpus): a stray byte inside a vertex line
  // misaligned CGAL's scanner, which then cast 2e22 to size_t as a face index.
  const std::string stray = directory.write("stray.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\x02" "1 0 0\n3 0 1 2\n3 0 2 3\n");
  CHECK_THAT(read_error(stray), ContainsSubstring(stray) && ContainsSubstring("OFF vertex 2 has 5 values, not exactly x y z"));
  // And the next finding: "OFF 0\n1 04 -1 0" split the counts across lines; CGAL read "-1" as a corner count.
  const std::string split = directory.write("split.off", "OFF 0\n1 04 -1 0\n0 1 0\n");
  CHECK_THAT(read_error(split), ContainsSubstring("OFF counts line goes on after the edge count with '-1'"));
  const std::string coloured = directory.write("coloured.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 255 0 0\n");
  CHECK_THAT(read_error(coloured), ContainsSubstring("OFF face 0 has 3 values after its 3 corners"));
  const std::string infinite = directory.write("infinite.off", "OFF\n3 1 0\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n");
  CHECK_THAT(read_error(infinite), ContainsSubstring("OFF vertex 1 has coordinate 2 'inf', not a finite number"));
}

TEST_CASE("polygons with more than four corners are refused", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  const std::string path = directory.write("pentagon.off",
                                           "OFF\n5 1 0\n0 0 0\n2 0 0\n3 2 0\n1 3 0\n-1 2 0\n"
                                           "5 0 1 2 3 4\n");
  CHECK_THAT(read_error(path), ContainsSubstring(path) && ContainsSubstring("5 corners"));
}

TEST_CASE("a self-intersecting quadrilateral is refused", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  // Bow tie: corners 0-1-2-3 cross over, neither diagonal splits it.
  const std::string path = directory.write("bowtie.off",
                                           "OFF\n4 1 0\n0 0 0\n1 1 0\n1 0 0\n0 1 0\n4 0 1 2 3\n");
  CHECK_THAT(read_error(path), ContainsSubstring(path) && ContainsSubstring("quadrilateral 0"));
}

TEST_CASE("writing into a missing directory fails naming the file and leaves nothing", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  const std::string path = directory.file("no/such/dir/out.ply");
  const TriangleMesh mesh = talus::test::terrain_grid_mesh();
  CHECK_THAT(mesh_error_message([&] { talus::mesh::write_ply(mesh, path); }), ContainsSubstring(path));
  CHECK_THAT(mesh_error_message([&] { talus::mesh::write_ascii_stl(mesh, path + ".stl", "x"); }),
             ContainsSubstring(path));
  CHECK_FALSE(std::filesystem::exists(path + ".partial"));
}

TEST_CASE("writers refuse meshes with indices out of range or non-finite coordinates", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  TriangleMesh mesh;
  mesh.vertices = {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0, 1, 0)};
  mesh.triangles = {{0, 1, 3}};
  const std::string path = directory.file("bad.ply");
  CHECK_THAT(mesh_error_message([&] { talus::mesh::write_ply(mesh, path); }),
             ContainsSubstring(path) && ContainsSubstring("out of range"));
  CHECK_FALSE(std::filesystem::exists(path));

  mesh.triangles = {{0, 1, 2}};
  mesh.vertices[1].y() = std::numeric_limits<double>::quiet_NaN();
  const std::string stl_path = directory.file("nan.stl");
  CHECK_THAT(mesh_error_message([&] { talus::mesh::write_ascii_stl(mesh, stl_path, "nan"); }),
             ContainsSubstring(stl_path) && ContainsSubstring("vertex 1 has a non-finite coordinate"));
  CHECK_FALSE(std::filesystem::exists(stl_path));
}

TEST_CASE("non-finite coordinates in a binary file are refused", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  TriangleMesh mesh;
  // A NaN corner would otherwise be merged with an arbitrary vertex by CGAL.
  const double bad_value = GENERATE(std::numeric_limits<double>::infinity(),
                                    std::numeric_limits<double>::quiet_NaN());
  mesh.vertices = {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0, 1, 0), Vector3(1, bad_value, 0)};
  mesh.triangles = {{0, 1, 2}, {1, 3, 2}};
  const std::string path = directory.write("bad_value.stl", talus::test::binary_stl_bytes(mesh, "solid x"));
  CHECK_THAT(read_error(path), ContainsSubstring(path) && ContainsSubstring("triangle 1 has a non-finite coordinate"));
}

TEST_CASE("damaged PLY files are refused before CGAL reads them", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  const std::string vertex_header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n";
  const auto little_endian_int = [](std::uint32_t value) {
    return std::string{static_cast<char>(value & 0xff), static_cast<char>((value >> 8) & 0xff),
                       static_cast<char>((value >> 16) & 0xff), static_cast<char>(value >> 24)};
  };
  const std::string nine_zero_floats(9 * 4, '\0');

  SECTION("a property line before any element (crashes CGAL 5.5)") {
    const std::string path = directory.write("early.ply", "ply\nformat ascii 1.0\nproperty float x\n"
                                                          "element vertex 1\nend_header\n0\n");
    CHECK_THAT(read_error(path), ContainsSubstring(path) && ContainsSubstring("property before any element"));
  }
  SECTION("a corrupt binary list length (CGAL would allocate 8 GB)") {
    const std::string path = directory.write(
        "huge_list.ply", vertex_header + nine_zero_floats + little_endian_int(0x7fffffff) +
                             little_endian_int(0) + little_endian_int(1) + little_endian_int(2));
    CHECK_THAT(read_error(path), ContainsSubstring(path) && ContainsSubstring("'face' entry 0 of 1"));
  }
  SECTION("a corrupt ASCII list length") {
    const std::string path = directory.write("huge_list_ascii.ply",
                                             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                             "property float y\nproperty float z\nelement face 1\n"
                                             "property list uchar int vertex_indices\nend_header\n"
                                             "0 0 0\n1 0 0\n0 1 0\n2147483647 0 1 2\n");
    CHECK_THAT(read_error(path), ContainsSubstring(path) && ContainsSubstring("'face' entry 0 of 1"));
  }
  SECTION("a binary PLY cut inside its vertices") {
    const std::string path = directory.write("cut.ply", vertex_header + nine_zero_floats.substr(0, 20));
    CHECK_THAT(read_error(path), ContainsSubstring(path) && ContainsSubstring("'vertex' entry 1 of 3"));
  }
}

TEST_CASE("an OFF header announcing more than the file holds is refused", "[fast]") {
  const ScratchDirectory directory("mesh-errors");
  // CGAL would first allocate a billion points (24 GB).
  const std::string path = directory.write("huge.off", "OFF\n1000000000 1 0\n0 0 0\n3 0 0 0\n");
  CHECK_THAT(read_error(path), ContainsSubstring(path) && ContainsSubstring("1000000000 vertices"));
}
