// How many OpenMP threads a loop gets: small loops run on one thread, since
// a parallel region costs microseconds (far more on a loaded machine) and a
// step of a small scene is shorter than that. The choice depends only on the
// loop size, so results stay reproducible for a given thread setting.
#pragma once

#include <omp.h>

#include <cstddef>

namespace talus::dem {

inline constexpr std::size_t minimum_parallel_work = 2048;  // loop iterations

inline int thread_count_for(std::size_t work) { return work >= minimum_parallel_work ? omp_get_max_threads() : 1; }

}  // namespace talus::dem
