// water_entry.nc (see source_files.hpp), through netcdf-cxx4. Layout, CF-1.8:
//   dimensions  time (unlimited), y, x, nv (2, for the bounds)
//   x, y        cell centres, projection_x/y_coordinate in m; y from north to
//               south, as the rows are stored (GDAL, xarray and QGIS read it)
//   crs         grid mapping: crs_wkt (and GDAL's spatial_ref, GeoTransform),
//               with grid_mapping_name and CF parameters where ingest named them
//   time        interval mid-points, s since release, with time_bnds; units
//               "s" because "seconds since release" is not a UDUNITS
//               reference time and would stop xarray's time decoding
//   entry_*     (time, y, x) fields; cumulative_* and entry_rate (time)
//   group "events"  featureType = "point" (a CF-1.8 group attribute: the
//               root stays a gridded data set), one entry per event
#include "coupling/source_files.hpp"

#include <fmt/format.h>
#include <netcdf>

#include <cmath>
#include <limits>
#include <tuple>

namespace talus::coupling {
namespace {

using netCDF::NcDim;
using netCDF::NcFile;
using netCDF::NcGroup;
using netCDF::NcVar;

constexpr double fill_value = std::numeric_limits<double>::quiet_NaN();

void describe(const NcVar& variable, const std::string& long_name, const std::string& units) {
  variable.putAtt("long_name", long_name);
  if (!units.empty()) variable.putAtt("units", units);
}

void put_coordinates(NcFile& file, const EntrySource& source, const NcDim& x, const NcDim& y) {
  const dem::GridGeometry& grid = source.grid;
  std::vector<double> xs(static_cast<std::size_t>(grid.width)), ys(static_cast<std::size_t>(grid.height));
  for (int column = 0; column < grid.width; ++column) xs[static_cast<std::size_t>(column)] = grid.cell_centre_x(column);
  for (int row = 0; row < grid.height; ++row) ys[static_cast<std::size_t>(row)] = grid.cell_centre_y(row);
  NcVar xv = file.addVar("x", netCDF::ncDouble, x), yv = file.addVar("y", netCDF::ncDouble, y);
  for (auto& [variable, axis] : {std::pair{xv, std::string("x")}, std::pair{yv, std::string("y")}}) {
    describe(variable, axis + " coordinate of projection (cell centre)", "m");
    variable.putAtt("standard_name", "projection_" + axis + "_coordinate");
    variable.putAtt("axis", axis == "x" ? "X" : "Y");
  }
  xv.putVar(xs.data());
  yv.putVar(ys.data());
}

void put_crs(NcFile& file, const EntrySource& source, const SourceMetadata& metadata) {
  const dem::GridGeometry& grid = source.grid;
  NcVar crs = file.addVar("crs", netCDF::ncInt);
  crs.putAtt("long_name", "coordinate reference system of x and y: " + metadata.crs_name);
  if (!metadata.grid_mapping_name.empty()) crs.putAtt("grid_mapping_name", metadata.grid_mapping_name);
  for (const auto& [name, value] : metadata.grid_mapping_parameters) crs.putAtt(name, netCDF::ncDouble, value);
  crs.putAtt("crs_wkt", metadata.crs_wkt);
  crs.putAtt("spatial_ref", metadata.crs_wkt);  // GDAL's own name for it
  crs.putAtt("GeoTransform", fmt::format("{:.17g} {:.17g} 0 {:.17g} 0 {:.17g}", grid.origin_x, grid.dx, grid.origin_y, -grid.dy));
  const int zero = 0;
  crs.putVar(&zero);
}

void put_time(NcFile& file, const EntrySource& source, const NcDim& time, const NcDim& bounds) {
  const std::size_t n = source.interval_count;
  std::vector<double> middle(n), edges(2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    edges[2 * k] = static_cast<double>(k) * source.interval;
    edges[2 * k + 1] = static_cast<double>(k + 1) * source.interval;
    middle[k] = 0.5 * (edges[2 * k] + edges[2 * k + 1]);
  }
  NcVar tv = file.addVar("time", netCDF::ncDouble, time);
  describe(tv, "time since release (middle of the output interval)", "s");
  tv.putAtt("axis", "T");
  tv.putAtt("bounds", "time_bnds");
  tv.putAtt("comment", "seconds since release: the start of the run-out, when the cap over the release is deleted");
  NcVar bv = file.addVar("time_bnds", netCDF::ncDouble, {time, bounds});
  describe(bv, "start and end of the output interval", "s");
  tv.putVar({0}, {n}, middle.data());
  bv.putVar({0, 0}, {n, 2}, edges.data());
}

void put_field(NcFile& file, const std::vector<NcDim>& dimensions, const EntrySource& source, const std::string& name,
               const std::string& long_name, const std::string& units, const std::string& cell_methods,
               const std::vector<double>& values, bool with_fill) {
  NcVar variable = file.addVar(name, netCDF::ncDouble, dimensions);
  variable.setCompression(true, true, 4);
  if (with_fill) variable.setFill(true, fill_value);
  describe(variable, long_name, units);
  variable.putAtt("grid_mapping", "crs");
  variable.putAtt("cell_methods", cell_methods);
  variable.putVar({0, 0, 0}, {source.interval_count, static_cast<std::size_t>(source.grid.height), static_cast<std::size_t>(source.grid.width)},
                  values.data());
}

void put_fields(NcFile& file, const EntrySource& source, const std::vector<NcDim>& dimensions) {
  const std::size_t size = source.mass.size();
  const double area_time = source.cell_area() * source.interval;  // m² s
  std::vector<double> flux(size), velocity[3] = {std::vector<double>(size), std::vector<double>(size), std::vector<double>(size)};
  const std::vector<double>* momentum[3] = {&source.momentum_x, &source.momentum_y, &source.momentum_z};
  for (std::size_t i = 0; i < size; ++i) {
    flux[i] = source.mass[i] / area_time;
    for (int a = 0; a < 3; ++a) velocity[a][i] = source.mass[i] > 0.0 ? (*momentum[a])[i] / source.mass[i] : fill_value;
  }
  put_field(file, dimensions, source, "entry_mass", "solid mass entering the water in the cell during the interval", "kg",
            "time: sum area: sum", source.mass, false);
  put_field(file, dimensions, source, "entry_volume", "solid volume entering the water in the cell during the interval", "m3",
            "time: sum area: sum", source.volume, false);
  put_field(file, dimensions, source, "entry_mass_flux", "mass flux of solid into the water: entry_mass / (cell area x interval)",
            "kg m-2 s-1", "time: mean area: mean", flux, false);
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    put_field(file, dimensions, source, fmt::format("entry_momentum_{}", axes[a]),
              fmt::format("{} momentum of the solid entering the water in the cell during the interval", axes[a]), "kg m s-1",
              "time: sum area: sum", *momentum[a], false);
    put_field(file, dimensions, source, fmt::format("entry_velocity_{}", axes[a]),
              fmt::format("mass-weighted mean {} velocity of the entering solid (entry_momentum_{} / entry_mass)", axes[a], axes[a]),
              "m s-1", "time: mean area: mean", velocity[a], true);
  }
}

void put_series(NcFile& file, const EntrySource& source, const NcDim& time) {
  const std::size_t n = source.interval_count;
  std::vector<double> mass(n), volume(n), rate(n);
  double mass_sum = 0.0, volume_sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    mass[k] = mass_sum += source.interval_mass[k];
    volume[k] = volume_sum += source.interval_volume[k];
    rate[k] = source.interval_mass[k] / source.interval;
  }
  const std::tuple<const char*, const char*, const char*, std::vector<double>*> series[] = {
      {"cumulative_entry_mass", "solid mass entered by the end of the interval", "kg", &mass},
      {"cumulative_entry_volume", "solid volume entered by the end of the interval", "m3", &volume},
      {"entry_rate", "mean rate of solid mass entering the water during the interval", "kg s-1", &rate}};
  for (const auto& [name, long_name, units, values] : series) {
    NcVar variable = file.addVar(name, netCDF::ncDouble, time);
    describe(variable, long_name, units);
    variable.putVar({0}, {n}, values->data());
  }
}

