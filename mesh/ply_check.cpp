// check_ply_structure: parses a PLY header and walks the body once, without
// keeping any value, to prove that every element entry and list is complete
// before CGAL reads the file. CGAL 5.5 crashes on a property line before any
// element, and resizes a buffer to whatever list length the file claims: one
// corrupt 32-bit length made it take 8 GB and 50 s to refuse a 100-byte file.
// The walk is I/O bound (binary elements without lists are skipped by seek).
#include "mesh/file_checks.hpp"

#include "mesh/mesh_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

namespace talus::mesh::detail {

namespace {

std::optional<std::uint64_t> parse_count(const std::string& token) {
  std::uint64_t value = 0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return value;
}

struct PlyType {
  std::uint64_t bytes = 0;
  bool is_integer = false;
  bool is_signed = false;
};

std::optional<PlyType> ply_type(const std::string& name) {
  static const std::map<std::string, PlyType> types = {
      {"char", {1, true, true}},     {"int8", {1, true, true}},     {"uchar", {1, true, false}},
      {"uint8", {1, true, false}},   {"short", {2, true, true}},    {"int16", {2, true, true}},
      {"ushort", {2, true, false}},  {"uint16", {2, true, false}},  {"int", {4, true, true}},
      {"int32", {4, true, true}},    {"uint", {4, true, false}},    {"uint32", {4, true, false}},
      {"float", {4, false, true}},   {"float32", {4, false, true}}, {"double", {8, false, true}},
      {"float64", {8, false, true}}};
  const auto found = types.find(name);
  if (found == types.end()) return std::nullopt;
  return found->second;
}

struct PlyProperty {
  bool is_list = false;
  PlyType length_type;  // lists only
  PlyType value_type;
  std::string name;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { ascii, binary_little_endian, binary_big_endian };

struct PlyHeader {
  PlyFormat format = PlyFormat::ascii;
  std::vector<PlyElement> elements;
};

PlyProperty parse_property(const std::string& path, int line_number, std::istringstream& words) {
  const auto malformed = [&] { fail_mesh_file(path, fmt::format("PLY header line {}: malformed property", line_number)); };
  std::string type, second, third, fourth;
  words >> type >> second >> third >> fourth;
  PlyProperty property;
  if (type == "list") {
    const auto length_type = ply_type(second);
    const auto value_type = ply_type(third);
    if (!length_type || !length_type->is_integer || !value_type || fourth.empty()) malformed();
    property = {true, *length_type, *value_type, fourth};
  } else {
    const auto value_type = ply_type(type);
    if (!value_type || second.empty()) malformed();
    property.value_type = *value_type;
    property.name = second;
  }
  return property;
}

void parse_header_line(const std::string& path, int line_number, const std::string& line, PlyHeader& header) {
  std::istringstream words(line);
  std::string keyword;
  words >> keyword;
  if (line_number == 1) {
    if (keyword != "ply") fail_mesh_file(path, "not a PLY file: the first line is not 'ply'");
  } else if (line_number == 2) {
    std::string format;
    words >> format;
    if (keyword != "format") fail_mesh_file(path, "not a PLY file: the second line is not a 'format' line");
    if (format == "ascii") header.format = PlyFormat::ascii;
    else if (format == "binary_little_endian") header.format = PlyFormat::binary_little_endian;
    else if (format == "binary_big_endian") header.format = PlyFormat::binary_big_endian;
    else fail_mesh_file(path, fmt::format("PLY format '{}' is unknown", format));
  } else if (keyword == "element") {
    std::string name, count;
    words >> name >> count;
    const auto parsed = parse_count(count);
    if (name.empty() || !parsed) fail_mesh_file(path, fmt::format("PLY header line {}: malformed element", line_number));
    header.elements.push_back({name, *parsed, {}});
  } else if (keyword == "property") {
    if (header.elements.empty()) {
      fail_mesh_file(path, fmt::format("PLY header line {}: property before any element", line_number));
    }
    header.elements.back().properties.push_back(parse_property(path, line_number, words));
  } else if (keyword.empty()) {
    fail_mesh_file(path, fmt::format("PLY header line {} is empty", line_number));
  }
  // "comment", "obj_info" and unknown keywords are ignored, as CGAL does.
}

// The vertex element must give x, y and z as numbers (not lists): CGAL ignores unknown header
// keywords, so a misspelt "property" line (found by fuzzing, with the division by zero in
// BodyWalker::skip_fixed_size) silently dropped a coordinate.
void check_vertex_coordinates(const std::string& path, const PlyHeader& header) {
  for (const PlyElement& element : header.elements) {
    if (element.name != "vertex") continue;
    for (const char* axis : {"x", "y", "z"}) {
      const bool found = std::any_of(element.properties.begin(), element.properties.end(),
                                     [&](const PlyProperty& property) { return !property.is_list && property.name == axis; });
      if (!found) fail_mesh_file(path, fmt::format("PLY element 'vertex' has no property '{}'", axis));
    }
  }
}

// Reads the header up to "end_header"; leaves the stream at the body.
PlyHeader read_header(const std::string& path, std::istream& stream) {
  constexpr std::streamoff longest_header = 1 << 20;  // bytes
  PlyHeader header;
  std::string line;
  for (int line_number = 1; std::getline(stream, line) && stream.tellg() <= longest_header; ++line_number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // The header ends at a line whose first word is "end_header", as CGAL reads it: a line that
    // only starts with those letters ("end_headerelement ...", found by fuzzing) is not the end
    // for CGAL, which read on and crashed at the property line that followed.
    std::string first_word;
    std::istringstream(line) >> first_word;
    if (line_number > 2 && first_word == "end_header") {
      check_vertex_coordinates(path, header);
      return header;
    }
    parse_header_line(path, line_number, line, header);
  }
  fail_mesh_file(path, "PLY header has no 'end_header' line (truncated or not a PLY file)");
}

// Walks element entries of the body, failing with the element and entry
// where the file ends early or holds something that is not a value.
class BodyWalker {
 public:
  BodyWalker(const std::string& path, std::istream& stream, PlyFormat format)
      : path_(path), stream_(stream), format_(format) {}

