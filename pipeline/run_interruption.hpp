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
// The handlers installed for the lifetime of a scope (a run, or the scenarios of a multi-scenario run).
struct InterruptHandlerScope {
  InterruptHandlerScope() { install_interrupt_handlers(); }
  ~InterruptHandlerScope() { restore_interrupt_handlers(); }
  InterruptHandlerScope(const InterruptHandlerScope&) = delete;
  InterruptHandlerScope& operator=(const InterruptHandlerScope&) = delete;
};
// The signal received since install_interrupt_handlers(), or 0.
int interrupt_signal();
// For tests: behave as if `signal_number` had arrived (0 clears).
void simulate_interrupt(int signal_number);
// In a scenario process of `talus run` (its parent's pid in TALUS_SCENARIO_PARENT): the run is
// interrupted as by SIGTERM when that parent dies, even by SIGKILL (Linux's PR_SET_PDEATHSIG), and
// at once if it is gone already. Elsewhere nothing.
void stop_when_scenario_parent_dies();
inline constexpr const char* scenario_parent_variable = "TALUS_SCENARIO_PARENT";

// FNV-1a 64-bit of the resolved scene (defaults filled in), as 16 hex digits.
std::string scene_fingerprint(const std::string& resolved_toml);

}  // namespace talus::pipeline