void put_events(NcFile& file, const std::vector<WaterEntryEvent>& events) {
  NcGroup group = file.addGroup("events");
  group.putAtt("featureType", "point");
  group.putAtt("title", "water-entry events: one per ball, its state when it entered the water");
  const NcDim event = group.addDim("event");  // unlimited: a run without entries has none
  const std::size_t n = events.size();
  auto column = [&](const std::string& name, const std::string& long_name, const std::string& units, auto value) {
    std::vector<double> data(n);
    for (std::size_t i = 0; i < n; ++i) data[i] = value(events[i]);
    NcVar variable = group.addVar(name, netCDF::ncDouble, event);
    describe(variable, long_name, units);
    if (name != "time" && name != "x" && name != "y" && name != "z") {
      variable.putAtt("coordinates", "time y x z");
      variable.putAtt("grid_mapping", "/crs");
    }
    if (n > 0) variable.putVar({0}, {n}, data.data());
    return variable;
  };
  column("time", "time since release of the entry", "s", [](const auto& e) { return e.time; }).putAtt("axis", "T");
  column("x", "x of the ball centre at entry", "m", [](const auto& e) { return e.position.x(); })
      .putAtt("standard_name", "projection_x_coordinate");
  column("y", "y of the ball centre at entry", "m", [](const auto& e) { return e.position.y(); })
      .putAtt("standard_name", "projection_y_coordinate");
  column("z", "elevation of the ball centre at entry", "m", [](const auto& e) { return e.position.z(); }).putAtt("positive", "up");
  column("radius", "ball radius", "m", [](const auto& e) { return e.radius; });
  column("mass", "ball mass", "kg", [](const auto& e) { return e.mass; });
  column("volume", "solid volume the ball stands for (mass / material density)", "m3", [](const auto& e) { return e.volume; });
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    column(fmt::format("velocity_{}", axes[a]), fmt::format("{} velocity at entry", axes[a]), "m s-1",
           [a](const auto& e) { return e.velocity[a]; });
    column(fmt::format("spin_{}", axes[a]), fmt::format("angular velocity about {} at entry", axes[a]), "rad s-1",
           [a](const auto& e) { return e.spin[a]; });
  }
  std::vector<long long> ids(n);
  for (std::size_t i = 0; i < n; ++i) ids[i] = events[i].id;
  NcVar id = group.addVar("ball_id", netCDF::ncInt64, event);
  describe(id, "stable id of the ball", "");
  id.putAtt("coordinates", "time y x z");
  if (n > 0) id.putVar({0}, {n}, ids.data());
}

