// Talus's own reader of plain OFF files. CGAL 5.5's OFF scanner reads a file
// as a stream of numbers and trusts it: fuzzing (fuzz/fuzz_mesh_read.cpp)
// found four damaged files that ended in undefined behaviour or a stack
// overflow inside it, each behind a line-based pre-check that saw other
// records than the scanner did. Here the check and the read are one piece of
// code, so what is checked is what is read. Internal to talus_mesh (used by
// mesh_io.cpp only); the result goes through the same conversion to
// triangles (quad splitting, degenerate triangles) as the other formats.
#pragma once

#include "dem/triangle_mesh.hpp"

#include <cstddef>
#include <string>
#include <vector>

namespace talus::mesh::detail {

// The vertices and faces of an OFF file, as written (no vertex dropped).
struct OffSoup {
  std::vector<dem::Vector3> vertices;              // metres, every coordinate finite
  std::vector<std::vector<std::size_t>> polygons;  // 3 or 4 vertex indices each, all in range
};

// Reads plain OFF, one record per line:
//   OFF                      the keyword (the variants COFF, NOFF, ... and binary OFF are refused)
//   V F E                    vertex, face and edge counts (whole numbers; E is not used)
//   x y z                    V lines, exactly three finite numbers each
//   n i_1 ... i_n            F lines, n = 3 or 4 vertex indices from 0 to V - 1
// '#' starts a comment up to the end of its line; blank and comment lines
// may stand anywhere; nothing but blank and comment lines may follow the
// last face. Lines may end in CR LF. Throws MeshError naming the file and
// the line for anything else.
OffSoup read_off(const std::string& path);

}  // namespace talus::mesh::detail
