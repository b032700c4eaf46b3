// The gridded tsunami source of issue 5: the water-entry events binned on a
// regular grid (the terrain grid coarsened to a cell size in metres, over the
// water body's extent) and a fixed output interval. Per cell and interval:
// entered mass (kg) and solid volume (m³), momentum (kg m/s, 3 components);
// the mass flux and mean entry velocity follow from them. Per interval: the
// totals behind the series (cumulative mass and volume, entry rate). Every
// event lands in exactly one cell and interval, so the sums over the grid
// equal the sums over the events (to rounding).
#pragma once

#include "coupling/water_body.hpp"
#include "coupling/water_entry.hpp"

#include <cstddef>
#include <optional>
#include <vector>

namespace talus::coupling {

// Cells of `cell_size` m (0: the terrain cell size), aligned on the terrain
// grid's north-west corner, covering the bounding box of the wet cells.
// Throws std::invalid_argument when the body has no wet cell or the size is negative.
dem::GridGeometry source_grid(const WaterBody& body, double cell_size);

// The grid is held (and written) dense: intervals x cells values per field.
inline constexpr double maximum_source_values = 2e7;  // per field, about 1.5 GB at the peak of writing
// Intervals covering [0, end_time] (at least one).
std::size_t interval_count_for(double interval, double end_time);
// Throws std::invalid_argument naming effects.water.cell_size and
// output_interval when a run of `duration` s would exceed maximum_source_values.
void check_source_size(const dem::GridGeometry& grid, double interval, double duration);

struct EntrySource {
  dem::GridGeometry grid;
  double interval = 1.0;            // s
  std::size_t interval_count = 0;   // intervals [k interval, (k + 1) interval), k < interval_count
  // [interval][row][column], row 0 north, as dem::GridGeometry::index within one interval.
  std::vector<double> mass, volume, momentum_x, momentum_y, momentum_z;
  std::vector<double> interval_mass, interval_volume;  // per interval, kg and m³

  std::size_t cells() const { return grid.cell_count(); }
  std::size_t index(std::size_t interval_index, int column, int row) const {
    return interval_index * cells() + grid.index(column, row);
  }
  double cell_area() const { return grid.cell_area(); }  // m²
};

// Bins the events; intervals cover [0, end_time] (at least one). An event
// exactly on the grid's outer edge goes to the edge cell, one at end_time to
// the last interval.
EntrySource grid_entries(const std::vector<WaterEntryEvent>& events, const dem::GridGeometry& grid, double interval,
                         double end_time);

// The figures summary.json reports.
struct EntryTotals {
  double mass = 0.0;                     // kg
  double volume = 0.0;                   // m³
  std::optional<double> first_time;      // s, none without entries
  double peak_rate = 0.0;                // kg/s, largest interval mass / interval
  std::size_t event_count = 0;
};
EntryTotals entry_totals(const std::vector<WaterEntryEvent>& events, const EntrySource& source);

}  // namespace talus::coupling
