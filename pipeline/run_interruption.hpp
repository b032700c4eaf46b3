// Interrupted runs: Ctrl-C (SIGINT) or SIGTERM asks the run loop to stop at
// the end of the current step, write a checkpoint and exit cleanly (a second
// Ctrl-C exits at once; a repeated SIGTERM is ignored). Also the fingerprint that ties a
// checkpoint to its scene, so a checkpoint from another config is refused.
#pragma once

#include <cstdint>
#include <string>

namespace talus::pipeline {

// Installs the handlers (idempotent); the previous ones are restored by restore_interrupt_handlers().
void install_interrupt_handlers();
void restore_interrupt_handlers();
// The signal received since install_interrupt_handlers(), or 0.
int interrupt_signal();
// For tests: behave as if `signal_number` had arrived (0 clears).
void simulate_interrupt(int signal_number);

// FNV-1a 64-bit of the resolved scene (defaults filled in), as 16 hex digits.
std::string scene_fingerprint(const std::string& resolved_toml);

}  // namespace talus::pipeline
