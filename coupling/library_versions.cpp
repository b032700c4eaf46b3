// NetCDF headers stay in this stage's .cpp files.
#include "coupling/library_versions.hpp"

#include <netcdf.h>

namespace talus::coupling {

std::string netcdf_library_version() {
  const std::string full = nc_inq_libvers();
  return full.substr(0, full.find(' '));
}

}  // namespace talus::coupling
