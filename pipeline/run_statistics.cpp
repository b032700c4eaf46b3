// Rest tracking, the stop rule and the run-out figures (see run_statistics.hpp).
#include "pipeline/run_statistics.hpp"

#include "pipeline/errors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <utility>

namespace talus::pipeline {

namespace {

constexpr double not_yet = std::numeric_limits<double>::quiet_NaN();
constexpr double pi = 3.14159265358979323846;

double horizontal_distance(const dem::Vector3& a, const dem::Vector3& b) { return std::hypot(a.x() - b.x(), a.y() - b.y()); }

}  // namespace

const char* state_name(BallState state) {
  switch (state) {
    case BallState::moving: return "moving";
    case BallState::rest: return "rest";
    case BallState::water: return "water";
    case BallState::removed: return "removed";
  }
  return "?";
}

RestTracker::RestTracker(const dem::Particles& initial, double rest_speed, double rest_time,
                         std::function<bool(std::int64_t)> entered_water)
    : rest_speed_(rest_speed), rest_time_(rest_time), entered_water_(std::move(entered_water)) {
  std::int64_t largest_id = -1;
  for (const auto id : initial.id) largest_id = std::max(largest_id, id);
  const auto size = static_cast<std::size_t>(largest_id + 1);
  start_.assign(size, dem::Vector3::Zero());
  mass_.assign(size, 0.0);
  radius_.assign(size, 0.0);
  rest_since_.assign(size, not_yet);
  water_time_.assign(size, not_yet);
  settled_asleep_.assign(size, 0);
  for (std::size_t i = 0; i < initial.size(); ++i) {
    const auto id = static_cast<std::size_t>(initial.id[i]);
    start_[id] = initial.position[i];
    mass_[id] = initial.mass[i];
    radius_[id] = initial.radius[i];
    total_mass_ += initial.mass[i];
    if (initial.velocity[i].norm() < rest_speed_) rest_since_[id] = 0.0;
  }
}

RestTracker::StepState RestTracker::update(const dem::Particles& particles, double time, const std::uint8_t* asleep) {
  time_ = time;
  // Sums in locals, not in the returned state, which the compiler kept in memory (a load and a store
  // of the running maximum per ball). The largest squared speed, rooted once, is the largest speed
  // exactly (the rounded square root is monotonic).
  double max_speed_squared = 0.0;  // m²/s²
  std::size_t finished = 0, sleepers_skipped = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const auto id = static_cast<std::size_t>(particles.id[i]);
    // A sleeper at rest stays so, with speed 0, until it wakes: nothing of its record can change.
    if (asleep != nullptr && asleep[i] && settled_asleep_[id]) {
      ++finished;
      ++sleepers_skipped;
      continue;
    }
    const double speed_squared = particles.velocity[i].squaredNorm();
    max_speed_squared = std::max(max_speed_squared, speed_squared);
    if (std::sqrt(speed_squared) < rest_speed_) {
      if (std::isnan(rest_since_[id])) rest_since_[id] = time;
    } else {
      rest_since_[id] = not_yet;
    }
    if (entered_water_ && std::isnan(water_time_[id]) && entered_water_(particles.id[i])) water_time_[id] = time;
    const bool at_rest = !std::isnan(rest_since_[id]) && time - rest_since_[id] >= rest_time_ * (1.0 - 1e-12);
    if (at_rest || !std::isnan(water_time_[id])) ++finished;
    settled_asleep_[id] = asleep != nullptr && asleep[i] && at_rest;
  }
  StepState state;
  state.max_speed = std::sqrt(max_speed_squared);
  state.finished = finished;
  state.remaining = particles.size();
  state.sleepers_skipped = sleepers_skipped;
  return state;
}

std::vector<BallOutcome> RestTracker::outcomes(const dem::Simulation& simulation) const {
  std::vector<BallOutcome> result;
  const dem::Particles& p = simulation.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto id = static_cast<std::size_t>(p.id[i]);
    BallOutcome ball{p.id[i], start_[id], p.position[i], mass_[id], radius_[id], BallState::moving,
                     std::numeric_limits<double>::infinity()};
    const bool at_rest = !std::isnan(rest_since_[id]) && time_ - rest_since_[id] >= rest_time_ * (1.0 - 1e-12);
    if (!std::isnan(water_time_[id])) {
      ball.state = BallState::water;
      ball.finished_time = water_time_[id];
    } else if (at_rest) {
      ball.state = BallState::rest;
      ball.finished_time = rest_since_[id];
    }
    result.push_back(ball);
  }
  for (const dem::RemovedBall& removed : simulation.removed_balls()) {
    const auto id = static_cast<std::size_t>(removed.id);
    const bool water = removed.reason.rfind("water", 0) == 0 || !std::isnan(water_time_[id]);
    const double when = std::isnan(water_time_[id]) ? removed.time : water_time_[id];
    result.push_back({removed.id, start_[id], removed.position, removed.mass, removed.radius,
                      water ? BallState::water : BallState::removed, when});
  }
  std::sort(result.begin(), result.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return result;
}

