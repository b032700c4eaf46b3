// Spatial sorting of the balls: an order of the ball indices along a Morton
// (Z-order) curve through cells of about a ball diameter, so that balls close
// in space are close in memory. The contact loops then read their partners'
// columns from cache lines already loaded; a run-out mixes its balls (and a
// packing lists them in whatever order it filled the volume), so the engine
// re-sorts every few neighbour rebuilds (SimulationSettings::sort_interval).
#pragma once

#include "dem/particles.hpp"

#include <cstdint>
#include <utility>
#include <vector>

namespace talus::dem {

// The Morton key of cell coordinates (each below 2^21): their bits interleaved, x lowest.
std::uint64_t morton_key(std::uint32_t x, std::uint32_t y, std::uint32_t z);

// The ball indices in the order of the Morton keys of their cells (cells of
// `cell_size` m from the lowest corner of the balls' box; coordinates beyond
// 2^21 - 1 cells clamped), ties by index: a permutation for Particles::permute.
std::vector<std::int32_t> spatial_order(const Particles& particles, double cell_size);
// The same into `order`, with `keys` for the sort: both kept by the caller, so that a sort
// allocates nothing once they have grown.
void spatial_order(const Particles& particles, double cell_size, std::vector<std::int32_t>& order,
                   std::vector<std::pair<std::uint64_t, std::int32_t>>& keys);

}  // namespace talus::dem
