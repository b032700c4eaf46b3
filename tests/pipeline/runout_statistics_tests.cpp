// The run-out figures of summary.json against hand-computed values: the mass
// fractions behind the run-out durations, the travel angle (Fahrböschung) of
// the mass centre and of the farthest 5 %, the deposit area on its grid, and
// the per-ball rest tracking behind the stop criterion.
#include "pipeline/run_statistics.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>

using namespace talus::pipeline;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double never = std::numeric_limits<double>::infinity();

BallOutcome ball(std::int64_t id, talus::dem::Vector3 start, talus::dem::Vector3 end, double mass, BallState state, double finished) {
  return {id, start, end, mass, 1.0, state, finished};
}

}  // namespace

TEST_CASE("run-out durations are the times by which 95 % and 100 % of the mass finished", "[fast][runout]") {
  const talus::dem::Vector3 o = talus::dem::Vector3::Zero();
  // Masses 1, 1, 1, 17 (total 20) finishing at 1, 2, 3 and 10 s.
  std::vector<BallOutcome> balls{ball(0, o, o, 1, BallState::rest, 1.0), ball(1, o, o, 1, BallState::water, 2.0),
                                 ball(2, o, o, 1, BallState::removed, 3.0), ball(3, o, o, 17, BallState::rest, 10.0)};
  CHECK(finished_mass_time(balls, 0.10) == 2.0);   // 2 of 20 kg
  CHECK(finished_mass_time(balls, 0.15) == 3.0);   // 3 of 20 kg
  CHECK(finished_mass_time(balls, 0.95) == 10.0);  // 19 kg needs the heavy ball
  CHECK(finished_mass_time(balls, 1.0) == 10.0);
  balls[3].state = BallState::moving;  // still moving at the end: 95 % and 100 % never reached
  balls[3].finished_time = never;
  CHECK_FALSE(finished_mass_time(balls, 0.95).has_value());
  CHECK_FALSE(finished_mass_time(balls, 1.0).has_value());
  CHECK(finished_mass_time(balls, 0.15) == 3.0);
}

TEST_CASE("the travel angle is atan(drop / horizontal travel) of the mass centre", "[fast][runout]") {
  using V = talus::dem::Vector3;
  // Two balls of 1 and 3 kg: mass centre from (0, 0, 30) to (30 sqrt(3), 0, 0) drops 30 m over 51.96 m: 30°.
  const double run = 30.0 * std::sqrt(3.0);
  std::vector<BallOutcome> balls{ball(0, V(0, 0, 40), V(run - 12.0, 0, 4), 1, BallState::rest, 1),
                                 ball(1, V(0, 0, 80.0 / 3.0), V(run + 4.0, 0, -4.0 / 3.0), 3, BallState::rest, 1)};
  REQUIRE(travel_angle(balls).has_value());
  CHECK_THAT(*travel_angle(balls), WithinAbs(30.0, 1e-12));
  // No horizontal travel: no angle.
  std::vector<BallOutcome> vertical{ball(0, V(0, 0, 10), V(0, 0, 0), 1, BallState::rest, 1)};
  CHECK_FALSE(travel_angle(vertical).has_value());
}

TEST_CASE("the farthest 5 % of the mass are the balls travelling farthest until 5 % is reached", "[fast][runout]") {
  using V = talus::dem::Vector3;
  std::vector<BallOutcome> balls;
  // 100 balls of 1 kg; ball i travels i m east and drops i m (45°), except the
  // five farthest (95..99), which drop only half their travel (26.57°).
  for (int i = 0; i < 100; ++i) {
    const double drop = i >= 95 ? 0.5 * i : i;
    balls.push_back(ball(i, V(0, 0, 100), V(i, 0, 100 - drop), 1, BallState::rest, 1));
  }
  const auto farthest = farthest_mass(balls, 0.05);
  REQUIRE(farthest.size() == 5);
  for (const auto& b : farthest) CHECK(b.id >= 95);
  CHECK_THAT(*travel_angle(farthest), WithinAbs(std::atan(0.5) * 180.0 / M_PI, 1e-12));
  const RunoutFigures figures = runout_figures(balls, 0.0);
  CHECK_THAT(*figures.travel_angle_farthest_5pct, WithinAbs(std::atan(0.5) * 180.0 / M_PI, 1e-12));
  CHECK(figures.deposit_cell_size == 2.0);  // 0: the largest diameter (radius 1 m)
}

TEST_CASE("the deposit area counts the grid cells holding a ball at rest", "[fast][runout]") {
  using V = talus::dem::Vector3;
  const V o = V::Zero();
  std::vector<BallOutcome> balls{ball(0, o, V(1, 1, 0), 1, BallState::rest, 1), ball(1, o, V(2, 9, 0), 1, BallState::rest, 1),
                                 ball(2, o, V(11, 1, 0), 1, BallState::rest, 1), ball(3, o, V(-1, -1, 0), 1, BallState::rest, 1),
                                 ball(4, o, V(55, 55, 0), 1, BallState::moving, never),
                                 ball(5, o, V(75, 55, 0), 1, BallState::water, 1)};
  // Cells of 10 m: (0, 0) twice, (1, 0), (-1, -1): three cells of 100 m²; moving and water balls do not count.
  CHECK(deposit_area(balls, 10.0) == 300.0);
  CHECK(deposit_area(balls, 100.0) == 20000.0);  // (0, 0) and (-1, -1)
}

