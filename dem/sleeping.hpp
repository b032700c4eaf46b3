// Sleeping balls: "simulate only what moves". Long run-outs spend most of
// their simulated time with most of the mass deposited; a ball that has been
// quiet for a while (translational speed and rim speed |omega| r both below
// a threshold for a given time) falls asleep: its velocity and spin are set
// to zero (their small kinetic energy is booked as dissipated, "sleep"), it
// is not integrated, and the contacts between two sleepers are not evaluated
// (the neighbour lists put those pairs after all others and the contact loop
// stops before them). Its walls contacts are not evaluated either. Frozen
// contacts keep their springs and histories, so a sleeper that wakes
// carries on from them.
//
// A sleeper wakes when something touches it: a contact with an awake ball
// begins or ends, an awake ball touching it moves faster than the wake
// speed, a ball touching it is removed (it entered the water or left the
// domain), or a wall is removed. Balls held together (intact bonds, an
// effect's ball_links) sleep and wake as one, as constraint islands do in
// rigid-body engines: a quiet ball falls asleep only with every ball linked
// to it, directly or through others, and a wake spreads along the links.
// (A sleeper bonded to an awake ball was an anchor: the awake one pulled on
// a ball that did not follow, and could stretch the bond until it broke.)
// Wake-ups take effect at once; falling
// asleep is checked every fifth of the sleep time (a ball sleeps after
// being quiet for between 1 and 1.2 times the sleep time), because each
// change of the sleepers re-partitions the pair lists.
//
// The controller exists only when the scene asks for sleeping (an engine
// option, not an effect: it changes which work the step does); without it
// the step has no sleeping logic at all. Its accuracy cost against the same
// run without sleeping is part of the accuracy study (bench/RESULTS.md).
#pragma once

#include "dem/neighbour_search.hpp"
#include "dem/particles.hpp"
#include "dem/state_archive.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace talus::dem {

struct SleepSettings {
  double speed = 0.05;      // m/s: quiet while |v| and |omega| r stay below this
  double time = 1.0;        // s quiet before falling asleep
  double wake_speed = 0.1;  // m/s: an awake ball touching a sleeper faster than this wakes it
};

class SleepControl {
 public:
  SleepControl(const SleepSettings& settings, std::size_t ball_count);

  const SleepSettings& settings() const { return settings_; }
  // Per ball: 1 while asleep.
  const std::uint8_t* asleep() const { return asleep_.data(); }
  const std::vector<std::uint8_t>& asleep_column() const { return asleep_; }
  // Indices of the awake balls, ascending: the balls the half-steps integrate.
  std::span<const std::int32_t> awake() const { return awake_; }
  std::size_t asleep_count() const { return asleep_.size() - awake_.size(); }
  double dissipated_energy() const { return dissipated_; }  // J, kinetic energy zeroed by falling asleep
  std::uint64_t wake_count() const { return wake_count_; }
  std::uint64_t sleep_count() const { return sleep_count_; }

  // After the lists were rebuilt (and partitioned with asleep()): the pairs
  // of one sleeper and one awake ball, and whether each touches now.
  void on_rebuild(const NeighbourSearch& search, const std::vector<std::uint8_t>& touching);
  // Before the balls not in `kept` are removed: sleepers touching a removed ball wake.
  void before_removal(const std::vector<std::int32_t>& kept, const NeighbourSearch& search,
                      const std::vector<std::uint8_t>& touching, Particles& particles);
  void on_permute(const std::vector<std::int32_t>& kept_old_indices);
  void wake_all(Particles& particles);
  // After the step's velocities are final: wakes, quiet timers, and (every
  // check period) falling asleep. True when the set of sleepers changed:
  // the neighbour lists must then be rebuilt (re-partitioned) before the
  // next force computation.
  // Links: the balls held together (bonds), which sleep and wake as one.
  bool update(Particles& particles, const NeighbourSearch& search, const std::vector<std::uint8_t>& touching,
              std::span<const BallLinks> links, double dt, std::uint64_t step);

  void save_state(StateArchive& archive) const;
  void restore_state(const StateArchive& archive);

 private:
  void wake(std::size_t ball, Particles& particles);
  bool fall_asleep_quiet_balls(Particles& particles, std::span<const BallLinks> links);
  bool wake_linked_sleepers(Particles& particles, std::span<const BallLinks> links);
  void list_link_neighbours(std::span<const BallLinks> links);
  void spread(std::vector<std::uint8_t>& reached, const std::vector<std::uint8_t>& passable);
  void rebuild_awake_list();

  SleepSettings settings_;
  std::uint64_t check_period_steps_ = 0;  // set from the time step at the first update
  std::vector<std::uint8_t> asleep_;
  std::vector<double> quiet_time_;        // s, per ball
  std::vector<std::uint8_t> spare_asleep_;  // on_permute's, swapped with asleep_ (and before_removal's flags)
  std::vector<double> spare_quiet_time_;    // on_permute's, swapped with quiet_time_
  std::vector<std::int32_t> awake_;
  std::vector<std::int32_t> boundary_pairs_;     // pair-list indices with exactly one sleeper
  std::vector<std::uint8_t> boundary_touching_;  // their touching flags at the last rebuild
  double dissipated_ = 0.0;
  std::uint64_t wake_count_ = 0, sleep_count_ = 0;
  bool changed_ = false;  // wakes since the last update (removals, walls)
  // Scratch of the link rules, kept: each ball's linked balls (compressed rows), a flood's queue and marks.
  std::vector<std::int32_t> link_offsets_, link_neighbours_;
  std::vector<std::int32_t> row_fill_;  // while the rows are listed: each row's next free place
  std::vector<std::int32_t> queue_;     // the flood's queue
  std::vector<std::uint8_t> reached_, passable_;
};

}  // namespace talus::dem
