// The long run of the reliability issue: the demo scene (configs/demo.toml,
// scenario unbonded) for FACTOR times its duration (TALUS_LONG_RUN_FACTOR,
// default 10), run by the built `talus` as a child process whose resident
// memory (VmRSS of /proc/PID/status) is sampled every 0.25 s. So that the
// whole mass stays in the run for all of it, water entry keeps the balls
// (`effects.water.after_entry = "continue"`: buoyancy and drag, settling on
// the fjord floor; with the demo's "remove" every ball has left by ~93 s)
// and the run goes to its duration (`stop.when_settled = false`). Nothing
// else of the demo changes (no sleeping balls: they would hide the very
// dynamics of a long-resting heap this checks). Checked:
//  - exit 0, stop reason `duration`, every number of energy.csv and
//    final_balls.csv finite, every ball accounted for in final_balls.csv;
//  - the energy ledger bounded: total_J (kinetic + potential + elastic +
//    dissipated + removed) within ledger_tolerance of its initial value over
//    the whole run and within tail_drift_tolerance of its value at the demo's
//    own duration from then on, both relative to the largest potential
//    energy released; kinetic energy never above the energy the ledger makes
//    available (initial kinetic + potential + elastic minus the current
//    potential, elastic and removed energies); the summed dissipation never
//    decreasing;
//  - no reheating of the deposit: kinetic energy over the last tenth of the
//    run (but not before the demo's own duration, when the heap still
//    settles) below reheating_fraction of its peak, translational energy
//    below translation_reheating_fraction of it;
//  - memory flat: while talus steps from 10 % of the duration (as it logs
//    its progress) to 100 %, VmRSS grows by less than memory_growth_bound_kib
//    (this found HDF5's metadata cache growing with every snapshot; see
//    snapshot_writer.cpp). The outputs written after the last step (the
//    dense tsunami-source grid grows with the duration) are left out.
// The bounds are stated against what the demo measured at FACTOR 10. Cost
// (2-core development machine, 2026-12-12): 277 to 313 s of CPU at FACTOR 10 (the
// packing once, then 4.9e5 steps of 2,500 balls), 89 s at FACTOR 1; FACTOR
// must be at least 1. The test prints its wall and CPU time.
// Hidden tag [.long]: ctest runs neither it nor any other hidden test (the
// fast, slow and untagged specs of tests/CMakeLists.txt all leave hidden tests
// out); run it with `build/test_pipeline "[long]"` or scripts/long-run.sh.
#include "test_support.hpp"
#include "run_directory_checks.hpp"

#include <catch2/catch_test_macros.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fcntl.h>
#include <fstream>
#include <iterator>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using namespace talus::pipeline::testing;

namespace {

// Bounds, each against what was measured on the demo at ten times its duration (2026-12-12, and
// 2026-12-13 after the ledger's dashpot and spring-release terms).
constexpr double ledger_tolerance = 5e-3;       // of the largest potential energy released; measured 5.3e-4, almost all
                                                // of it during the violent run-out (1.9e-2 before the dashpots' work
                                                // was tallied with the step's mean force and released springs booked)
constexpr double tail_drift_tolerance = 1e-4;   // of it, from the demo's own duration on; measured 1.2e-8 (2.5e-7 before)
constexpr double reheating_fraction = 1e-3;     // kinetic energy over the last tenth / its peak; measured 8.8e-6, 9.7e-5
                                                // before (spin about contact normals, which no contact law damps)
constexpr double translation_reheating_fraction = 1e-5;  // translational kinetic energy likewise; measured 7.6e-9 (7e-8 before), and
                                                         // 2.8e-6 after the neighbour-grid change reordered the sums (a
                                                         // late local rearrangement: one ball of the heap at ~3 m/s;
                                                         // spurious energy would show in the ledger drift instead)
constexpr long memory_growth_bound_kib = 8 * 1024;  // KiB, from 10 % to 100 % of the duration

struct MemorySample {
  double wall_s = 0;
  long rss_kib = 0;
  double progress = -1;  // %, of the duration, as last logged by talus before the sample (-1: not yet)
};

// The last progress figure talus logged ("t = 12.5 s of 150 s (8.3 %), ..."), read as the console file grows.
class ProgressReader {
 public:
  explicit ProgressReader(std::filesystem::path console) : console_(std::move(console)) {}
  double latest() {
    std::ifstream stream(console_, std::ios::binary);
    stream.seekg(static_cast<std::streamoff>(offset_));
    std::string text((std::istreambuf_iterator<char>(stream)), std::istreambuf_iterator<char>());
    const std::size_t complete = text.rfind('\n');
    if (complete == std::string::npos) return latest_;
    offset_ += complete + 1;
    static const std::regex percent(R"(\(([0-9.]+) %\))");
    const std::string lines = text.substr(0, complete);
    for (std::sregex_iterator it(lines.begin(), lines.end(), percent), end; it != end; ++it) latest_ = std::stod((*it)[1]);
    return latest_;
  }

