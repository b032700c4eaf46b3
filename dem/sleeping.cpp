// The sleeping-ball controller; see the header for the rules.
#include "dem/sleeping.hpp"

#include "dem/work_columns.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace talus::dem {

SleepControl::SleepControl(const SleepSettings& settings, std::size_t ball_count)
    : settings_(settings), asleep_(ball_count, 0), quiet_time_(ball_count, 0.0) {
  if (!(settings_.speed > 0.0)) throw std::invalid_argument("sleep speed must be > 0 m/s");
  if (!(settings_.time >= 0.0)) throw std::invalid_argument("sleep time must be >= 0 s");
  if (!(settings_.wake_speed >= settings_.speed))
    throw std::invalid_argument("sleep wake_speed must be >= speed (a ball slower than speed counts as quiet)");
  rebuild_awake_list();
}

void SleepControl::rebuild_awake_list() {
  awake_.clear();
  for (std::size_t i = 0; i < asleep_.size(); ++i)
    if (!asleep_[i]) awake_.push_back(static_cast<std::int32_t>(i));
}

void SleepControl::wake(std::size_t ball, Particles& particles) {
  asleep_[ball] = 0;
  quiet_time_[ball] = 0.0;
  // Its force holds only what this step's partial evaluation added (no wall contacts, no
  // sleeper pairs): cleared, so the next first half-kick adds nothing, and the ball starts
  // from rest with the full forces of the next evaluation.
  particles.force[ball].setZero();
  particles.torque[ball].setZero();
  ++wake_count_;
}

void SleepControl::wake_all(Particles& particles) {
  for (std::size_t i = 0; i < asleep_.size(); ++i)
    if (asleep_[i]) wake(i, particles);
  changed_ = true;
  rebuild_awake_list();
}

void SleepControl::on_rebuild(const NeighbourSearch& search, const std::vector<std::uint8_t>& touching) {
  boundary_pairs_.clear();
  boundary_touching_.clear();
  reserve_with_headroom(boundary_pairs_, search.active_pair_count());  // room for all: no allocation as sleep spreads
  reserve_with_headroom(boundary_touching_, search.active_pair_count());
  const auto& first = search.pair_first();
  const auto& second = search.pair_second();
  for (std::size_t k = 0; k < search.active_pair_count(); ++k) {
    if (asleep_[static_cast<std::size_t>(first[k])] == asleep_[static_cast<std::size_t>(second[k])]) continue;
    boundary_pairs_.push_back(static_cast<std::int32_t>(k));
    boundary_touching_.push_back(k < touching.size() ? touching[k] : 0);
  }
}

void SleepControl::before_removal(const std::vector<std::int32_t>& kept, const NeighbourSearch& search,
                                  const std::vector<std::uint8_t>& touching, Particles& particles) {
  std::vector<std::uint8_t>& stays = spare_asleep_;  // free outside on_permute
  fill_column(stays, asleep_.size(), std::uint8_t{0});
  for (const std::int32_t i : kept) stays[static_cast<std::size_t>(i)] = 1;
  const auto& first = search.pair_first();
  const auto& second = search.pair_second();
  bool any = false;
  for (std::size_t k = 0; k < touching.size() && k < search.pair_count(); ++k) {
    if (!touching[k]) continue;
    const auto i = static_cast<std::size_t>(first[k]), j = static_cast<std::size_t>(second[k]);
    if (i >= stays.size() || j >= stays.size()) continue;
    if (!stays[i] && stays[j] && asleep_[j]) wake(j, particles), any = true;
    if (!stays[j] && stays[i] && asleep_[i]) wake(i, particles), any = true;
  }
  changed_ = changed_ || any;
}

void SleepControl::on_permute(const std::vector<std::int32_t>& kept) {
  gather_column(asleep_, kept, spare_asleep_);
  gather_column(quiet_time_, kept, spare_quiet_time_);
  rebuild_awake_list();
  boundary_pairs_.clear();  // the lists are rebuilt next
  boundary_touching_.clear();
}

