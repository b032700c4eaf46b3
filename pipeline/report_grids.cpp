// Hillshade (Horn's method) and deposit thickness for the report's maps; see
// report_grids.hpp for the formulas.
#include "pipeline/report_grids.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

namespace talus::pipeline::report {
namespace {

std::optional<double> value_at(const dem::HeightGrid& grid, int column, int row) {
  if (!grid.contains_cell(column, row) || std::isnan(grid.elevation(column, row))) return std::nullopt;
  return grid.elevation(column, row);
}

// dz/d(step) across the cell (column, row) along (step_column, step_row), per
// metre of `spacing`: central where both neighbours have values, else one-sided
// from the cell itself, else none.
std::optional<double> difference(const dem::HeightGrid& grid, int column, int row, int step_column, int step_row, double spacing) {
  const auto before = value_at(grid, column - step_column, row - step_row), after = value_at(grid, column + step_column, row + step_row);
  const auto middle = value_at(grid, column, row);
  if (before && after) return (*after - *before) / (2.0 * spacing);
  if (middle && after) return (*after - *middle) / spacing;
  if (middle && before) return (*middle - *before) / spacing;
  return std::nullopt;
}

// Horn's weighted mean (weights 1, 2, 1) of the differences along (step_column,
// step_row) on the three lines through the cell and its two neighbours across.
double horn_gradient(const dem::HeightGrid& grid, int column, int row, int step_column, int step_row, double spacing) {
  double sum = 0.0, weights = 0.0;
  for (const int offset : {-1, 0, 1}) {
    const int line_column = column + offset * step_row, line_row = row + offset * step_column;  // across the step
    const double weight = offset == 0 ? 2.0 : 1.0;
    if (const auto value = difference(grid, line_column, line_row, step_column, step_row, spacing)) {
      sum += weight * *value;
      weights += weight;
    }
  }
  return weights > 0.0 ? sum / weights : 0.0;
}

}  // namespace

std::vector<double> hillshade(const dem::HeightGrid& grid, const LightDirection& light) {
  constexpr double degree = std::numbers::pi / 180.0;
  const double azimuth = light.azimuth_deg * degree, altitude = light.altitude_deg * degree;
  const double light_x = std::sin(azimuth) * std::cos(altitude), light_y = std::cos(azimuth) * std::cos(altitude);
  const double light_z = std::sin(altitude);
  std::vector<double> shade(grid.cell_count(), std::numeric_limits<double>::quiet_NaN());
  for (int row = 0; row < grid.height; ++row) {
    for (int column = 0; column < grid.width; ++column) {
      if (!grid.is_valid(column, row)) continue;
      const double slope_x = horn_gradient(grid, column, row, 1, 0, grid.dx);
      const double slope_y = -horn_gradient(grid, column, row, 0, 1, grid.dy);  // rows run south, y north
      const double cosine = (-slope_x * light_x - slope_y * light_y + light_z) / std::sqrt(1.0 + slope_x * slope_x + slope_y * slope_y);
      shade[grid.index(column, row)] = std::max(0.0, cosine);
    }
  }
  return shade;
}

DepositGrid deposit_thickness(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& radius,
                              double cell_size) {
  DepositGrid grid;
  if (x.empty() || !(cell_size > 0.0)) return grid;
  const auto [min_x, max_x] = std::minmax_element(x.begin(), x.end());
  const auto [min_y, max_y] = std::minmax_element(y.begin(), y.end());
  const double first_column = std::floor(*min_x / cell_size), last_column = std::floor(*max_x / cell_size);
  const double first_row_from_north = std::floor(*max_y / cell_size), last_row = std::floor(*min_y / cell_size);
  grid.dx = grid.dy = cell_size;
  grid.origin_x = first_column * cell_size;
  grid.origin_y = (first_row_from_north + 1.0) * cell_size;
  grid.width = static_cast<int>(last_column - first_column) + 1;
  grid.height = static_cast<int>(first_row_from_north - last_row) + 1;
  grid.thickness.assign(grid.cell_count(), 0.0);
  for (std::size_t ball = 0; ball < x.size(); ++ball) {
    const int column = std::clamp(static_cast<int>(std::floor((x[ball] - grid.origin_x) / cell_size)), 0, grid.width - 1);
    const int row = std::clamp(static_cast<int>(std::floor((grid.origin_y - y[ball]) / cell_size)), 0, grid.height - 1);
    const double volume = 4.0 / 3.0 * std::numbers::pi * radius[ball] * radius[ball] * radius[ball];  // m³
    grid.thickness[grid.index(column, row)] += volume / grid.cell_area();
  }
  return grid;
}

double deposit_cell_size(const std::vector<double>& radius) {
  return radius.empty() ? 0.0 : 2.0 * *std::max_element(radius.begin(), radius.end());
}

}  // namespace talus::pipeline::report