 private:
  std::filesystem::path console_;
  std::size_t offset_ = 0;
  double latest_ = -1;
};

struct ChildRun {
  int exit_code = -1;
  std::vector<MemorySample> memory;
  double wall_s = 0, cpu_s = 0;  // the child's wall-clock and CPU (user + system) time
};

long resident_kib(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;  // the process has just exited
}

// Runs TALUS_EXECUTABLE with `arguments` (its output to `console`), sampling its VmRSS every 0.25 s.
ChildRun run_sampled(const std::vector<std::string>& arguments, const std::filesystem::path& console) {
  std::vector<char*> argv;
  std::string executable = TALUS_EXECUTABLE;
  argv.push_back(executable.data());
  std::vector<std::string> copies = arguments;
  for (std::string& argument : copies) argv.push_back(argument.data());
  argv.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const int out = open(console.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out >= 0) {
      dup2(out, 1);
      dup2(out, 2);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  ChildRun run;
  ProgressReader progress(console);
  int status = 0;
  rusage usage{};
  while (true) {
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double logged = progress.latest();
    const long rss = resident_kib(pid);
    if (wait4(pid, &status, WNOHANG, &usage) == pid) break;
    if (rss > 0) run.memory.push_back({now, rss, logged});
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.cpu_s = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
              1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  return run;
}

// A CSV file as named columns of numbers; REQUIREs every cell of `numeric` columns to parse.
std::map<std::string, std::vector<double>> numeric_columns(const std::filesystem::path& file,
                                                           const std::vector<std::string>& skipped = {}) {
  const auto rows = read_consistent_csv(file);
  std::map<std::string, std::vector<double>> columns;
  for (std::size_t c = 0; c < rows.front().size(); ++c) {
    const std::string& name = rows.front()[c];
    if (std::find(skipped.begin(), skipped.end(), name) != skipped.end()) continue;
    std::vector<double>& values = columns[name];
    for (std::size_t r = 1; r < rows.size(); ++r) values.push_back(std::strtod(rows[r][c].c_str(), nullptr));
  }
  return columns;
}

std::size_t non_finite_count(const std::map<std::string, std::vector<double>>& columns) {
  std::size_t count = 0;
  for (const auto& [name, values] : columns)
    for (const double value : values) count += std::isfinite(value) ? 0 : 1;
  return count;
}

double demo_duration(const std::string& demo) {
  const std::string content = text_of(demo);
  std::smatch match;
  REQUIRE(std::regex_search(content, match, std::regex(R"(\[time\]\s*\n\s*duration\s*=\s*([0-9.eE+]+))")));
  return std::stod(match[1]);
}

double duration_factor() {
  const char* factor = std::getenv("TALUS_LONG_RUN_FACTOR");
  return factor ? std::stod(factor) : 10.0;
}

// The energy ledger of energy.csv (see the file's header comment); `settled_from`: the demo's own duration, s.
void check_energy(const std::map<std::string, std::vector<double>>& e, double settled_from) {
  const auto& time = e.at("time_s");
  const auto& kinetic_t = e.at("kinetic_translation_J");
  const auto& kinetic_r = e.at("kinetic_rotation_J");
  const auto& potential = e.at("potential_J");
  const auto& elastic = e.at("elastic_J");
  const auto& removed = e.at("removed_J");
  const auto& total = e.at("total_J");
  const std::size_t rows = total.size();
  REQUIRE(rows > 10);
  double released = 0;
  for (std::size_t r = 0; r < rows; ++r) released = std::max(released, potential[0] - potential[r]);
  REQUIRE(released > 0);
  double peak_kinetic = 0, worst_ledger = 0, worst_excess = 0, late_kinetic = 0, late_translation = 0, tail_drift = 0;
  double dissipated_before = 0, worst_dissipation_decrease = 0;
  std::size_t settled_row = rows;
  for (std::size_t r = 0; r < rows; ++r) {
    const double kinetic = kinetic_t[r] + kinetic_r[r];
    const double available = kinetic_t[0] + kinetic_r[0] + potential[0] + elastic[0] - potential[r] - elastic[r] - removed[r];
    peak_kinetic = std::max(peak_kinetic, kinetic);
    worst_ledger = std::max(worst_ledger, std::abs(total[r] - total[0]));
    worst_excess = std::max(worst_excess, kinetic - available);
    if (time[r] >= std::max(settled_from, 0.9 * time.back())) {  // the last tenth, once past the demo's duration
      late_kinetic = std::max(late_kinetic, kinetic);
      late_translation = std::max(late_translation, kinetic_t[r]);
    }
    if (settled_row == rows && time[r] >= settled_from) settled_row = r;
    if (settled_row < rows) tail_drift = std::max(tail_drift, std::abs(total[r] - total[settled_row]));
    double dissipated = 0;
    for (const auto& [name, values] : e)
      if (name.rfind("dissipated_", 0) == 0) dissipated += values[r];
    if (r > 0) worst_dissipation_decrease = std::max(worst_dissipation_decrease, dissipated_before - dissipated);
    dissipated_before = dissipated;
  }
  INFO("released " << released << " J; ledger error up to " << worst_ledger / released << " of it, after "
                   << settled_from << " s " << tail_drift / released << "; kinetic above the energy available by up to "
                   << worst_excess << " J; dissipation decreasing by up to " << worst_dissipation_decrease
                   << " J; peak kinetic " << peak_kinetic << " J, over the last tenth " << late_kinetic
                   << " J (translation " << late_translation << " J)");
  std::cout << "[figure] long run: released " << released << " J, ledger error " << worst_ledger / released
            << " of it (after " << settled_from << " s: " << tail_drift / released << "), kinetic excess " << worst_excess
            << " J, peak kinetic " << peak_kinetic << " J, last tenth " << late_kinetic / peak_kinetic
            << " of it (translation " << late_translation / peak_kinetic << ")\n";
  REQUIRE(settled_row < rows);
  CHECK(worst_ledger <= ledger_tolerance * released);
  CHECK(tail_drift <= tail_drift_tolerance * released);
  CHECK(worst_excess <= ledger_tolerance * released);
  CHECK(worst_dissipation_decrease <= 1e-9 * released);
  CHECK(late_kinetic <= reheating_fraction * peak_kinetic);
  CHECK(late_translation <= translation_reheating_fraction * peak_kinetic);
}

// Memory over the stepping: from the first sample after talus logged 10 % of the duration to the last
// before it logged 100 % (then it writes its outputs: the dense tsunami-source grid, cells x intervals,
// whose size grows with the duration by design; that peak is printed, not bounded here).
void check_memory(const ChildRun& run) {
  long reference = -1, largest = 0, peak = 0;
  std::size_t stepping = 0;
  double reference_wall = 0;
  for (const MemorySample& sample : run.memory) {
    peak = std::max(peak, sample.rss_kib);
    if (sample.progress < 10.0 || sample.progress >= 100.0) continue;
    if (reference < 0) {
      reference = sample.rss_kib;
      reference_wall = sample.wall_s;
    }
    largest = std::max(largest, sample.rss_kib);
    ++stepping;
  }
  INFO("VmRSS " << reference << " KiB at " << reference_wall << " s (10 % logged), at most " << largest << " KiB up to 100 % ("
                << stepping << " samples), peak " << peak << " KiB with the outputs, over " << run.wall_s << " s");
  std::cout << "[figure] long run: VmRSS " << reference << " KiB at 10 % of the duration, at most " << largest
            << " KiB up to 100 %, growth " << largest - reference << " KiB over " << stepping << " samples; peak "
            << peak << " KiB while writing the outputs\n";
  REQUIRE(stepping >= 20);
  CHECK(largest - reference < memory_growth_bound_kib);
}

}  // namespace

TEST_CASE("the demo scene for ten times its duration: no NaN, energy bounded, memory flat", "[.long]") {
  const std::string demo = std::string(TALUS_SOURCE_DIR) + "/configs/demo.toml";
  const double duration = duration_factor() * demo_duration(demo);
  ScratchDirectory scratch;
  const auto run_directory = scratch.path() / "long";
  const ChildRun run = run_sampled({"run", demo, "--scenario", "unbonded", "-o", run_directory.string(), "--threads", "1",
                                    "--set", "effects.water.after_entry=continue", "--set", "stop.when_settled=false",
                                    "--set", "time.duration=" + std::to_string(duration)},
                                   scratch.path() / "console.log");
  const std::string output = text_of(scratch.path() / "console.log");
  INFO(output.substr(output.size() > 4000 ? output.size() - 4000 : 0));
  REQUIRE(run.exit_code == 0);
  std::cout << "[figure] long run: " << duration << " s simulated in " << run.wall_s << " s wall, " << run.cpu_s
            << " s CPU\n";

  const auto summary = json_of(run_directory / "summary.json");
  CHECK(summary["stop_reason"] == "duration");
  CHECK(std::abs(summary["simulated_time_s"].get<double>() - duration) < 0.01);

  const auto energy = numeric_columns(run_directory / "energy.csv");
  CHECK(non_finite_count(energy) == 0);
  check_energy(energy, demo_duration(demo));

  const auto balls = numeric_columns(run_directory / "final_balls.csv", {"state"});
  CHECK(non_finite_count(balls) == 0);
  CHECK(balls.at("id").size() == summary["ball_count"].get<std::size_t>());
  check_memory(run);
}
