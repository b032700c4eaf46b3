// What identifies the build that wrote an output: the Talus version and the
// engine fingerprint (a SHA-256 of the dem/ and mesh/ code and of the build
// settings, made at build time by scripts/engine-fingerprint.cmake). Two builds
// of one version with different fingerprints may differ in the last bits of a
// run, so the stage cache's keys carry the fingerprint, a checkpoint is resumed
// only by the build that wrote it, and summaries, wave-model sources and the
// accuracy study record it. Only build_identity.cpp includes the generated
// header, so a change to the engine recompiles one file of this stage.
#pragma once

#include <string>
#include <string_view>

namespace talus::pipeline {

// This build's engine fingerprint: 64 hex digits of SHA-256.
std::string_view engine_fingerprint();

// Its first 12 digits, as `talus --version` prints them.
std::string engine_fingerprint_short();

}  // namespace talus::pipeline
