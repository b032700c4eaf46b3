// Progress of a run: on a terminal one live line (rewritten with '\r') with
// the simulated time, percent of the duration, steps per second and the ETA
// to the duration (an upper bound: the run may stop earlier, when settled);
// off a terminal (or always, in run.log) a log line every 10 % of the
// duration or every 30 s of wall time, whichever comes first.
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

namespace talus::pipeline {

class ProgressReporter {
 public:
  // live_line: draw the live line on `terminal` (stderr); `log` receives the interval lines.
  ProgressReporter(double duration, bool live_line, std::shared_ptr<spdlog::logger> log, std::FILE* terminal = stderr);
  // After a step: simulated time (s) and steps run so far. Cheap when nothing is due.
  void update(double time, std::uint64_t steps);
  // Ends the live line (a newline), so later output starts on a fresh line.
  void finish();

  // The text of one progress report, e.g. "t = 12.5 s of 60 s (20.8 %), 4210 steps/s, ETA 31 s".
  static std::string text(double time, double duration, double steps_per_second, double eta_seconds);
  std::size_t log_lines() const { return log_lines_; }

 private:
  using Clock = std::chrono::steady_clock;
  double duration_;
  bool live_line_;
  std::shared_ptr<spdlog::logger> log_;
  std::FILE* terminal_;
  Clock::time_point start_, last_draw_, last_log_;
  double next_log_fraction_ = 0.1;
  std::size_t log_lines_ = 0;
  bool drawn_ = false;
};

}  // namespace talus::pipeline
