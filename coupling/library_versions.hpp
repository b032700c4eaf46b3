// Versions of the coupling stage's external libraries, reported by
// `talus --version` so a run's provenance names the NetCDF it wrote with.
#pragma once

#include <string>

namespace talus::coupling {

// The netCDF-C library version string (nc_inq_libvers).
std::string netcdf_library_version();

}  // namespace talus::coupling
