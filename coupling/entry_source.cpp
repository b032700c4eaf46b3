// Binning of water-entry events onto the source grid (see entry_source.hpp).
#include "coupling/entry_source.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace talus::coupling {

dem::GridGeometry source_grid(const WaterBody& body, double cell_size) {
  const dem::GridGeometry& terrain = body.grid;
  if (!(cell_size >= 0.0)) throw std::invalid_argument("source cell size must be >= 0 m");
  int west = terrain.width, east = -1, north = terrain.height, south = -1;  // wet cells' extent, terrain columns and rows
  for (int row = 0; row < terrain.height; ++row)
    for (int column = 0; column < terrain.width; ++column)
      if (body.wet[terrain.index(column, row)]) {
        west = std::min(west, column);
        east = std::max(east, column);
        north = std::min(north, row);
        south = std::max(south, row);
      }
  if (east < 0) throw std::invalid_argument("the water body has no wet cell: the water level is below the whole bed");
  dem::GridGeometry grid;
  grid.dx = cell_size > 0.0 ? cell_size : terrain.dx;
  grid.dy = cell_size > 0.0 ? cell_size : terrain.dy;
  // Source cells counted from the terrain's north-west corner, snapped outward to whole source cells.
  const double x_low = west * terrain.dx, x_high = (east + 1) * terrain.dx;       // m east of the corner
  const double y_low = north * terrain.dy, y_high = (south + 1) * terrain.dy;     // m south of the corner
  const double first_column = std::floor(x_low / grid.dx + 1e-9), first_row = std::floor(y_low / grid.dy + 1e-9);
  grid.origin_x = terrain.origin_x + first_column * grid.dx;
  grid.origin_y = terrain.origin_y - first_row * grid.dy;
  grid.width = static_cast<int>(std::ceil(x_high / grid.dx - 1e-9) - first_column);
  grid.height = static_cast<int>(std::ceil(y_high / grid.dy - 1e-9) - first_row);
  return grid;
}

std::size_t interval_count_for(double interval, double end_time) {
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(end_time / interval - 1e-9)));
}

void check_source_size(const dem::GridGeometry& grid, double interval, double duration) {
  const double values = static_cast<double>(grid.cell_count()) * static_cast<double>(interval_count_for(interval, duration) + 1);
  if (values > maximum_source_values)
    throw std::invalid_argument(fmt::format("the source grid of {} x {} cells over {} intervals of {} s has {:.3g} values per "
                                            "field, over the limit of {:.3g}: raise effects.water.cell_size (now {} m) or "
                                            "output_interval",
                                            grid.width, grid.height, interval_count_for(interval, duration), interval, values,
                                            maximum_source_values, grid.dx));
}

EntrySource grid_entries(const std::vector<WaterEntryEvent>& events, const dem::GridGeometry& grid, double interval,
                         double end_time) {
  if (!(interval > 0.0)) throw std::invalid_argument("source output interval must be > 0 s");
  EntrySource source;
  source.grid = grid;
  source.interval = interval;
  source.interval_count = interval_count_for(interval, end_time);
  const std::size_t size = source.interval_count * grid.cell_count();
  for (auto* field : {&source.mass, &source.volume, &source.momentum_x, &source.momentum_y, &source.momentum_z})
    field->assign(size, 0.0);
  source.interval_mass.assign(source.interval_count, 0.0);
  source.interval_volume.assign(source.interval_count, 0.0);
  for (const WaterEntryEvent& event : events) {
    const auto k = std::min(static_cast<std::size_t>(std::max(0.0, std::floor(event.time / interval))), source.interval_count - 1);
    const int column = std::clamp(static_cast<int>(std::floor((event.position.x() - grid.origin_x) / grid.dx)), 0, grid.width - 1);
    const int row = std::clamp(static_cast<int>(std::floor((grid.origin_y - event.position.y()) / grid.dy)), 0, grid.height - 1);
    const std::size_t at = source.index(k, column, row);
    source.mass[at] += event.mass;
    source.volume[at] += event.volume;
    source.momentum_x[at] += event.mass * event.velocity.x();
    source.momentum_y[at] += event.mass * event.velocity.y();
    source.momentum_z[at] += event.mass * event.velocity.z();
    source.interval_mass[k] += event.mass;
    source.interval_volume[k] += event.volume;
  }
  return source;
}

EntryTotals entry_totals(const std::vector<WaterEntryEvent>& events, const EntrySource& source) {
  EntryTotals totals;
  totals.event_count = events.size();
  for (const WaterEntryEvent& event : events) {
    totals.mass += event.mass;
    totals.volume += event.volume;
    if (!totals.first_time || event.time < *totals.first_time) totals.first_time = event.time;
  }
  for (const double mass : source.interval_mass) totals.peak_rate = std::max(totals.peak_rate, mass / source.interval);
  return totals;
}

}  // namespace talus::coupling
