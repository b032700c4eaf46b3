// Mesh file IO: STL, PLY and OBJ in through CGAL, OFF in through Talus's own
// reader (off_reader.cpp), binary PLY and ASCII STL out. This is the only place that turns files into dem::TriangleMesh, so it
// also enforces what the engine relies on: shared vertex indices (merged STL
// corners), triangles only, indices in range, finite coordinates, no
// zero-area triangle. Writers go through a temporary file and a rename so that
// a crash never leaves a partial file under the final name.
#include "mesh/mesh_io.hpp"

#include "mesh/file_checks.hpp"
#include "mesh/off_reader.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/IO/STL.h>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <unordered_map>
#include <vector>

namespace talus::mesh {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Polygon = std::vector<std::size_t>;
using dem::TriangleMesh;
using dem::Vector3;
using Triangle = std::array<std::int32_t, 3>;

enum class MeshFormat { stl, ply, off, obj };

// A triangle counts as degenerate when its doubled area is below this
// fraction of its squared longest edge, i.e. its height is below ~1e-12 of
// its longest edge: zero area up to floating-point rounding.
constexpr double degenerate_relative_area = 1e-12;

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw MeshError(fmt::format("mesh file '{}': {}", path, reason));
}

MeshFormat format_from_extension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char character) { return static_cast<char>(std::tolower(character)); });
  if (extension == ".stl") return MeshFormat::stl;
  if (extension == ".ply") return MeshFormat::ply;
  if (extension == ".off") return MeshFormat::off;
  if (extension == ".obj") return MeshFormat::obj;
  const std::string found = extension.empty() ? "no extension" : fmt::format("unknown extension '{}'", extension);
  fail(path, found + " (expected .stl, .ply, .off or .obj)");
}

void check_readable(const std::string& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) fail(path, "no such file");
  if (!std::filesystem::is_regular_file(status)) fail(path, "not a regular file");
  std::ifstream stream(path, std::ios::binary);
  if (!stream) fail(path, "cannot be opened for reading");
  if (std::filesystem::file_size(path) == 0) fail(path, "empty file, no triangle");
}

bool read_soup_with_cgal(MeshFormat format, const std::string& path, std::vector<Point>& points,
                         std::vector<Polygon>& polygons) {
  const auto quiet = CGAL::parameters::verbose(false);
  switch (format) {
    case MeshFormat::stl: return CGAL::IO::read_STL(path, points, polygons, quiet);
    case MeshFormat::ply: return CGAL::IO::read_PLY(path, points, polygons, quiet);
    case MeshFormat::obj: return CGAL::IO::read_OBJ(path, points, polygons, quiet);
    case MeshFormat::off: break;  // read by detail::read_off, never by CGAL
  }
  return false;
}

const char* format_name(MeshFormat format) {
  switch (format) {
    case MeshFormat::stl: return "STL";
    case MeshFormat::ply: return "PLY";
    case MeshFormat::off: return "OFF";
    case MeshFormat::obj: return "OBJ";
  }
  return "?";
}

bool same_orientation(const Vector3& a, const Vector3& b, const Vector3& c, const Vector3& d) {
  // True when triangles (a, b, c) and (a, c, d) both have non-zero area and
  // normals pointing to the same side, i.e. the diagonal a-c lies inside.
  const Vector3 first = (b - a).cross(c - a);
  const Vector3 second = (c - a).cross(d - a);
  return first.squaredNorm() > 0.0 && second.squaredNorm() > 0.0 && first.dot(second) > 0.0;
}

// Splits quad (q0, q1, q2, q3) along q0-q2 if that diagonal lies inside,
// else along q1-q3; returns false for a quad neither diagonal splits
// consistently (self-intersecting or degenerate).
bool split_quad(const std::vector<Vector3>& vertices, const Triangle& first_three_corners,
                std::int32_t fourth, std::vector<Triangle>& triangles) {
  const auto q0 = first_three_corners[0], q1 = first_three_corners[1], q2 = first_three_corners[2];
  const auto at = [&](std::int32_t index) { return vertices[static_cast<std::size_t>(index)]; };
  if (same_orientation(at(q0), at(q1), at(q2), at(fourth))) {
    triangles.push_back({q0, q1, q2});
    triangles.push_back({q0, q2, fourth});
    return true;
  }
  if (same_orientation(at(q1), at(q2), at(fourth), at(q0))) {
    triangles.push_back({q1, q2, fourth});
    triangles.push_back({q1, fourth, q0});
    return true;
  }
  return false;
}