// Each ball's linked balls, over the links that hold, as compressed rows:
// link_neighbours_[link_offsets_[i], link_offsets_[i + 1]).
void SleepControl::list_link_neighbours(std::span<const BallLinks> links) {
  const std::size_t n = asleep_.size();
  const auto each_link = [&](auto visit) {
    for (const BallLinks& set : links)
      for (std::size_t k = 0; k < set.count; ++k) {
        if (set.holds && !set.holds[k]) continue;
        const auto a = static_cast<std::size_t>(set.first[k]), b = static_cast<std::size_t>(set.second[k]);
        if (a < n && b < n && a != b) visit(a, b);
      }
  };
  fill_column(link_offsets_, n + 1, 0);
  each_link([&](std::size_t a, std::size_t b) { ++link_offsets_[a + 1], ++link_offsets_[b + 1]; });
  for (std::size_t i = 0; i < n; ++i) link_offsets_[i + 1] += link_offsets_[i];
  resize_column(link_neighbours_, static_cast<std::size_t>(link_offsets_[n]));
  copy_into_column(row_fill_, link_offsets_.begin(), link_offsets_.end() - 1);
  each_link([&](std::size_t a, std::size_t b) {
    link_neighbours_[static_cast<std::size_t>(row_fill_[a]++)] = static_cast<std::int32_t>(b);
    link_neighbours_[static_cast<std::size_t>(row_fill_[b]++)] = static_cast<std::int32_t>(a);
  });
}

// Marks in `reached` every passable ball linked, directly or through other passable balls, to a
// ball marked already (a breadth-first flood over list_link_neighbours' rows).
void SleepControl::spread(std::vector<std::uint8_t>& reached, const std::vector<std::uint8_t>& passable) {
  queue_.clear();
  for (std::size_t i = 0; i < reached.size(); ++i)
    if (reached[i] && link_offsets_[i + 1] > link_offsets_[i]) queue_.push_back(static_cast<std::int32_t>(i));
  for (std::size_t head = 0; head < queue_.size(); ++head) {
    const auto i = static_cast<std::size_t>(queue_[head]);
    for (auto k = static_cast<std::size_t>(link_offsets_[i]); k < static_cast<std::size_t>(link_offsets_[i + 1]); ++k) {
      const auto j = static_cast<std::size_t>(link_neighbours_[k]);
      if (reached[j] || !passable[j]) continue;
      reached[j] = 1;
      queue_.push_back(static_cast<std::int32_t>(j));
    }
  }
}

// A sleeper linked to an awake ball wakes, and so, through their links, do the sleepers linked to
// it: the wake spreads through the whole linked group. True when any woke.
bool SleepControl::wake_linked_sleepers(Particles& particles, std::span<const BallLinks> links) {
  bool mixed = false;  // a link between a sleeper and an awake ball (most steps: none, and one pass over the links)
  for (const BallLinks& set : links)
    for (std::size_t k = 0; k < set.count && !mixed; ++k)
      mixed = (!set.holds || set.holds[k]) && asleep_[static_cast<std::size_t>(set.first[k])] != asleep_[static_cast<std::size_t>(set.second[k])];
  if (!mixed) return false;
  list_link_neighbours(links);
  reached_.resize(asleep_.size());
  passable_.resize(asleep_.size());
  for (std::size_t i = 0; i < asleep_.size(); ++i) {
    reached_[i] = !asleep_[i];
    passable_[i] = asleep_[i];
  }
  spread(reached_, passable_);
  bool any = false;
  for (std::size_t i = 0; i < asleep_.size(); ++i)
    if (asleep_[i] && reached_[i]) wake(i, particles), any = true;
  return any;
}

bool SleepControl::fall_asleep_quiet_balls(Particles& particles, std::span<const BallLinks> links) {
  // With links, a quiet ball stays awake while a ball linked to it (directly or through other
  // quiet balls) is awake and not quiet: reached_ marks those it must wait for.
  const bool linked = !links.empty();
  if (linked) {
    list_link_neighbours(links);
    reached_.resize(asleep_.size());
    passable_.resize(asleep_.size());
    for (std::size_t i = 0; i < asleep_.size(); ++i) {
      passable_[i] = !asleep_[i] && quiet_time_[i] >= settings_.time;  // would fall asleep now
      reached_[i] = !asleep_[i] && !passable_[i];                        // stays awake
    }
    spread(reached_, passable_);
  }
  bool any = false;
  for (const std::int32_t index : awake_) {
    const auto i = static_cast<std::size_t>(index);
    if (asleep_[i] || quiet_time_[i] < settings_.time) continue;
    if (linked && reached_[i]) continue;
    dissipated_ += 0.5 * particles.mass[i] * particles.velocity[i].squaredNorm() +
                   0.5 / particles.inverse_inertia[i] * particles.spin[i].squaredNorm();
    particles.velocity[i].setZero();
    particles.spin[i].setZero();
    asleep_[i] = 1;
    ++sleep_count_;
    any = true;
  }
  return any;
}

