// The shared GDAL helpers of ingest (see gdal_support.hpp): one place for the
// driver registration and error capture every ingest source file needs.
#include "ingest/gdal_support.hpp"

#include <cpl_error.h>
#include <gdal.h>

#include <fmt/format.h>

#include <mutex>

namespace talus::ingest::detail {

void register_gdal_drivers_once() {
  static std::once_flag registered;
  std::call_once(registered, [] { GDALAllRegister(); });
}

std::string gdal_message() {
  const std::string message = CPLGetLastErrorMsg();
  return message.empty() ? std::string() : fmt::format(" (GDAL: {})", message);
}

void fail(const std::string& description, const std::string& path, const std::string& reason) {
  throw IngestError(fmt::format("{} '{}': {}", description, path, reason));
}

QuietGdalErrors::QuietGdalErrors() {
  CPLPushErrorHandler(CPLQuietErrorHandler);
  CPLErrorReset();
}

QuietGdalErrors::~QuietGdalErrors() { CPLPopErrorHandler(); }

}  // namespace talus::ingest::detail