std::optional<std::string> stop_reason(const RestTracker::StepState& state, bool when_settled) {
  if (!when_settled) return std::nullopt;
  if (state.remaining == 0) return "all_removed";
  if (state.finished == state.remaining) return "all_at_rest";
  return std::nullopt;
}

std::optional<double> finished_mass_time(const std::vector<BallOutcome>& balls, double fraction) {
  std::vector<std::pair<double, double>> by_time;  // (finished time, mass)
  double total = 0.0;
  for (const auto& ball : balls) {
    by_time.emplace_back(ball.finished_time, ball.mass);
    total += ball.mass;
  }
  std::sort(by_time.begin(), by_time.end());
  double mass = 0.0;
  for (const auto& [time, ball_mass] : by_time) {
    if (!std::isfinite(time)) break;
    mass += ball_mass;
    if (mass >= fraction * total * (1.0 - 1e-12)) return time;
  }
  return std::nullopt;
}

std::optional<double> travel_angle(const std::vector<BallOutcome>& balls) {
  dem::Vector3 start = dem::Vector3::Zero(), end = dem::Vector3::Zero();
  double total = 0.0;
  for (const auto& ball : balls) {
    start += ball.mass * ball.start;
    end += ball.mass * ball.end;
    total += ball.mass;
  }
  if (!(total > 0.0)) return std::nullopt;
  start /= total;
  end /= total;
  const double horizontal = horizontal_distance(start, end);
  if (!(horizontal > 1e-9)) return std::nullopt;
  return std::atan2(start.z() - end.z(), horizontal) * 180.0 / pi;
}

std::vector<BallOutcome> farthest_mass(const std::vector<BallOutcome>& balls, double fraction) {
  std::vector<BallOutcome> sorted = balls;
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
    return horizontal_distance(a.start, a.end) > horizontal_distance(b.start, b.end);
  });
  double total = 0.0;
  for (const auto& ball : balls) total += ball.mass;
  std::vector<BallOutcome> result;
  double mass = 0.0;
  for (const auto& ball : sorted) {
    if (mass >= fraction * total * (1.0 - 1e-12)) break;
    result.push_back(ball);
    mass += ball.mass;
  }
  return result;
}

double deposit_area(const std::vector<BallOutcome>& balls, double cell_size) {
  std::set<std::pair<long long, long long>> cells;
  for (const auto& ball : balls)
    if (ball.state == BallState::rest)
      cells.emplace(static_cast<long long>(std::floor(ball.end.x() / cell_size)),
                    static_cast<long long>(std::floor(ball.end.y() / cell_size)));
  return static_cast<double>(cells.size()) * cell_size * cell_size;
}

RunoutFigures runout_figures(const std::vector<BallOutcome>& balls, double cell_size) {
  RunoutFigures figures;
  figures.duration_95 = finished_mass_time(balls, 0.95);
  figures.duration_100 = finished_mass_time(balls, 1.0);
  figures.travel_angle_mass_centre = travel_angle(balls);
  figures.travel_angle_farthest_5pct = travel_angle(farthest_mass(balls, 0.05));
  double largest_radius = 0.0;
  for (const auto& ball : balls) largest_radius = std::max(largest_radius, ball.radius);
  figures.deposit_cell_size = cell_size > 0.0 ? cell_size : 2.0 * largest_radius;
  if (figures.deposit_cell_size > 0.0) figures.deposit_area = deposit_area(balls, figures.deposit_cell_size);
  return figures;
}

void RestTracker::save_state(dem::StateArchive& archive) const {
  archive.put("run/rest_since", rest_since_);
  archive.put("run/water_time", water_time_);
  archive.put_value("run/tracker_time", time_);
}

void RestTracker::restore_state(const dem::StateArchive& archive) {
  rest_since_ = archive.get<double>("run/rest_since");
  water_time_ = archive.get<double>("run/water_time");
  time_ = archive.get_value<double>("run/tracker_time");
  if (rest_since_.size() != start_.size() || water_time_.size() != start_.size())
    throw InputError("the checkpoint's rest record does not fit this scene's balls");
  settled_asleep_.assign(start_.size(), 0);  // looked at again from the next update on
}

}  // namespace talus::pipeline
