// See run_interruption.hpp. The handler only stores the signal number in a
// lock-free atomic (all a signal handler may safely do). A repeated SIGTERM is
// ignored: `timeout`, systemd and container runtimes send it to the process and
// to its process group, i.e. twice, and the checkpoint must still be written. A
// second Ctrl-C (SIGINT) ends a run that is stuck at once (_exit, 130).
#include "pipeline/run_interruption.hpp"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <sys/prctl.h>
#include <unistd.h>

namespace talus::pipeline {

namespace {

std::atomic<int> received_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);
struct sigaction previous_interrupt, previous_terminate;
bool installed = false;

extern "C" void on_signal(int signal_number) {
  const int earlier = received_signal.exchange(signal_number);
  if (earlier == SIGINT && signal_number == SIGINT) _exit(128 + SIGINT);
  if (earlier != 0) received_signal.store(earlier);  // the first signal is the one reported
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

void stop_when_scenario_parent_dies() {
  const char* parent = std::getenv(scenario_parent_variable);
  if (parent == nullptr) return;
  prctl(PR_SET_PDEATHSIG, SIGTERM);
  if (std::to_string(getppid()) != parent) simulate_interrupt(SIGTERM);  // it died before the line above
}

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
