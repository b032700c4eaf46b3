// Neighbour search with a Verlet skin: a cell grid finds every ball pair and
// every wall triangle within (sum of radii + skin); the lists stay valid until
// some ball has moved more than half the skin, so they are rebuilt rarely.
// Polydisperse assemblies (r_max/r_min up to 10) stay linear in cost: each
// pair is found from its larger ball, which searches only as far as its own
// diameter plus the skin.
// Walls do not move, so a ball's wall candidates (all triangles within its
// radius plus the skin of where it was when they were listed) stay valid
// until that ball itself has moved a whole skin. At a rebuild only the balls
// that moved more than half the skin since their own listing are listed
// again: with at most another half skin before the next rebuild, the others'
// lists still hold. Deposited balls are then never re-listed while a few fast
// ones force rebuilds (the terrain query was most of a rebuild's cost).
#pragma once

#include "dem/particles.hpp"
#include "dem/state_archive.hpp"
#include "dem/walls.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace talus::dem {

class NeighbourSearch {
 public:
  explicit NeighbourSearch(double skin = 0.1);

  double skin() const { return skin_; }
  void set_skin(double skin) { skin_ = skin; }

  // Recomputes pairs and wall candidates for the current positions. With
  // `asleep` (per ball, dem/sleeping.hpp) the pairs of two sleepers are put
  // after all others: active_pair_count() says where they start.
  void rebuild(const Particles& particles, const std::vector<Wall>& walls, const std::uint8_t* asleep = nullptr);
  // After balls fell asleep or woke, between rebuilds: the same pairs, partitioned anew (pairs of
  // two sleepers last), without a search (the lists stay valid: no ball moved further).
  void repartition(const std::uint8_t* asleep);
  std::uint64_t repartition_count() const { return repartition_count_; }
  // Before particles.permute(kept) (balls removed): the per-ball wall lists follow their balls.
  void on_permute(const std::vector<std::int32_t>& kept_old_indices);
  // True when some ball moved more than half the skin since the last rebuild.
  bool needs_rebuild(const Particles& particles) const;
  // Positions at the last rebuild (what needs_rebuild compares with), for
  // callers that fold the test into their own pass over the balls.
  const std::vector<Vector3>& reference_positions() const { return reference_positions_; }

  std::size_t pair_count() const { return pair_first_.size(); }
  // Pairs [0, active_pair_count()) have at least one ball awake (all pairs when nothing sleeps).
  std::size_t active_pair_count() const { return active_pair_count_; }
  const std::vector<std::int32_t>& pair_first() const { return pair_first_; }
  const std::vector<std::int32_t>& pair_second() const { return pair_second_; }
  std::span<const WallCandidate> wall_candidates(std::size_t ball) const {
    return {wall_candidates_.data() + wall_offsets_[ball], wall_candidates_.data() + wall_offsets_[ball + 1]};
  }
  std::size_t wall_candidate_count() const { return wall_candidates_.size(); }  // all balls' together
  // Entry i: the wall candidates of the balls before ball i (n + 1 entries once listed).
  const std::vector<std::int32_t>& wall_candidate_offsets() const { return wall_offsets_; }
  std::uint64_t rebuild_count() const { return rebuild_count_; }
  // Ball pairs examined by the last rebuild (the distance tests of the cell search): its work.
  std::uint64_t candidate_checks() const { return candidate_checks_; }
  // Balls whose wall candidates the last rebuild listed anew (the others kept theirs).
  std::size_t wall_listings() const { return wall_listings_; }

  // Checkpoints: the lists themselves (not rebuilt on restore, so that the
  // pair order, and with it the summation order, is the one of the run).
  void save_state(StateArchive& archive) const;
  void restore_state(const StateArchive& archive);

 private:
  void rebuild_pairs(const Particles& particles);
  void partition_pairs(const std::uint8_t* asleep);
  void rebuild_wall_candidates(const Particles& particles, const std::vector<Wall>& walls);

  double skin_;
  std::vector<Vector3> reference_positions_;
  std::vector<std::int32_t> pair_first_, pair_second_;
  std::vector<std::int32_t> partition_first_, partition_second_;  // scratch of partition_pairs
  std::size_t active_pair_count_ = 0;
  std::vector<std::int32_t> wall_offsets_;
  std::vector<WallCandidate> wall_candidates_;
  std::vector<Vector3> wall_reference_;      // m, each ball's position when its wall candidates were listed
  std::vector<std::uint8_t> wall_active_;    // the walls' active flags then (a change lists every ball again)
  double wall_skin_ = 0.0;                   // m, the skin they were listed with (a change lists every ball again)
  std::size_t wall_listings_ = 0;
  struct WallListingScratch {  // one thread's part of rebuild_wall_candidates
    std::vector<WallCandidate> candidates;
    std::vector<std::int32_t> triangles;
  };
  std::vector<WallListingScratch> thread_wall_listings_;  // kept between rebuilds: no allocation once grown
  std::vector<std::int32_t> spare_wall_offsets_;          // the new offsets, swapped with wall_offsets_
  std::vector<WallCandidate> spare_wall_candidates_;      // on_permute's, swapped with wall_candidates_
  std::vector<Vector3> spare_wall_reference_;             // on_permute's, swapped with wall_reference_
  std::vector<std::int32_t> cell_start_, cell_balls_, cell_cursor_;  // rebuild_pairs' cells (kept: no allocation once grown)
  std::vector<std::size_t> ball_cell_;                                // each ball's cell, in rebuild_pairs
  std::vector<std::array<double, 4>> cell_sorted_;              // x, y, z, radius of the balls in cell order
  std::vector<std::vector<std::int32_t>> thread_firsts_, thread_seconds_;  // per-thread pair lists, kept between rebuilds
  std::uint64_t rebuild_count_ = 0;
  std::uint64_t repartition_count_ = 0;  // not checkpointed: a figure of the work done, like candidate_checks_
  std::uint64_t candidate_checks_ = 0;
};

}  // namespace talus::dem
