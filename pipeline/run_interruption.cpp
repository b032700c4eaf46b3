// See run_interruption.hpp. The handler only stores the signal number in a
// lock-free atomic (all a signal handler may safely do) and re-arms the
// default action, so that a second Ctrl-C ends a run that is stuck.
#include "pipeline/run_interruption.hpp"

#include <atomic>
#include <csignal>
#include <cstdio>

namespace talus::pipeline {

namespace {

std::atomic<int> received_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);
struct sigaction previous_interrupt, previous_terminate;
bool installed = false;

extern "C" void on_signal(int signal_number) {
  received_signal.store(signal_number);
  std::signal(signal_number, SIG_DFL);
}

}  // namespace

void install_interrupt_handlers() {
  if (installed) return;
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, &previous_interrupt);
  sigaction(SIGTERM, &action, &previous_terminate);
  installed = true;
}

void restore_interrupt_handlers() {
  if (!installed) return;
  sigaction(SIGINT, &previous_interrupt, nullptr);
  sigaction(SIGTERM, &previous_terminate, nullptr);
  installed = false;
}

int interrupt_signal() { return received_signal.load(); }

void simulate_interrupt(int signal_number) { received_signal.store(signal_number); }

std::string scene_fingerprint(const std::string& resolved_toml) {
  std::uint64_t hash = 14695981039346656037ull;  // FNV-1a 64-bit offset basis
  for (const unsigned char c : resolved_toml) {
    hash ^= c;
    hash *= 1099511628211ull;  // FNV prime
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace talus::pipeline
