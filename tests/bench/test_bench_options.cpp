// The benchmarks' command-line options and the interleaved size sweep: each
// option reaches the scene where given and leaves the scene's own value where
// not, and stepping the sizes in turn (`slope_sweep_interleaved`) leaves every
// size in the state that running it alone gives, to the last digit: the
// interleaving moves only the timing, never the work timed.
#include "bench/benchmarks.hpp"
#include "bench/scenes.hpp"
#include "support/scratch_directory.hpp"

#include <catch2/catch_test_macros.hpp>

#include <cstdio>
#include <fcntl.h>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <unistd.h>

using namespace talus;

namespace {

// What `run` prints to standard output (file descriptor 1, where the benchmarks' printf goes).
std::string printed_by(const std::function<void()>& run) {
  test::ScratchDirectory directory("bench-output");
  const std::string file = directory.file("stdout.txt");
  std::fflush(stdout);
  const int saved = ::dup(1);
  const int target = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  REQUIRE(saved >= 0);
  REQUIRE(target >= 0);
  ::dup2(target, 1);
  ::close(target);
  const auto restore = [saved] {
    std::fflush(stdout);
    ::dup2(saved, 1);
    ::close(saved);
  };
  try {
    run();
  } catch (...) {
    restore();
    throw;
  }
  restore();
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The position checksum of `slope --scale S`: the digits after "position checksum " on its end-state line.
std::string slope_checksum(const std::string& printed) {
  const std::string key = "position checksum ";
  const std::size_t at = printed.find(key);
  REQUIRE(at != std::string::npos);
  const std::size_t start = at + key.size();
  return printed.substr(start, printed.find(' ', start) - start);
}

// The checksum column of the interleaved sweep's row for `scale` (its row starts with the scale, "%10.1f").
std::string interleaved_checksum(const std::string& printed, const std::string& scale) {
  std::istringstream lines(printed);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string first, balls, cost, even, odd, checksum;
    if (words >> first >> balls >> cost >> even >> odd >> checksum && first == scale) return checksum;
  }
  FAIL("no row for scale " << scale << " in:\n" << printed);
  return {};
}

}  // namespace

TEST_CASE("bench: the run options reach the scene where given, the scene's own values stay where not", "[bench][fast]") {
  bench::BenchmarkOptions options;
  options.scale = 0.05;  // about 500 balls
  options.threads = 2;
  const bench::Scene own = bench::make_slope_scene(options, bench::RollingModel::sag_effect);

  bench::Scene scene = bench::make_slope_scene(options, bench::RollingModel::sag_effect);
  bench::apply_run_options(scene, options);
  CHECK(scene.settings.threads == 2);
  CHECK(scene.settings.skin == own.settings.skin);
  CHECK(scene.settings.sort_interval == own.settings.sort_interval);
  CHECK(scene.settle_steps == own.settle_steps);
  CHECK(scene.timed_steps == own.timed_steps);

  options.skin = 0.7;
  options.sort_interval = 5;
  options.settle_steps = 11;
  options.steps = 13;
  bench::apply_run_options(scene, options);
  CHECK(scene.settings.skin == 0.7);
  CHECK(scene.settings.sort_interval == 5u);
  CHECK(scene.settle_steps == 11);
  CHECK(scene.timed_steps == 13);

  options.sort_interval = 0;  // 0 is "never", a value of its own, not "the scene's own"
  options.settle_steps = 0;
  bench::apply_run_options(scene, options);
  CHECK(scene.settings.sort_interval == 0u);
  CHECK(scene.settle_steps == 0);
}

TEST_CASE("bench: the sizes stepped in turn end where each size run alone ends, to the last digit", "[bench][slow]") {
  // --scale 5: the sweep's sizes up to 50,139 balls (2,055, 10,362 and 50,139: the largest above
  // the contact law's prefetching threshold); 1,000 steps, two rounds of 500 a size.
  bench::BenchmarkOptions options;
  options.steps = 1000;
  options.scale = 5.0;
  const std::string interleaved = printed_by([&] { bench::run_benchmark("slope_sweep_interleaved", options); });
  for (const auto& [scale, label] : {std::pair{0.2, "0.2"}, std::pair{5.0, "5.0"}}) {
    bench::BenchmarkOptions alone = options;
    alone.scale = scale;
    const std::string printed = printed_by([&] { bench::run_benchmark("slope", alone); });
    INFO("scale " << label);
    CHECK(interleaved_checksum(interleaved, label) == slope_checksum(printed));
  }
}
