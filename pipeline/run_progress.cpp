// The live progress line and the interval log lines (see run_progress.hpp).
#include "pipeline/run_progress.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace talus::pipeline {

ProgressReporter::ProgressReporter(double duration, bool live_line, std::shared_ptr<spdlog::logger> log, std::FILE* terminal)
    : duration_(duration), live_line_(live_line), log_(std::move(log)), terminal_(terminal), start_(Clock::now()),
      last_draw_(start_), last_log_(start_) {}

std::string ProgressReporter::text(double time, double duration, double steps_per_second, double eta_seconds) {
  return fmt::format("t = {:.4g} s of {:.4g} s ({:.1f} %), {:.0f} steps/s, ETA {:.0f} s", time, duration,
                     100.0 * time / duration, steps_per_second, std::max(eta_seconds, 0.0));
}

void ProgressReporter::update(double time, std::uint64_t steps) {
  const auto now = Clock::now();
  const bool draw = live_line_ && now - last_draw_ >= std::chrono::milliseconds(500);
  const double fraction = time / duration_;
  const bool log_due = fraction + 1e-12 >= next_log_fraction_ || now - last_log_ >= std::chrono::seconds(30);
  if (!draw && !log_due) return;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0.0 ? static_cast<double>(steps) / elapsed : 0.0;
  const double eta = fraction > 0.0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
  const std::string line = text(time, duration_, rate, eta);
  if (draw) {
    std::fprintf(terminal_, "\r%s\033[K", line.c_str());
    std::fflush(terminal_);
    last_draw_ = now;
    drawn_ = true;
  }
  if (log_due) {
    if (log_) log_->info("{}", line);
    ++log_lines_;
    last_log_ = now;
    while (next_log_fraction_ <= fraction + 1e-12) next_log_fraction_ += 0.1;
  }
}

void ProgressReporter::finish() {
  if (drawn_) {
    std::fprintf(terminal_, "\n");
    std::fflush(terminal_);
  }
  drawn_ = false;
}

}  // namespace talus::pipeline
