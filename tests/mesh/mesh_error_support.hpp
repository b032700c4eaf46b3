// The message of a MeshError, for the mesh tests that check what a bad mesh
// file or bad mesh input is told (test_mesh_errors.cpp, test_off_reader.cpp).
#pragma once

#include "mesh/mesh_io.hpp"

#include <catch2/catch_test_macros.hpp>

#include <functional>
#include <string>

namespace talus::mesh::test {

// The message of the MeshError that `action` throws; fails the test if it
// throws nothing or something else.
inline std::string mesh_error_message(const std::function<void()>& action) {
  try {
    action();
  } catch (const MeshError& error) {
    return error.what();
  }
  FAIL("no MeshError thrown");
  return {};
}

// The message of the MeshError that reading the mesh file `path` throws.
inline std::string read_error(const std::string& path) {
  return mesh_error_message([&] { read_triangle_mesh(path); });
}

}  // namespace talus::mesh::test
