// The engine fingerprint of this build, from the header generated at build
// time (scripts/engine-fingerprint.cmake, pipeline/CMakeLists.txt).
#include "pipeline/build_identity.hpp"

#include "pipeline/engine_fingerprint.hpp"  // generated

namespace talus::pipeline {

std::string_view engine_fingerprint() { return TALUS_ENGINE_FINGERPRINT; }

std::string engine_fingerprint_short() { return std::string(engine_fingerprint().substr(0, 12)); }

}  // namespace talus::pipeline