  void walk(const PlyElement& element) {
    if (element.count > 0 && element.properties.empty()) {
      fail_mesh_file(path_, fmt::format("PLY element '{}' has {} entries but no property", element.name, element.count));
    }
    if (format_ != PlyFormat::ascii && !has_list(element)) return skip_fixed_size(element);
    for (std::uint64_t entry = 0; entry < element.count; ++entry) {
      for (const PlyProperty& property : element.properties) {
        const std::uint64_t values = property.is_list ? read_length(property.length_type) : 1;
        if (!skip_values(property.value_type, values)) break;
      }
      if (!stream_) fail_at(element, entry);
    }
  }

 private:
  static bool has_list(const PlyElement& element) {
    for (const PlyProperty& property : element.properties) {
      if (property.is_list) return true;
    }
    return false;
  }

  // An element without lists, skipped by seek. An element of no entries may have no property
  // (entry_bytes 0), which once divided by zero here (found by fuzzing).
  void skip_fixed_size(const PlyElement& element) {
    if (element.count == 0) return;
    std::uint64_t entry_bytes = 0;
    for (const PlyProperty& property : element.properties) entry_bytes += property.value_type.bytes;
    const std::streamoff offset = stream_.tellg();
    const std::uint64_t file_size = std::filesystem::file_size(path_);
    if (!stream_ || offset < 0 || static_cast<std::uint64_t>(offset) > file_size) fail_at(element, 0);
    const auto position = static_cast<std::uint64_t>(offset);
    if (element.count > (file_size - position) / entry_bytes) fail_at(element, (file_size - position) / entry_bytes);
    stream_.seekg(static_cast<std::streamoff>(position + element.count * entry_bytes));
  }

  // A list length; sets the stream's fail bit for a negative or unreadable one.
  std::uint64_t read_length(const PlyType& type) {
    if (format_ == PlyFormat::ascii) {
      std::string token;
      std::optional<std::uint64_t> length;
      if (stream_ >> token) length = parse_count(token);
      if (!length) stream_.setstate(std::ios::failbit);
      return length.value_or(0);
    }
    unsigned char bytes[4] = {};
    if (type.bytes == 0 || type.bytes > sizeof bytes) {  // the header allows integer types only
      stream_.setstate(std::ios::failbit);
      return 0;
    }
    stream_.read(reinterpret_cast<char*>(bytes), static_cast<std::streamsize>(type.bytes));
    std::uint64_t length = 0;
    for (std::uint64_t byte = 0; byte < type.bytes; ++byte) {
      const std::uint64_t index = format_ == PlyFormat::binary_little_endian ? type.bytes - 1 - byte : byte;
      length = (length << 8) | bytes[index];
    }
    const bool negative = type.is_signed && (length >> (8 * type.bytes - 1)) != 0;
    if (negative) stream_.setstate(std::ios::failbit);
    return negative ? 0 : length;
  }

  bool skip_values(const PlyType& type, std::uint64_t count) {
    if (!stream_) return false;
    if (format_ != PlyFormat::ascii) {
      const auto bytes = static_cast<std::streamsize>(count * type.bytes);
      stream_.ignore(bytes);
      if (stream_.gcount() != bytes) stream_.setstate(std::ios::failbit);
      return static_cast<bool>(stream_);
    }
    std::string token;
    for (std::uint64_t value = 0; value < count && stream_ >> token; ++value) {
    }
    return static_cast<bool>(stream_);
  }

  [[noreturn]] void fail_at(const PlyElement& element, std::uint64_t entry) const {
    fail_mesh_file(path_, fmt::format("PLY body ends or is malformed in '{}' entry {} of {} (truncated or "
                            "corrupt)",
                            element.name, entry, element.count));
  }

  const std::string& path_;
  std::istream& stream_;
  PlyFormat format_;
};

}  // namespace

void check_ply_structure(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  const PlyHeader header = read_header(path, stream);
  BodyWalker walker(path, stream, header.format);
  for (const PlyElement& element : header.elements) walker.walk(element);
}

}  // namespace talus::mesh::detail