std::vector<Vector3> convert_points(const std::string& path, const std::vector<Point>& points) {
  std::vector<Vector3> vertices;
  vertices.reserve(points.size());
  for (const Point& point : points) {
    const Vector3 vertex(CGAL::to_double(point.x()), CGAL::to_double(point.y()),
                         CGAL::to_double(point.z()));
    if (!vertex.allFinite()) {
      fail(path, fmt::format("vertex {} has a non-finite coordinate", vertices.size()));
    }
    vertices.push_back(vertex);
  }
  return vertices;
}

std::vector<Triangle> convert_polygons(const std::string& path, const std::vector<Vector3>& vertices,
                                       const std::vector<Polygon>& polygons) {
  if (vertices.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max())) {
    fail(path, fmt::format("{} vertices exceed the 32-bit index range", vertices.size()));
  }
  std::vector<Triangle> triangles;
  triangles.reserve(polygons.size());
  for (std::size_t polygon_index = 0; polygon_index < polygons.size(); ++polygon_index) {
    const Polygon& polygon = polygons[polygon_index];
    if (polygon.size() < 3 || polygon.size() > 4) {
      fail(path, fmt::format("polygon {} has {} corners; only triangles and quadrilaterals are "
                             "accepted",
                             polygon_index, polygon.size()));
    }
    for (const std::size_t corner : polygon) {
      if (corner >= vertices.size()) {
        fail(path, fmt::format("polygon {} refers to vertex {}, out of range (the file has {} "
                               "vertices)",
                               polygon_index, static_cast<std::int64_t>(corner), vertices.size()));
      }
    }
    const Triangle first{static_cast<std::int32_t>(polygon[0]), static_cast<std::int32_t>(polygon[1]),
                         static_cast<std::int32_t>(polygon[2])};
    if (polygon.size() == 3) {
      triangles.push_back(first);
    } else if (!split_quad(vertices, first, static_cast<std::int32_t>(polygon[3]), triangles)) {
      fail(path, fmt::format("quadrilateral {} cannot be split into two triangles of the same "
                             "orientation (self-intersecting or degenerate)",
                             polygon_index));
    }
  }
  return triangles;
}

struct CoordinateKey {
  std::array<std::uint64_t, 3> bits;
  bool operator==(const CoordinateKey&) const = default;
};

struct CoordinateKeyHash {
  std::size_t operator()(const CoordinateKey& key) const {
    std::size_t hash = 0;
    for (const std::uint64_t part : key.bits) {
      hash ^= std::hash<std::uint64_t>{}(part) + 0x9e3779b97f4a7c15ULL + (hash << 6) + (hash >> 2);
    }
    return hash;
  }
};

// Merges vertices with exactly equal coordinates (-0.0 counts as 0.0) and
// drops vertices no triangle uses, renumbering the triangles. Vertices keep
// the order of their first use.
void merge_equal_and_drop_unused_vertices(TriangleMesh& mesh) {
  std::unordered_map<CoordinateKey, std::int32_t, CoordinateKeyHash> index_of_coordinates;
  std::vector<Vector3> merged_vertices;
  std::vector<std::int32_t> new_index(mesh.vertices.size(), -1);
  for (Triangle& triangle : mesh.triangles) {
    for (std::int32_t& corner : triangle) {
      auto& renumbered = new_index[static_cast<std::size_t>(corner)];
      if (renumbered < 0) {
        const Vector3& vertex = mesh.vertices[static_cast<std::size_t>(corner)];
        const CoordinateKey key{{std::bit_cast<std::uint64_t>(vertex.x() + 0.0),
                                 std::bit_cast<std::uint64_t>(vertex.y() + 0.0),
                                 std::bit_cast<std::uint64_t>(vertex.z() + 0.0)}};
        const auto [position, inserted] =
            index_of_coordinates.try_emplace(key, static_cast<std::int32_t>(merged_vertices.size()));
        if (inserted) merged_vertices.push_back(vertex);
        renumbered = position->second;
      }
      corner = renumbered;
    }
  }
  mesh.vertices = std::move(merged_vertices);
}