TEST_CASE("a ball is at rest once its speed stayed below the threshold for the rest time", "[fast][runout]") {
  talus::dem::Particles particles;
  talus::dem::BallDefinition definition;
  definition.radius = 0.5;
  particles.add(definition);
  definition.position = talus::dem::Vector3(5, 0, 0);
  definition.velocity = talus::dem::Vector3(1, 0, 0);
  particles.add(definition);
  RestTracker tracker(particles, 0.05, 1.0);
  auto state = tracker.update(particles, 0.5);
  CHECK(state.remaining == 2);
  CHECK(state.finished == 0);  // ball 0 at rest since t = 0 for only 0.5 s
  CHECK_THAT(state.max_speed, WithinRel(1.0, 1e-15));
  state = tracker.update(particles, 1.0);
  CHECK(state.finished == 1);  // ball 0: 1 s below 0.05 m/s
  CHECK_FALSE(stop_reason(state, true).has_value());
  particles.velocity[1] = talus::dem::Vector3(0.03, 0.0, 0.0);
  tracker.update(particles, 2.0);                    // ball 1 slows down at t = 2 s
  CHECK(tracker.update(particles, 2.9).finished == 1);
  state = tracker.update(particles, 3.0);
  CHECK(state.finished == 2);
  CHECK(stop_reason(state, true) == "all_at_rest");
  CHECK_FALSE(stop_reason(state, false).has_value());
  CHECK(stop_reason({0.0, 0, 0}, true) == "all_removed");
}

// The engine leaves a sleeper's velocity at exactly zero until it wakes, so the tracker may skip a
// sleeper once it is at rest (dem::SleepControl::asleep, passed by the run loop). The same balls,
// looked at in full by a second tracker, must give the same step states and the same records at
// every step: 40 balls over 3,000 steps of 0.01 s, each going through awake spells (speeds drawn
// around the rest threshold) and asleep spells, some entering the water, some in the very step
// they fall asleep, with the balls reordered now and then (the asleep column moves with them).
TEST_CASE("skipping sleepers at rest changes nothing the rest tracker reports or records", "[fast][runout]") {
  constexpr std::size_t count = 40;
  constexpr double rest_speed = 0.1, rest_time = 0.5;  // m/s, s
  talus::dem::Particles particles;
  for (std::size_t i = 0; i < count; ++i) {
    talus::dem::BallDefinition definition;
    definition.radius = 0.5;
    definition.position = talus::dem::Vector3(2.0 * static_cast<double>(i), 0, 0);
    particles.add(definition);
  }
  std::vector<std::uint8_t> asleep(count, 0);
  std::set<std::int64_t> in_water;
  const auto entered = [&in_water](std::int64_t id) { return in_water.count(id) != 0; };
  RestTracker skipping(particles, rest_speed, rest_time, entered), looking(particles, rest_speed, rest_time, entered);
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::size_t skipped = 0;
  talus::dem::Particles::ColumnSpares spares;
  for (int step = 1; step <= 3000; ++step) {
    const double time = 0.01 * step;
    for (std::size_t i = 0; i < count; ++i) {
      const bool falls_asleep = !asleep[i] && unit(random) < 0.01, wakes = asleep[i] && unit(random) < 0.005;
      if (falls_asleep) asleep[i] = 1;
      if (wakes) asleep[i] = 0;
      if (asleep[i]) particles.velocity[i].setZero();
      else if (wakes || unit(random) < 0.05) particles.velocity[i] = talus::dem::Vector3(0.15 * unit(random), 0.05 * unit(random), 0);
      if ((!asleep[i] || falls_asleep) && unit(random) < 0.002) in_water.insert(particles.id[i]);
    }
    if (step % 500 == 0) {  // reversed, as a spatial sort reorders them
      std::vector<std::int32_t> reversed(count);
      for (std::size_t i = 0; i < count; ++i) reversed[i] = static_cast<std::int32_t>(count - 1 - i);
      particles.permute(reversed, spares);
      std::reverse(asleep.begin(), asleep.end());
    }
    const RestTracker::StepState fast = skipping.update(particles, time, asleep.data());
    const RestTracker::StepState full = looking.update(particles, time);
    REQUIRE(fast.finished == full.finished);
    REQUIRE(fast.max_speed == full.max_speed);
    REQUIRE(fast.remaining == full.remaining);
    skipped += fast.sleepers_skipped;
  }
  talus::dem::StateArchive fast_record, full_record;
  skipping.save_state(fast_record);
  looking.save_state(full_record);
  for (const char* column : {"run/rest_since", "run/water_time"}) {
    const std::vector<double> fast = fast_record.get<double>(column), full = full_record.get<double>(column);
    REQUIRE(fast.size() == full.size());
    for (std::size_t k = 0; k < fast.size(); ++k) CHECK(((std::isnan(fast[k]) && std::isnan(full[k])) || fast[k] == full[k]));
  }
  CHECK(in_water.size() > 3);
  CHECK(skipped > 10000);  // the skip did happen: most sleepers are at rest
}
