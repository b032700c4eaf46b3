// How many OpenMP threads a loop gets: small loops run on one thread, since
// a parallel region costs microseconds (far more on a loaded machine) and a
// step of a small scene is shorter than that. The choice depends only on the
// loop size, so results stay reproducible for a given thread setting.
#pragma once

#include <omp.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>

namespace talus::dem {

// Loop iterations (balls, pairs, wall candidates: each loop counts its own items). Measured on the
// 2-core development machine (bench/RESULTS.md, size sweep): a slope of 2,000 balls ran slower on two
// threads than on one at 2048 (34 against 26 ns per ball-step: a parallel region costs microseconds
// there), while the Åknes-scale scene, 2,600 balls but 5,000 to 10,000 pairs and up to 9,000 wall
// candidates, gains from two threads in its contact loops; so those count pairs and candidates.
inline constexpr std::size_t minimum_parallel_work = 4096;

inline int thread_count_for(std::size_t work) { return work >= minimum_parallel_work ? omp_get_max_threads() : 1; }

// Block `thread` of `threads` equal contiguous blocks of the balls 0 .. balls - 1 (as OpenMP's
// schedule(static) deals them, to within one ball): the partition that the loops over balls of a
// step share (the half-steps, the effects), so that a ball's columns stay in the cache of the core
// that works on them. On the development machine a column moved between the two cores costs more
// than the arithmetic on it (bench/RESULTS.md, issue 8, session 7).
inline std::pair<std::size_t, std::size_t> ball_block(std::size_t balls, std::size_t thread, std::size_t threads) {
  return {balls * thread / threads, balls * (thread + 1) / threads};
}

// The entries [begin, end) of an ascending list of ball indices that lie in
// ball_block(balls, thread, threads): a loop over a few listed balls (those on a wall) split so
// that each thread visits only the balls of its own block.
inline std::pair<std::size_t, std::size_t> listed_ball_block(const std::int32_t* listed, std::size_t count, std::size_t balls,
                                                             std::size_t thread, std::size_t threads) {
  const auto [low, high] = ball_block(balls, thread, threads);
  const auto position = [listed, count](std::size_t ball) {
    return static_cast<std::size_t>(std::lower_bound(listed, listed + count, static_cast<std::int64_t>(ball)) - listed);
  };
  return {position(low), thread + 1 == threads ? count : position(high)};
}


}  // namespace talus::dem