// Drops vertices no triangle uses, keeping the others in file order, so a
// PLY, OFF or OBJ without unused vertices keeps its indices as written.
void drop_unused_vertices(TriangleMesh& mesh) {
  std::vector<std::int32_t> new_index(mesh.vertices.size(), -1);
  for (const Triangle& triangle : mesh.triangles) {
    for (const std::int32_t corner : triangle) new_index[static_cast<std::size_t>(corner)] = 0;
  }
  std::vector<Vector3> used_vertices;
  for (std::size_t vertex = 0; vertex < mesh.vertices.size(); ++vertex) {
    if (new_index[vertex] < 0) continue;
    new_index[vertex] = static_cast<std::int32_t>(used_vertices.size());
    used_vertices.push_back(mesh.vertices[vertex]);
  }
  for (Triangle& triangle : mesh.triangles) {
    for (std::int32_t& corner : triangle) corner = new_index[static_cast<std::size_t>(corner)];
  }
  mesh.vertices = std::move(used_vertices);
}

bool is_degenerate(const TriangleMesh& mesh, std::size_t triangle) {
  const Vector3 corner0 = mesh.vertex(triangle, 0);
  const Vector3 corner1 = mesh.vertex(triangle, 1);
  const Vector3 corner2 = mesh.vertex(triangle, 2);
  const double longest_edge_squared =
      std::max({(corner1 - corner0).squaredNorm(), (corner2 - corner1).squaredNorm(),
                (corner0 - corner2).squaredNorm()});
  return mesh.doubled_area(triangle) <= degenerate_relative_area * longest_edge_squared;
}

void refuse_degenerate_triangles(const std::string& path, const TriangleMesh& mesh) {
  std::size_t degenerate_count = 0;
  std::optional<std::size_t> first_degenerate;
  for (std::size_t triangle = 0; triangle < mesh.triangle_count(); ++triangle) {
    if (!is_degenerate(mesh, triangle)) continue;
    ++degenerate_count;
    if (!first_degenerate) first_degenerate = triangle;
  }
  if (degenerate_count > 0) {
    fail(path, fmt::format("{} degenerate (zero-area) triangle(s) of {}, the first is triangle {}; "
                           "no normal can be computed for them",
                           degenerate_count, mesh.triangle_count(), *first_degenerate));
  }
}

// A mesh the writers accept: every index in range, every coordinate finite
// (a NaN would be written as text no reader accepts).
void check_writable(const std::string& path, const TriangleMesh& mesh) {
  for (std::size_t triangle = 0; triangle < mesh.triangle_count(); ++triangle) {
    for (const std::int32_t corner : mesh.triangles[triangle]) {
      if (corner < 0 || static_cast<std::size_t>(corner) >= mesh.vertices.size()) {
        fail(path, fmt::format("triangle {} refers to vertex {}, out of range (the mesh has {} "
                               "vertices)",
                               triangle, corner, mesh.vertices.size()));
      }
    }
  }
  for (std::size_t vertex = 0; vertex < mesh.vertices.size(); ++vertex) {
    if (!mesh.vertices[vertex].allFinite()) {
      fail(path, fmt::format("vertex {} has a non-finite coordinate", vertex));
    }
  }
}

// Writes through `path + ".partial"` and renames on success; removes the
// temporary file and throws MeshError on any failure.
void write_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string temporary_path = path + ".partial";
  try {
    {
      std::ofstream stream(temporary_path, std::ios::binary | std::ios::trunc);
      if (!stream) fail(path, fmt::format("cannot create '{}'", temporary_path));
      write(stream);
      stream.flush();
      if (!stream) fail(path, "write failed (disk full?)");
    }
    std::filesystem::rename(temporary_path, path);
  } catch (const MeshError&) {
    std::error_code ignored;
    std::filesystem::remove(temporary_path, ignored);
    throw;
  } catch (const std::exception& error) {
    std::error_code ignored;
    std::filesystem::remove(temporary_path, ignored);
    fail(path, fmt::format("write failed: {}", error.what()));
  }
}

