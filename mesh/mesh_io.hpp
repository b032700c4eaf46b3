// Reading and writing triangle meshes (terrain, walls, obstacles) for the
// run-out engine. STL, PLY and OBJ go through CGAL's IO in mesh_io.cpp, OFF
// through Talus's own reader (off_reader.hpp); this header exposes only
// dem::TriangleMesh so that callers compile without CGAL. A mesh that comes back from read_triangle_mesh is ready for the
// engine: vertices shared between triangles by index, only triangles, no
// degenerate (zero-area) triangle, every index in range.
#pragma once

#include "dem/triangle_mesh.hpp"

#include <stdexcept>
#include <string>

namespace talus::mesh {

// Any failure to read or write a mesh file. The message always names the file.
class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads a mesh from STL (ASCII or binary), PLY (ASCII or binary), OFF or OBJ,
// chosen by the file extension (letter case ignored). Coordinates are taken
// as metres.
// - STL stores every triangle's corners separately; corners with exactly equal
//   coordinates are merged into one vertex, so neighbouring triangles share
//   edge and vertex indices.
// - Vertices no triangle uses are dropped. Otherwise PLY, OFF and OBJ keep
//   their vertex order and indices; merged STL vertices are numbered in the
//   order of their first use.
// - Quadrilaterals are split into two triangles along the diagonal that lies
//   inside the quad; polygons with more than four corners are refused.
// Throws MeshError (naming the file) when the file is missing or unreadable,
// the extension is unknown, the content is not valid for its format, the mesh
// has no triangle, an index is out of range, a coordinate is not finite, or a
// triangle is degenerate (its area is zero to rounding; the message gives the
// count and the first such triangle's index).
dem::TriangleMesh read_triangle_mesh(const std::string& path);

// Writes a binary little-endian PLY (double-precision coordinates, as
// ParaView and MeshLab read it). The file is written to `path + ".partial"` and
// renamed to `path` only when complete. Throws MeshError naming the file.
void write_ply(const dem::TriangleMesh& mesh, const std::string& path);

// Writes an ASCII STL with one facet per triangle, its normal from the corner
// order, coordinates with 17 significant digits (so reading back gives the
// same doubles). `solid_name` must be one word (no white space) or empty.
// Written to `path + ".partial"` then renamed. Throws MeshError naming the file.
void write_ascii_stl(const dem::TriangleMesh& mesh, const std::string& path,
                     const std::string& solid_name);

}  // namespace talus::mesh
