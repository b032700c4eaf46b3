// Checks of mesh file headers made before a file reaches CGAL's readers.
// CGAL 5.5 trusts the element counts and header structure it reads: a PLY
// "property" line before any "element" line crashes it, and a corrupt count
// makes it allocate memory for billions of points. These checks refuse such
// files with a MeshError naming the file, so that a damaged input gives a
// message, not a crash. OFF files do not reach CGAL: Talus reads them itself
// (off_reader.hpp). Internal to talus_mesh (used by mesh_io.cpp only).
#pragma once

#include <string>

namespace talus::mesh::detail {

// Throws MeshError("mesh file 'PATH': REASON"), the form of every mesh file error.
[[noreturn]] void fail_mesh_file(const std::string& path, const std::string& reason);

// STL: a file with exactly the binary layout (80-byte header, 32-bit
// triangle count, 50 bytes per triangle) is binary and must have finite
// corner coordinates; any other must start with "solid" and white space.
void check_stl_layout(const std::string& path);

// PLY: "ply", a known format line, well-formed element/property lines ending
// with "end_header", then one pass over the body checking that every element
// entry and every list is complete (so a corrupt list length, which CGAL
// would allocate memory for, is refused). Defined in ply_check.cpp.
void check_ply_structure(const std::string& path);

}  // namespace talus::mesh::detail
