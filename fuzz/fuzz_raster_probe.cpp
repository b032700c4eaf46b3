// libFuzzer harness: raster ingest (GDAL open, geotransform, CRS, band read,
// nodata count) on arbitrary bytes presented as a GeoTIFF. Bad files must
// come back as IngestError naming the file.
#include "fuzz/fuzz_support.hpp"
#include "ingest/raster_probe.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 1 << 16) return 0;  // small inputs only: GDAL may allocate what a header declares
  const auto path = talus::fuzz::input_file(data, size, ".tif");
  try {
    (void)talus::ingest::probe_raster(path.string());
  } catch (const talus::ingest::IngestError&) {
  }
  return 0;
}
