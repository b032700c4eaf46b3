// What a run-out run measures about its balls: which are at rest (a speed
// threshold held for a while, per ball), when the run may stop ([stop]), and
// the run-out figures of summary.json computed from each ball's start and
// end: run-out durations, travel angles (Fahrböschung) and deposit area.
// The figures are pure functions of the ball outcomes, so tests can check
// them against hand-computed values.
#pragma once

#include "dem/simulation.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace talus::pipeline {

enum class BallState { moving, rest, water, removed };
const char* state_name(BallState state);  // "moving", "rest", "water", "removed"

// One ball from release to the end of the run.
struct BallOutcome {
  std::int64_t id = 0;
  dem::Vector3 start = dem::Vector3::Zero();  // m, position at the start of the run-out
  dem::Vector3 end = dem::Vector3::Zero();    // m, at the end, or where it was removed / entered the water
  double mass = 0.0;                          // kg
  double radius = 0.0;                        // m
  BallState state = BallState::moving;
  // s: when it came to rest for good (the start of its last rest period), was
  // removed or entered the water; infinity while moving.
  double finished_time = 0.0;
};

// Per-ball rest tracking. A ball is at rest once its translational speed has
// stayed below rest_speed for rest_time (rotation is left out: the contact
// laws have no twisting resistance, so spin about the contact normal never
// decays). Balls are tracked by id, so removal and reordering do not matter.
class RestTracker {
 public:
  // `entered_water(id)`: whether a ball has entered the water (may be empty).
  RestTracker(const dem::Particles& initial, double rest_speed, double rest_time,
              std::function<bool(std::int64_t)> entered_water = {});

  struct StepState {
    double max_speed = 0.0;           // m/s, over the remaining balls
    std::size_t finished = 0;         // remaining balls at rest or in the water
    std::size_t remaining = 0;        // balls still in the simulation
    std::size_t sleepers_skipped = 0; // balls asleep and at rest, not looked at again (counted in finished)
  };
  // Call after every step with the simulation time (s). `asleep`: the engine's column of sleeping
  // balls (dem::SleepControl::asleep), or nullptr. A sleeper's velocity is zero, so one that is at
  // rest is skipped until it wakes: in the quiet end of the Åknes-scale scene, with most balls
  // asleep, this loop had 12 % of the two threads' samples (bench/RESULTS.md, issue 8, session 17).
  StepState update(const dem::Particles& particles, double time, const std::uint8_t* asleep = nullptr);

  // Every ball's outcome at `time`, the removed ones from the simulation's record.
  std::vector<BallOutcome> outcomes(const dem::Simulation& simulation) const;
  double total_mass() const { return total_mass_; }  // kg
  // Checkpoints: what update() changes (the rest and water times, the clock).
  void save_state(dem::StateArchive& archive) const;
  void restore_state(const dem::StateArchive& archive);

 private:
  double rest_speed_, rest_time_;
  std::function<bool(std::int64_t)> entered_water_;
  std::vector<dem::Vector3> start_;
  std::vector<double> mass_, radius_, rest_since_;  // rest_since: NaN while moving
  std::vector<double> water_time_;                  // NaN until the ball entered the water
  std::vector<std::uint8_t> settled_asleep_;         // 1: asleep and at rest at its last look (not checkpointed: it only saves work)
  double total_mass_ = 0.0, time_ = 0.0;
};

// Why the run ended: "all_at_rest", "all_removed" or "duration".
std::optional<std::string> stop_reason(const RestTracker::StepState& state, bool when_settled);

struct RunoutFigures {
  std::optional<double> duration_95;         // s, until 95 % of the mass is at rest, removed or in the water
  std::optional<double> duration_100;        // s, until all of it is
  std::optional<double> travel_angle_mass_centre;     // degrees
  std::optional<double> travel_angle_farthest_5pct;   // degrees
  double deposit_area = 0.0;                 // m²
  double deposit_cell_size = 0.0;            // m
};

// The time by which `fraction` of the mass has finished (nullopt: never).
std::optional<double> finished_mass_time(const std::vector<BallOutcome>& balls, double fraction);

// Fahrböschung: atan(drop / horizontal travel) of the mass centre of `balls`
// from start to end, degrees; nullopt without horizontal travel.
std::optional<double> travel_angle(const std::vector<BallOutcome>& balls);

// The balls travelling farthest horizontally that together hold at least
// `fraction` of the mass (the farthest first).
std::vector<BallOutcome> farthest_mass(const std::vector<BallOutcome>& balls, double fraction);

// Area (m²) of the square cells of size `cell_size` (m), aligned at x = y = 0,
// that hold the centre of at least one ball at rest.
double deposit_area(const std::vector<BallOutcome>& balls, double cell_size);

// All figures; cell_size 0 means the largest ball diameter.
RunoutFigures runout_figures(const std::vector<BallOutcome>& balls, double cell_size);

}  // namespace talus::pipeline
