// The layout check of STL files made before CGAL reads them (see
// file_checks.hpp for why; PLY's check is in ply_check.cpp, and OFF is read
// by Talus itself in off_reader.cpp). It parses only the header and the size,
// plus the coordinates of a binary STL (see below).
#include "mesh/file_checks.hpp"

#include "mesh/mesh_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

namespace talus::mesh::detail {

[[noreturn]] void fail_mesh_file(const std::string& path, const std::string& reason) {
  throw MeshError(fmt::format("mesh file '{}': {}", path, reason));
}

namespace {

// CGAL merges binary STL corners through a std::map, where a NaN compares
// equal to any point: a NaN corner would silently become some other vertex.
void check_binary_stl_coordinates(const std::string& path, std::istream& stream,
                                  std::uint32_t triangle_count) {
  constexpr std::size_t triangle_bytes = 50;  // normal, 3 corners (12 floats), 2 attribute bytes
  std::vector<char> chunk(triangle_bytes * 4096);
  for (std::uint64_t first = 0; first < triangle_count; first += 4096) {
    const std::uint64_t count = std::min<std::uint64_t>(4096, triangle_count - first);
    stream.read(chunk.data(), static_cast<std::streamsize>(count * triangle_bytes));
    if (static_cast<std::uint64_t>(stream.gcount()) != count * triangle_bytes) fail_mesh_file(path, "binary STL read failed");
    for (std::uint64_t triangle = 0; triangle < count; ++triangle) {
      for (std::size_t coordinate = 3; coordinate < 12; ++coordinate) {  // skip the stored normal
        float value = 0.0F;
        std::memcpy(&value, chunk.data() + triangle * triangle_bytes + 4 * coordinate, sizeof value);
        if (!std::isfinite(value)) {
          fail_mesh_file(path, fmt::format("triangle {} has a non-finite coordinate", first + triangle));
        }
      }
    }
  }
}

}  // namespace

void check_stl_layout(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  char header[84] = {};
  stream.read(header, sizeof header);
  const auto bytes_read = static_cast<std::size_t>(stream.gcount());
  const auto file_size = std::filesystem::file_size(path);
  std::uint32_t triangle_count = 0;
  std::memcpy(&triangle_count, header + 80, sizeof triangle_count);  // little-endian on x86-64
  const std::uint64_t binary_size = 84 + 50 * std::uint64_t{triangle_count};
  // Binary whenever the size fits the layout, even after a "solid" header
  // (many exporters write one); ASCII text never has this exact size by chance
  // in practice, and its bytes (< 0x80) never form a NaN or infinite float.
  if (bytes_read == sizeof header && file_size == binary_size) {
    return check_binary_stl_coordinates(path, stream, triangle_count);
  }
  const bool looks_ascii = bytes_read >= 6 && std::strncmp(header, "solid", 5) == 0 &&
                           std::isspace(static_cast<unsigned char>(header[5]));
  if (looks_ascii) return;
  if (bytes_read < sizeof header) {
    fail_mesh_file(path, fmt::format("not an STL file: {} bytes, neither ASCII ('solid ...') nor a binary STL "
                           "(at least 84 bytes)",
                           file_size));
  }
  fail_mesh_file(path, fmt::format("not a valid binary STL: header announces {} triangles ({} bytes) but "
                         "the file has {} bytes",
                         triangle_count, binary_size, file_size));
}

}  // namespace talus::mesh::detail