// STL, PLY and OBJ through CGAL's readers, after Talus's checks of what
// they trust (headers and counts): finite vertices and the polygons.
void read_with_cgal(MeshFormat format, const std::string& path, std::vector<Vector3>& vertices,
                    std::vector<Polygon>& polygons) {
  if (format == MeshFormat::stl) detail::check_stl_layout(path);
  if (format == MeshFormat::ply) detail::check_ply_structure(path);
  std::vector<Point> points;
  bool read_ok = false;
  try {
    read_ok = read_soup_with_cgal(format, path, points, polygons);
  } catch (const std::exception& error) {
    fail(path, fmt::format("not a readable {} file ({})", format_name(format), error.what()));
  }
  if (!read_ok) fail(path, fmt::format("not a readable {} file", format_name(format)));
  if (polygons.empty()) fail(path, "empty mesh, no triangle");
  vertices = convert_points(path, points);
}

}  // namespace

TriangleMesh read_triangle_mesh(const std::string& path) {
  const MeshFormat format = format_from_extension(path);
  check_readable(path);
  TriangleMesh mesh;
  std::vector<Polygon> polygons;
  if (format == MeshFormat::off) {
    detail::OffSoup soup = detail::read_off(path);
    if (soup.polygons.empty()) fail(path, "empty mesh, no triangle");
    mesh.vertices = std::move(soup.vertices);
    polygons = std::move(soup.polygons);
  } else {
    read_with_cgal(format, path, mesh.vertices, polygons);
  }
  mesh.triangles = convert_polygons(path, mesh.vertices, polygons);
  if (format == MeshFormat::stl) {
    merge_equal_and_drop_unused_vertices(mesh);
  } else {
    drop_unused_vertices(mesh);
  }
  refuse_degenerate_triangles(path, mesh);
  return mesh;
}

void write_ply(const TriangleMesh& mesh, const std::string& path) {
  check_writable(path, mesh);
  std::vector<Point> points;
  points.reserve(mesh.vertices.size());
  for (const Vector3& vertex : mesh.vertices) points.emplace_back(vertex.x(), vertex.y(), vertex.z());
  std::vector<std::vector<int>> polygons;
  polygons.reserve(mesh.triangles.size());
  for (const Triangle& triangle : mesh.triangles) {
    polygons.push_back({triangle[0], triangle[1], triangle[2]});
  }
  write_atomically(path, [&](std::ostream& stream) {
    CGAL::IO::set_mode(stream, CGAL::IO::BINARY);
    if (!CGAL::IO::write_PLY(stream, points, polygons)) fail(path, "CGAL could not write the PLY");
  });
}

void write_ascii_stl(const TriangleMesh& mesh, const std::string& path,
                     const std::string& solid_name) {
  check_writable(path, mesh);
  if (std::any_of(solid_name.begin(), solid_name.end(),
                  [](unsigned char character) { return std::isspace(character) != 0; })) {
    fail(path, fmt::format("STL solid name '{}' contains white space", solid_name));
  }
  write_atomically(path, [&](std::ostream& stream) {
    const auto vector_text = [](const Vector3& value) {
      return fmt::format("{:.17g} {:.17g} {:.17g}", value.x(), value.y(), value.z());
    };
    stream << "solid " << solid_name << '\n';
    for (std::size_t triangle = 0; triangle < mesh.triangle_count(); ++triangle) {
      stream << "  facet normal " << vector_text(mesh.face_normal(triangle)) << "\n    outer loop\n";
      for (int corner = 0; corner < 3; ++corner) {
        stream << "      vertex " << vector_text(mesh.vertex(triangle, corner)) << '\n';
      }
      stream << "    endloop\n  endfacet\n";
    }
    stream << "endsolid " << solid_name << '\n';
  });
}

}  // namespace talus::mesh