void put_global_attributes(NcFile& file, const EntrySource& source, const SourceMetadata& metadata) {
  file.putAtt("Conventions", "CF-1.8");
  file.putAtt("title", "Tsunami source: rock entering the water, from a Talus DEM run-out");
  file.putAtt("source", "Talus " + metadata.talus_version + " (3D DEM run-out, Ball Wall model of Poisel & Preh)");
  file.putAtt("scenario", metadata.scenario);
  file.putAtt("config_hash", metadata.config_hash);
  file.putAtt("talus_version", metadata.talus_version);
  if (!metadata.engine_fingerprint.empty()) file.putAtt("talus_engine_fingerprint", metadata.engine_fingerprint);
  file.putAtt("water_level", netCDF::ncDouble, metadata.water_level);
  file.putAtt("water_level_units", "m");
  file.putAtt("entry_rule", metadata.entry_rule);
  file.putAtt("after_entry", metadata.after_entry);
  file.putAtt("bonded", metadata.bonded ? "true" : "false");
  std::string inputs;
  for (const auto& name : metadata.input_files) inputs += (inputs.empty() ? "" : "; ") + name;
  file.putAtt("input_files", inputs);
  file.putAtt("crs_name", metadata.crs_name);
  file.putAtt("output_interval_s", netCDF::ncDouble, source.interval);
  file.putAtt("cell_size_x_m", netCDF::ncDouble, source.grid.dx);
  file.putAtt("cell_size_y_m", netCDF::ncDouble, source.grid.dy);
}

}  // namespace

void write_source_netcdf(const std::filesystem::path& file_path, const EntrySource& source,
                         const std::vector<WaterEntryEvent>& events, const SourceMetadata& metadata) {
  try {
    std::filesystem::remove(partial_path(file_path));
    NcFile file(partial_path(file_path).string(), NcFile::replace, NcFile::nc4);
    put_global_attributes(file, source, metadata);
    const NcDim time = file.addDim("time");  // unlimited
    const NcDim y = file.addDim("y", static_cast<std::size_t>(source.grid.height));
    const NcDim x = file.addDim("x", static_cast<std::size_t>(source.grid.width));
    const NcDim bounds = file.addDim("nv", 2);
    put_time(file, source, time, bounds);
    put_coordinates(file, source, x, y);
    put_crs(file, source, metadata);
    put_fields(file, source, {time, y, x});
    put_series(file, source, time);
    put_events(file, events);
    file.close();
  } catch (const netCDF::exceptions::NcException& error) {
    throw OutputError(fmt::format("cannot write {}: {}", partial_path(file_path).string(), error.what()));
  }
  commit_partial(file_path);
}

}  // namespace talus::coupling
