// The text files of the water entry: the GeoClaw dtopo type 3 file and the two
// CSV files (see source_files.hpp). Numbers in the CSV files have 17
// significant digits, so they read back as the same doubles.
//
// dtopo type 3, as GeoClaw's dtopotools writes and its Fortran reads it: nine
// header lines "value name" (mx, my, mt, xlower, ylower, t0, dx, dy, dt), then
// mt frames of my rows of mx values, each frame's rows from north to south.
// The values sit on nodes: node (i, j) is the centre of source cell (i, j),
// so xlower and ylower are the centre of the south-west cell. Frame k, at
// t0 + k dt, holds the thickness of all solid entered before then.
#include "coupling/source_files.hpp"

#include <fmt/format.h>

#include <fstream>

namespace talus::coupling {

std::filesystem::path partial_path(const std::filesystem::path& file) { return file.string() + ".partial"; }

void commit_partial(const std::filesystem::path& file) {
  std::error_code error;
  std::filesystem::rename(partial_path(file), file, error);
  if (error) throw OutputError(fmt::format("cannot rename {} to {}: {}", partial_path(file).string(), file.string(), error.message()));
}

namespace {

void write_text(const std::filesystem::path& file, const std::string& text) {
  {
    std::ofstream stream(partial_path(file), std::ios::binary | std::ios::trunc);
    stream << text;
    stream.close();
    if (!stream) throw OutputError("cannot write " + partial_path(file).string());
  }
  commit_partial(file);
}

}  // namespace

void write_source_dtopo(const std::filesystem::path& file, const EntrySource& source) {
  const dem::GridGeometry& grid = source.grid;
  const std::size_t frames = source.interval_count + 1;
  std::string text;
  text += fmt::format("{:7d}       mx\n{:7d}       my\n{:7d}       mt\n", grid.width, grid.height, frames);
  text += fmt::format("{:20.14e}   xlower\n{:20.14e}   ylower\n{:20.14e}   t0\n", grid.cell_centre_x(0),
                      grid.cell_centre_y(grid.height - 1), 0.0);
  text += fmt::format("{:20.14e}   dx\n{:20.14e}   dy\n{:20.14e}   dt\n", grid.dx, grid.dy, source.interval);
  std::vector<double> thickness(grid.cell_count(), 0.0);  // m, cumulative
  for (std::size_t frame = 0; frame < frames; ++frame) {
    if (frame > 0)
      for (std::size_t cell = 0; cell < thickness.size(); ++cell)
        thickness[cell] += source.volume[(frame - 1) * source.cells() + cell] / source.cell_area();
    for (int row = 0; row < grid.height; ++row) {  // row 0 is the northernmost
      for (int column = 0; column < grid.width; ++column)
        text += fmt::format("{:.9e}{}", thickness[grid.index(column, row)], column + 1 < grid.width ? "  " : "\n");
    }
  }
  write_text(file, text);
}

void write_events_csv(const std::filesystem::path& file, const std::vector<WaterEntryEvent>& events) {
  std::string text =
      "time_s,id,x_m,y_m,z_m,radius_m,mass_kg,volume_m3,vx_m_s,vy_m_s,vz_m_s,spin_x_rad_s,spin_y_rad_s,spin_z_rad_s\n";
  for (const WaterEntryEvent& e : events)
    text += fmt::format("{:.17g},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n",
                        e.time, e.id, e.position.x(), e.position.y(), e.position.z(), e.radius, e.mass, e.volume, e.velocity.x(),
                        e.velocity.y(), e.velocity.z(), e.spin.x(), e.spin.y(), e.spin.z());
  write_text(file, text);
}

// One line at t = 0, then one at the end of each interval: cumulative mass and
// volume entered by then, and the interval's mean entry rate.
void write_series_csv(const std::filesystem::path& file, const EntrySource& source) {
  std::string text = "time_s,cumulative_mass_kg,cumulative_volume_m3,entry_rate_kg_s\n";
  text += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g}\n", 0.0, 0.0, 0.0, 0.0);
  double mass = 0.0, volume = 0.0;
  for (std::size_t k = 0; k < source.interval_count; ++k) {
    mass += source.interval_mass[k];
    volume += source.interval_volume[k];
    text += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g}\n", static_cast<double>(k + 1) * source.interval, mass, volume,
                        source.interval_mass[k] / source.interval);
  }
  write_text(file, text);
}

}  // namespace talus::coupling
