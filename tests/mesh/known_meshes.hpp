// Meshes with known geometry and topology for the mesh IO tests, and helpers
// that measure what the engine relies on (shared edges between triangles).
#pragma once

#include "dem/triangle_mesh.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <utility>

namespace talus::test {

// A 3 x 3 grid of vertices (9 vertices, 8 triangles, 8 interior edges each
// shared by 2 triangles, 8 boundary edges) of 90 m cells placed at UTM-sized
// coordinates, so that coordinates need all of a double's digits. Triangles
// are counter-clockwise seen from above (+z front side). The z values make
// every triangle's normal different.
inline dem::TriangleMesh terrain_grid_mesh(double origin_x = 288776.25, double origin_y = 9120760.75,
                                           double cell_size = 90.0) {
  dem::TriangleMesh mesh;
  for (int row = 0; row < 3; ++row) {
    for (int column = 0; column < 3; ++column) {
      const double z = 10.0 + 3.0 * column - 2.0 * row + (row * column == 1 ? 5.125 : 0.0);
      mesh.vertices.emplace_back(origin_x + cell_size * column, origin_y + cell_size * row, z);
    }
  }
  const auto index = [](int column, int row) { return static_cast<std::int32_t>(row * 3 + column); };
  for (int row = 0; row < 2; ++row) {
    for (int column = 0; column < 2; ++column) {
      const auto a = index(column, row), b = index(column + 1, row);
      const auto c = index(column + 1, row + 1), d = index(column, row + 1);
      mesh.triangles.push_back({a, b, c});
      mesh.triangles.push_back({a, c, d});
    }
  }
  return mesh;
}

// Number of undirected edges used by exactly `use_count` triangles.
inline int edges_used_by(const dem::TriangleMesh& mesh, int use_count) {
  std::map<std::pair<std::int32_t, std::int32_t>, int> uses;
  for (const auto& triangle : mesh.triangles) {
    for (int corner = 0; corner < 3; ++corner) {
      const auto from = triangle[static_cast<std::size_t>(corner)];
      const auto to = triangle[static_cast<std::size_t>((corner + 1) % 3)];
      ++uses[{std::min(from, to), std::max(from, to)}];
    }
  }
  return static_cast<int>(std::count_if(uses.begin(), uses.end(),
                                        [&](const auto& entry) { return entry.second == use_count; }));
}

// Binary STL bytes of `mesh` (coordinates rounded to float, as the format
// stores them), with the given 80-byte header text.
inline std::string binary_stl_bytes(const dem::TriangleMesh& mesh, const std::string& header_text) {
  std::string bytes(80, ' ');
  std::memcpy(bytes.data(), header_text.data(), std::min<std::size_t>(header_text.size(), 80));
  const auto append = [&](const void* data, std::size_t size) {
    bytes.append(static_cast<const char*>(data), size);
  };
  const auto count = static_cast<std::uint32_t>(mesh.triangle_count());
  append(&count, sizeof count);
  for (std::size_t triangle = 0; triangle < mesh.triangle_count(); ++triangle) {
    const dem::Vector3 normal = mesh.face_normal(triangle);
    const float normal_values[3] = {static_cast<float>(normal.x()), static_cast<float>(normal.y()),
                                    static_cast<float>(normal.z())};
    append(normal_values, sizeof normal_values);
    for (int corner = 0; corner < 3; ++corner) {
      const dem::Vector3 vertex = mesh.vertex(triangle, corner);
      const float values[3] = {static_cast<float>(vertex.x()), static_cast<float>(vertex.y()),
                               static_cast<float>(vertex.z())};
      append(values, sizeof values);
    }
    const std::uint16_t attribute_byte_count = 0;
    append(&attribute_byte_count, sizeof attribute_byte_count);
  }
  return bytes;
}

}  // namespace talus::test
