// read_off: plain OFF parsed line by line (see off_reader.hpp for the format
// and why Talus parses OFF itself instead of calling CGAL::IO::read_OFF).
// The whole file is read into memory and split into lines; every line is
// split into words up to a comment, and every record must fill its line
// exactly, so a damaged file is refused at the line where it goes wrong.
#include "mesh/off_reader.hpp"

#include "mesh/file_checks.hpp"

#include "mesh/mesh_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string_view>
#include <utility>

namespace talus::mesh::detail {

namespace {

[[noreturn]] void fail_at(const std::string& path, std::size_t line, const std::string& reason) {
  throw MeshError(fmt::format("mesh file '{}', line {}: {}", path, line, reason));
}

bool is_blank(char character) {
  return character == ' ' || character == '\t' || character == '\r' || character == '\v' || character == '\f';
}

std::optional<std::uint64_t> parse_count(std::string_view word) {
  std::uint64_t value = 0;
  const auto [end, error] = std::from_chars(word.data(), word.data() + word.size(), value);
  if (error != std::errc() || end != word.data() + word.size()) return std::nullopt;
  return value;
}

// A finite decimal number (an optional '+' is allowed, as C's strtod does).
std::optional<double> parse_coordinate(std::string_view word) {
  if (word.size() > 1 && word.front() == '+' && word[1] != '-' && word[1] != '+') word.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(word.data(), word.data() + word.size(), value);
  if (error != std::errc() || end != word.data() + word.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

// The file's lines one at a time, numbered from 1, each split into its
// words up to a comment ('#' starting a word ends the line's words).
class OffLines {
 public:
  explicit OffLines(std::string text) : text_(std::move(text)) {}

  // Moves to the next line holding words; false at the end of the file.
  bool next_record() {
    while (position_ < text_.size()) {
      split_next_line();
      if (!words_.empty()) return true;
    }
    words_.clear();
    return false;
  }
  const std::vector<std::string_view>& words() const { return words_; }
  std::size_t line_number() const { return line_number_; }

 private:
  void split_next_line() {
    const std::size_t line_end = std::min(text_.find('\n', position_), text_.size());
    const std::string_view line(text_.data() + position_, line_end - position_);
    position_ = line_end + 1;
    ++line_number_;
    words_.clear();
    for (std::size_t start = 0; start < line.size();) {
      if (is_blank(line[start])) {
        ++start;
        continue;
      }
      std::size_t stop = start;
      while (stop < line.size() && !is_blank(line[stop])) ++stop;
      if (line[start] == '#') break;
      words_.push_back(line.substr(start, stop - start));
      start = stop;
    }
  }

  std::string text_;
  std::size_t position_ = 0;
  std::size_t line_number_ = 0;
  std::vector<std::string_view> words_;
};

std::string file_text(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  if (!stream) fail_mesh_file(path, "cannot be opened for reading");
  std::string text((std::istreambuf_iterator<char>(stream)), std::istreambuf_iterator<char>());
  if (stream.bad()) fail_mesh_file(path, "read failed");
  return text;
}

struct OffCounts {
  std::uint64_t vertices = 0;
  std::uint64_t faces = 0;
};

// The keyword and the three counts. The counts may follow the keyword on its
// line or on the next lines, but the edge count must end its line: a count
// line that goes on (found by fuzzing: "OFF 0\n1 04 -1 0") is refused.
OffCounts read_header(const std::string& path, OffLines& lines) {
  std::size_t word = 0;
  const auto next_word = [&]() -> std::string {
    while (word >= lines.words().size()) {
      if (!lines.next_record()) return {};
      word = 0;
    }
    return std::string(lines.words()[word++]);
  };
  const std::string keyword = next_word();
  if (keyword.size() < 3 || keyword.size() > 8 || keyword.compare(keyword.size() - 3, 3, "OFF") != 0) {
    fail_mesh_file(path, "not an OFF file: it does not start with an OFF keyword");
  }
  // Only plain OFF: a wall mesh needs positions and faces; the variants (COFF, NOFF, STOFF, 4OFF,
  // nOFF, binary) are refused with their name (a damaged COFF file once overflowed a stack buffer
  // in CGAL 5.5's scanner, found by fuzzing in CI and kept in the corpus).
  if (keyword != "OFF") {
    fail_at(path, lines.line_number(),
            fmt::format("'{}' files are not read: give the wall mesh as plain OFF (positions and faces)", keyword));
  }
  const std::string vertex_word = next_word();
  if (vertex_word == "BINARY") fail_mesh_file(path, "binary OFF files are not read: give the wall mesh as plain (text) OFF");
  const auto vertex_count = parse_count(vertex_word);
  const auto face_count = parse_count(next_word());
  if (!vertex_count || !face_count) fail_at(path, lines.line_number(), "OFF header has no valid vertex and face counts");
  const std::string edge_word = next_word();
  if (!parse_count(edge_word)) {
    fail_at(path, lines.line_number(), fmt::format("OFF header has '{}' for its edge count, not a whole number", edge_word));
  }
  if (word < lines.words().size()) {
    fail_at(path, lines.line_number(),
            fmt::format("OFF counts line goes on after the edge count with '{}'", lines.words()[word]));
  }
  return {*vertex_count, *face_count};
}

void read_vertices(const std::string& path, OffLines& lines, std::uint64_t vertex_count, OffSoup& soup) {
  for (std::uint64_t vertex = 0; vertex < vertex_count; ++vertex) {
    if (!lines.next_record()) fail_mesh_file(path, fmt::format("OFF file ends inside its {} vertices (truncated?)", vertex_count));
    const auto& words = lines.words();
    if (words.size() != 3) {
      fail_at(path, lines.line_number(),
              fmt::format("OFF vertex {} has {} values, not exactly x y z (colours are not read)", vertex, words.size()));
    }
    dem::Vector3 position;
    for (int axis = 0; axis < 3; ++axis) {
      const auto value = parse_coordinate(words[static_cast<std::size_t>(axis)]);
      if (!value) {
        fail_at(path, lines.line_number(),
                fmt::format("OFF vertex {} has coordinate {} '{}', not a finite number", vertex, axis,
                            words[static_cast<std::size_t>(axis)]));
      }
      position[axis] = *value;
    }
    soup.vertices.push_back(position);
  }
}

// One face line: its corner count, exactly that many indices, each a whole
// number below the vertex count (checked first, so a huge corner count stops
// at the first missing index), and then the count must be 3 or 4.
std::vector<std::size_t> read_face(const std::string& path, const OffLines& lines, std::uint64_t face,
                                   std::uint64_t vertex_count) {
  const auto& words = lines.words();
  const auto corners = parse_count(words[0]);
  if (!corners) fail_at(path, lines.line_number(), fmt::format("OFF face {} starts with '{}', not a corner count", face, words[0]));
  std::vector<std::size_t> polygon;
  for (std::size_t corner = 0; corner < *corners; ++corner) {
    const std::string_view word = corner + 1 < words.size() ? words[corner + 1] : std::string_view();
    const auto index = parse_count(word);
    if (!index || *index >= vertex_count) {
      fail_at(path, lines.line_number(),
              fmt::format("OFF face {} has corner {} '{}', not a vertex index from 0 to {}", face, corner, word,
                          vertex_count == 0 ? 0 : vertex_count - 1));
    }
    polygon.push_back(static_cast<std::size_t>(*index));
  }
  if (words.size() != *corners + 1) {
    fail_at(path, lines.line_number(),
            fmt::format("OFF face {} has {} values after its {} corners (colours are not read)", face,
                        words.size() - *corners - 1, *corners));
  }
  if (*corners < 3 || *corners > 4) {
    fail_at(path, lines.line_number(),
            fmt::format("OFF face {} has {} corners; only triangles and quadrilaterals are accepted", face, *corners));
  }
  return polygon;
}

}  // namespace

OffSoup read_off(const std::string& path) {
  OffLines lines(file_text(path));
  const OffCounts counts = read_header(path, lines);
  // Every vertex and face takes at least one byte, so counts beyond the file size are damage; refused
  // before anything is reserved.
  const std::uint64_t file_size = std::filesystem::file_size(path);
  if (counts.vertices > file_size || counts.faces > file_size - counts.vertices) {
    fail_mesh_file(path, fmt::format("OFF header announces {} vertices and {} faces, more than the file's {} "
                           "bytes can hold (truncated?)",
                           counts.vertices, counts.faces, file_size));
  }
  OffSoup soup;
  soup.vertices.reserve(static_cast<std::size_t>(counts.vertices));
  soup.polygons.reserve(static_cast<std::size_t>(counts.faces));
  read_vertices(path, lines, counts.vertices, soup);
  for (std::uint64_t face = 0; face < counts.faces; ++face) {
    if (!lines.next_record()) {
      fail_mesh_file(path, fmt::format("OFF file ends after {} of its {} faces (truncated?)", face, counts.faces));
    }
    soup.polygons.push_back(read_face(path, lines, face, counts.vertices));
  }
  if (lines.next_record()) {
    fail_at(path, lines.line_number(),
            fmt::format("OFF file goes on after its {} faces with '{}' (wrong face count?)", counts.faces,
                        lines.words().front()));
  }
  return soup;
}

}  // namespace talus::mesh::detail
