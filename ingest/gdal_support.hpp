// Small GDAL helpers shared by the ingest .cpp files: driver registration,
// GDAL's last error message, a scope that keeps GDAL quiet, and the error
// helper that names the file. Deliberately free of GDAL headers (they stay in
// .cpp files), so only standard types cross this interface.
#pragma once

#include "ingest/raster_probe.hpp"  // IngestError

#include <string>

namespace talus::ingest::detail {

// GDALAllRegister, once per process.
void register_gdal_drivers_once();

// GDAL's last error message of this thread, as " (GDAL: ...)" or "".
std::string gdal_message();

// Throws IngestError "<description> '<path>': <reason>", e.g.
// "detachment raster file '/data/slip.tif': ...".
[[noreturn]] void fail(const std::string& description, const std::string& path, const std::string& reason);

// Silences GDAL's default stderr printing for the lifetime of the object, on
// this thread only (GDAL keeps one error handler stack per thread), and
// clears the last error.
class QuietGdalErrors {
 public:
  QuietGdalErrors();
  ~QuietGdalErrors();
  QuietGdalErrors(const QuietGdalErrors&) = delete;
  QuietGdalErrors& operator=(const QuietGdalErrors&) = delete;
};

}  // namespace talus::ingest::detail
