// How many OpenMP threads a loop gets: small loops run on one thread, since
// a parallel region costs microseconds (far more on a loaded machine) and a
// step of a small scene is shorter than that. The choice depends only on the
// loop size, so results stay reproducible for a given thread setting.
#pragma once

#include <omp.h>

#include <cstddef>

namespace talus::dem {

// Loop iterations (balls, pairs, wall candidates: each loop counts its own items). Measured on the
// 2-core development machine (bench/RESULTS.md, size sweep): a slope of 2,000 balls ran slower on two
// threads than on one at 2048 (34 against 26 ns per ball-step: a parallel region costs microseconds
// there), while the Åknes-scale scene, 2,600 balls but 5,000 to 10,000 pairs and up to 9,000 wall
// candidates, gains from two threads in its contact loops; so those count pairs and candidates.
inline constexpr std::size_t minimum_parallel_work = 4096;

inline int thread_count_for(std::size_t work) { return work >= minimum_parallel_work ? omp_get_max_threads() : 1; }


}  // namespace talus::dem
