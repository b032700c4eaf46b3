// Layout checks of STL and OFF files made before CGAL reads them (see
// file_checks.hpp for why; PLY's check is in ply_check.cpp). They parse only
// headers and sizes, plus the coordinates of a binary STL (see below).
#include "mesh/file_checks.hpp"

#include "mesh/mesh_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <optional>
#include <vector>

namespace talus::mesh::detail {

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& reason) {
  throw MeshError(fmt::format("mesh file '{}': {}", path, reason));
}

std::optional<std::uint64_t> parse_count(const std::string& token) {
  std::uint64_t value = 0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

// CGAL merges binary STL corners through a std::map, where a NaN compares
// equal to any point: a NaN corner would silently become some other vertex.
void check_binary_stl_coordinates(const std::string& path, std::istream& stream,
                                  std::uint32_t triangle_count) {
  constexpr std::size_t triangle_bytes = 50;  // normal, 3 corners (12 floats), 2 attribute bytes
  std::vector<char> chunk(triangle_bytes * 4096);
  for (std::uint64_t first = 0; first < triangle_count; first += 4096) {
    const std::uint64_t count = std::min<std::uint64_t>(4096, triangle_count - first);
    stream.read(chunk.data(), static_cast<std::streamsize>(count * triangle_bytes));
    if (static_cast<std::uint64_t>(stream.gcount()) != count * triangle_bytes) fail(path, "binary STL read failed");
    for (std::uint64_t triangle = 0; triangle < count; ++triangle) {
      for (std::size_t coordinate = 3; coordinate < 12; ++coordinate) {  // skip the stored normal
        float value = 0.0F;
        std::memcpy(&value, chunk.data() + triangle * triangle_bytes + 4 * coordinate, sizeof value);
        if (!std::isfinite(value)) {
          fail(path, fmt::format("triangle {} has a non-finite coordinate", first + triangle));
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
    fail(path, fmt::format("not an STL file: {} bytes, neither ASCII ('solid ...') nor a binary STL "
                           "(at least 84 bytes)",
                           file_size));
  }
  fail(path, fmt::format("not a valid binary STL: header announces {} triangles ({} bytes) but "
                         "the file has {} bytes",
                         triangle_count, binary_size, file_size));
}

namespace {

// The whitespace-separated words of a line, up to a comment ('#').
std::vector<std::string> line_words(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream stream(line);
  std::string word;
  while (stream >> word && word.front() != '#') words.push_back(word);
  return words;
}

// Plain OFF, one record per line and nothing else on it: the counts line
// ends after the edge count, each vertex line holds exactly x y z (finite
// numbers), each face line its corner count and exactly that many vertex
// indices, whole numbers within the vertex count. CGAL's scanner reads the
// file as a stream of numbers while this check reads lines: only with this
// strict layout do the two see the same records. Fuzzing (fuzz/fuzz_mesh_read.cpp)
// found three files where they did not, each ending in undefined behaviour in
// CGAL (a negative index, a coordinate taken for an index, a count split
// across lines), so anything looser is refused.
template <class NextToken>
void check_off_faces(const std::string& path, std::ifstream& stream, NextToken& next_token, std::uint64_t vertex_count,
                     std::uint64_t face_count) {
  next_token();  // the edge count
  std::string line;
  std::getline(stream, line);  // the rest of the counts line
  if (!line_words(line).empty()) fail(path, fmt::format("OFF counts line goes on after the edge count with '{}'", line_words(line).front()));
  for (std::uint64_t v = 0; v < vertex_count;) {
    if (!std::getline(stream, line)) fail(path, fmt::format("OFF file ends inside its {} vertices (truncated?)", vertex_count));
    const auto words = line_words(line);
    if (words.empty()) continue;
    if (words.size() != 3) fail(path, fmt::format("OFF vertex {} has {} values, not exactly x y z (colours are not read)", v, words.size()));
    for (std::size_t c = 0; c < 3; ++c) {
      double value = 0.0;
      const auto [end, error] = std::from_chars(words[c].data(), words[c].data() + words[c].size(), value);
      if (error != std::errc() || end != words[c].data() + words[c].size() || !std::isfinite(value))
        fail(path, fmt::format("OFF vertex {} has coordinate {} '{}', not a finite number", v, c, words[c]));
    }
    ++v;
  }
  for (std::uint64_t face = 0; face < face_count;) {
    if (!std::getline(stream, line)) fail(path, fmt::format("OFF file ends after {} of its {} faces (truncated?)", face, face_count));
    const auto words = line_words(line);
    if (words.empty()) continue;
    const auto corners = parse_count(words[0]);
    if (!corners) fail(path, fmt::format("OFF face {} starts with '{}', not a corner count", face, words[0]));
    for (std::uint64_t c = 0; c < *corners; ++c) {
      const std::string corner = c + 1 < words.size() ? words[c + 1] : std::string();
      const auto index = parse_count(corner);
      if (!index || *index >= vertex_count)
        fail(path, fmt::format("OFF face {} has corner {} '{}', not a vertex index from 0 to {}", face, c, corner,
                               vertex_count == 0 ? 0 : vertex_count - 1));
    }
    if (words.size() != *corners + 1)
      fail(path, fmt::format("OFF face {} has {} values after its {} corners (colours are not read)", face, words.size() - *corners - 1, *corners));
    ++face;
  }
}

}  // namespace

void check_off_header(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  const auto next_token = [&stream]() {
    std::string token;
    while (stream >> token) {
      if (token.front() != '#') return token;
      std::string rest_of_comment;
      std::getline(stream, rest_of_comment);
    }
    return std::string();
  };
  const std::string keyword = next_token();
  if (keyword.size() < 3 || keyword.size() > 8 || keyword.compare(keyword.size() - 3, 3, "OFF") != 0) {
    fail(path, "not an OFF file: it does not start with an OFF keyword");
  }
  // Only plain OFF: a wall mesh needs positions and faces, and CGAL 5.5's scanner overflows a stack
  // buffer on a damaged COFF (colour) file (found by fuzz/fuzz_mesh_read.cpp in CI, kept in its
  // corpus); the variants (COFF, NOFF, STOFF, 4OFF, nOFF, binary) are refused with their name.
  if (keyword != "OFF") fail(path, fmt::format("'{}' files are not read: give the wall mesh as plain OFF (positions and faces)", keyword));
  std::string vertex_token = next_token();
  if (vertex_token == "BINARY") fail(path, "binary OFF files are not read: give the wall mesh as plain (text) OFF");
  const auto vertex_count = parse_count(vertex_token);
  const auto face_count = parse_count(next_token());
  if (!vertex_count || !face_count) fail(path, "OFF header has no valid vertex and face counts");
  const std::uint64_t file_size = std::filesystem::file_size(path);
  if (*vertex_count > file_size || *face_count > file_size - *vertex_count) {
    fail(path, fmt::format("OFF header announces {} vertices and {} faces, more than the file's {} "
                           "bytes can hold (truncated?)",
                           *vertex_count, *face_count, file_size));
  }
  check_off_faces(path, stream, next_token, *vertex_count, *face_count);
}

}  // namespace talus::mesh::detail
