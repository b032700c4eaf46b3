// Morton order of the balls; see the header.
#include "dem/spatial_order.hpp"

#include "dem/work_columns.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace talus::dem {

namespace {
// Spreads the low 21 bits of v so that two zero bits follow each (bit k goes to bit 3k).
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffffULL;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace

std::uint64_t morton_key(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return spread_bits(x) | spread_bits(y) << 1 | spread_bits(z) << 2;
}

std::vector<std::int32_t> spatial_order(const Particles& particles, double cell_size) {
  std::vector<std::int32_t> order;
  std::vector<std::pair<std::uint64_t, std::int32_t>> keys;
  spatial_order(particles, cell_size, order, keys);
  return order;
}

void spatial_order(const Particles& particles, double cell_size, std::vector<std::int32_t>& order,
                   std::vector<std::pair<std::uint64_t, std::int32_t>>& keys) {
  if (!(cell_size > 0.0)) throw std::invalid_argument("spatial order: the cell size must be > 0 m");
  const std::size_t n = particles.size();
  resize_column(order, n);
  resize_column(keys, n);
  if (n == 0) return;
  Vector3 low = particles.position.front();
  for (const Vector3& p : particles.position) low = low.cwiseMin(p);
  constexpr double largest_cell = (1 << 21) - 1;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t cell[3];
    for (int a = 0; a < 3; ++a) {
      const double c = std::floor((particles.position[i][a] - low[a]) / cell_size);
      cell[a] = static_cast<std::uint32_t>(c >= 0.0 ? std::min(c, largest_cell) : 0.0);  // NaN to 0: the step reports it
    }
    keys[i] = {morton_key(cell[0], cell[1], cell[2]), static_cast<std::int32_t>(i)};
  }
  std::sort(keys.begin(), keys.end());  // introsort: no allocation
  for (std::size_t k = 0; k < n; ++k) order[k] = keys[k].second;
}

}  // namespace talus::dem
