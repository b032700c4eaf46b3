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
// 2-core development machine (bench/RESULTS.md, issue 8, session 17): at 1024 the Åknes-scale
// scene's moving phase (2,600 balls, 120 s simulated) ran in 25.9 s against 31.0 s at 4096 (its
// ball loops, the half-steps and the effects, then on two threads), and a 2,000-ball slope at
// 3.35e7 particle-steps/s against 3.04e7; 512 was no faster than 1024 (25.9 s, 3.39e7), 2048 in
// between (26.5 s, 3.21e7). (Session 4 had measured 2048 as too low for a 2,000-ball slope, on the
// engine of then.) The threshold moves rounding only: a contact loop on two threads sums each
// ball's forces in another order than on one.
inline constexpr std::size_t minimum_parallel_work = 1024;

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

// The share of thread `thread` of `threads` in a loop over some balls that keeps to the ball
// blocks: the entries of listed[0 .. count - 1] in its ball block (listed_ball_block) when the
// balls are listed, else the balls of its block of 0 .. count - 1 (ball_block; count = balls).
inline std::pair<std::size_t, std::size_t> block_of_visited_balls(const std::int32_t* listed, std::size_t count, std::size_t balls,
                                                                  std::size_t thread, std::size_t threads) {
  return listed ? listed_ball_block(listed, count, balls, thread, threads) : ball_block(count, thread, threads);
}


}  // namespace talus::dem