bool SleepControl::update(Particles& particles, const NeighbourSearch& search, const std::vector<std::uint8_t>& touching,
                          std::span<const BallLinks> links, double dt, std::uint64_t step) {
  if (check_period_steps_ == 0) check_period_steps_ = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(0.2 * settings_.time / dt)));
  bool changed = changed_;
  changed_ = false;
  const double quiet_squared = settings_.speed * settings_.speed;
  const double wake_squared = settings_.wake_speed * settings_.wake_speed;
  const auto rim_squared = [&](std::size_t i) { return particles.radius[i] * particles.radius[i] * particles.spin[i].squaredNorm(); };
  const auto fast = [&](std::size_t i) { return particles.velocity[i].squaredNorm() > wake_squared || rim_squared(i) > wake_squared; };
  const auto& first = search.pair_first();
  const auto& second = search.pair_second();
  for (std::size_t b = 0; b < boundary_pairs_.size(); ++b) {
    const auto k = static_cast<std::size_t>(boundary_pairs_[b]);
    const auto i = static_cast<std::size_t>(first[k]), j = static_cast<std::size_t>(second[k]);
    const std::size_t sleeper = asleep_[i] ? i : j, other = asleep_[i] ? j : i;
    if (!asleep_[sleeper] || asleep_[other]) continue;  // woken already, or both asleep now
    const bool touches = k < touching.size() && touching[k];
    if (touches != static_cast<bool>(boundary_touching_[b]) || (touches && fast(other))) {
      wake(sleeper, particles);
      changed = true;
    }
  }
  if (!links.empty()) changed = wake_linked_sleepers(particles, links) || changed;
  for (const std::int32_t index : awake_) {
    const auto i = static_cast<std::size_t>(index);
    const bool quiet = particles.velocity[i].squaredNorm() < quiet_squared && rim_squared(i) < quiet_squared;
    quiet_time_[i] = quiet ? quiet_time_[i] + dt : 0.0;
  }
  if (step % check_period_steps_ == 0) changed = fall_asleep_quiet_balls(particles, links) || changed;
  if (changed) rebuild_awake_list();
  return changed;
}

void SleepControl::save_state(StateArchive& archive) const {
  archive.put("sleep/asleep", asleep_);
  archive.put("sleep/quiet_time", quiet_time_);
  archive.put("sleep/boundary_pairs", boundary_pairs_);
  archive.put("sleep/boundary_touching", boundary_touching_);
  archive.put_value("sleep/dissipated", dissipated_);
  archive.put_value("sleep/wake_count", wake_count_);
  archive.put_value("sleep/sleep_count", sleep_count_);
  archive.put_value("sleep/check_period_steps", check_period_steps_);
  archive.put_value("sleep/changed", static_cast<std::uint8_t>(changed_));
}

void SleepControl::restore_state(const StateArchive& archive) {
  asleep_ = archive.get<std::uint8_t>("sleep/asleep");
  quiet_time_ = archive.get<double>("sleep/quiet_time");
  if (quiet_time_.size() != asleep_.size()) throw std::runtime_error("checkpoint sleep columns have different lengths");
  boundary_pairs_ = archive.get<std::int32_t>("sleep/boundary_pairs");
  boundary_touching_ = archive.get<std::uint8_t>("sleep/boundary_touching");
  dissipated_ = archive.get_value<double>("sleep/dissipated");
  wake_count_ = archive.get_value<std::uint64_t>("sleep/wake_count");
  sleep_count_ = archive.get_value<std::uint64_t>("sleep/sleep_count");
  check_period_steps_ = archive.get_value<std::uint64_t>("sleep/check_period_steps");
  changed_ = archive.get_value<std::uint8_t>("sleep/changed") != 0;
  rebuild_awake_list();
}

}  // namespace talus::dem
