// From rasters written here with GDAL to wall meshes: plane, cone, V-valley
// and the wedge between two planes go through ingest_terrain and then the
// error-bounded TIN. The triangle count falls as the tolerance grows and
// every raster cell centre lies within the tolerance of the mesh.
#include "ingest/terrain_ingest.hpp"
#include "mesh/terrain_mesh.hpp"
#include "support/scratch_directory.hpp"
#include "synthetic_inputs.hpp"

#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

using talus::test::RasterLayout;
using talus::test::ScratchDirectory;

namespace {

// 120 x 100 cells of 2 m in UTM 33 N.
const RasterLayout layout{500000.0, 5000200.0, 2.0, 120, 100, "EPSG:32633"};

double u_of(double x) { return x - 500000.0; }
double v_of(double y) { return y - 5000000.0; }

struct Shape {
  std::string name;
  std::function<double(double, double)> elevation;  // m
};

std::vector<Shape> shapes() {
  return {
      {"plane", [](double x, double y) { return 50.0 + 0.3 * u_of(x) - 0.2 * v_of(y); }},
      {"cone", [](double x, double y) { return std::max(0.0, 60.0 - 0.5 * std::hypot(u_of(x) - 120.0, v_of(y) - 100.0)); }},
      {"v_valley", [](double x, double y) { return 20.0 + 0.6 * std::abs(u_of(x) - 120.0) + 0.1 * v_of(y); }},
      {"wedge", [](double x, double y) { return std::min(100.0 + 0.5 * u_of(x), 250.0 - 0.4 * u_of(x)) + 0.05 * v_of(y); }},
  };
}

}  // namespace

TEST_CASE("GDAL rasters become TINs whose size falls with the tolerance, every cell centre within it", "[fast]") {
  const ScratchDirectory directory("rasters-to-meshes");
  for (const Shape& shape : shapes()) {
    INFO(shape.name);
    talus::ingest::IngestRequest request;
    request.terrain = talus::test::write_geotiff(directory.file(shape.name + ".tif"), layout, shape.elevation);
    const auto inputs = talus::ingest::ingest_terrain(request);
    std::int64_t previous = std::numeric_limits<std::int64_t>::max(), first = 0, last = 0;
    for (const double tolerance : {0.01, 0.1, 1.0, 5.0}) {
      talus::mesh::MeshOptions options;
      options.vertical_tolerance = tolerance;
      const auto result = talus::mesh::mesh_height_grid(inputs.terrain, options);
      INFO("tolerance " << tolerance << " m: " << talus::mesh::summary(result.report));
      CHECK(result.report.tolerance_met);
      CHECK(result.report.max_vertical_error <= tolerance + 1e-9);
      CHECK(result.report.triangle_count <= previous);
      CHECK(result.report.measured_cell_count == static_cast<std::int64_t>(inputs.terrain.valid_cell_count()));
      previous = result.report.triangle_count;
      if (first == 0) first = result.report.triangle_count;
      last = result.report.triangle_count;
    }
    if (shape.name == "plane") CHECK(first == 2);  // a plane is two triangles at any tolerance
    else CHECK(last < first);
  }
}
