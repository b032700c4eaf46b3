// libFuzzer harness: wall-mesh files (PLY, STL, OBJ through Talus's checks
// and CGAL's readers, OFF through Talus's own reader). The first byte picks the format, the rest is
// the file. Bad files must come back as MeshError naming the file.
#include "fuzz/fuzz_support.hpp"
#include "mesh/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > 1 << 16) return 0;
  static const char* const extensions[] = {".off", ".ply", ".stl", ".obj"};
  const auto path = talus::fuzz::input_file(data + 1, size - 1, extensions[data[0] % 4]);
  try {
    (void)talus::mesh::read_triangle_mesh(path.string());
  } catch (const talus::mesh::MeshError&) {
  }
  return 0;
}
