// See report_fixtures.hpp. Numbers are chosen so that every figure has data
// and the water entries lie in the wet, eastern part of the DTM.
#include "report_fixtures.hpp"

#include "ingest/synthetic_inputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>

namespace talus::pipeline::testing {
namespace {

constexpr double west = 500000.0, north = 6000150.0, cell = 5.0;  // m

void write_text(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << text;
}

std::string summary(bool bonded) {
  const double entered = bonded ? 4000.0 : 6000.0;
  std::string text = fmt::format(
      R"({{"scene": "fake", "ball_count": 20, "steps": 10000, "time_step_s": 0.001, "simulated_time_s": 10.0,
"wall_time_s": 1.5, "entered_mass_kg": {}, "entered_volume_m3": {}, "first_entry_time_s": {},
"peak_entry_rate_kg_s": 2000.0, "max_ball_speed_m_s": 12.5)",
      entered, entered / 2650.0, bonded ? 3.0 : 2.0);
  if (bonded) text += R"(, "intact_bonds_start": 60, "intact_bonds_end": 41)";
  return text + "}\n";
}

// Entries every 0.5 s from 2 s (unbonded: 750, 850, ..., 1250 kg, 6000 kg in all) or every 1 s from 3 s
// (bonded: 850, ..., 1150 kg, 4000 kg in all).
std::string entry_events(bool bonded) {
  std::string text = "time_s,id,x_m,y_m,z_m,radius_m,mass_kg,volume_m3,vx_m_s,vy_m_s,vz_m_s,spin_x_rad_s,spin_y_rad_s,spin_z_rad_s\n";
  const int count = bonded ? 4 : 6;
  for (int entry = 0; entry < count; ++entry) {
    const double time = bonded ? 3.0 + entry : 2.0 + 0.5 * entry;
    text += fmt::format("{},{},{},{},10,1.5,{},{},3,0,-1,0,0,0\n", time, entry, west + 170.0 + 4.0 * entry, north - 60.0 - 5.0 * entry,
                        (bonded ? 850.0 : 750.0) + 100.0 * entry, 1000.0 / 2650.0);
  }
  return text;
}

std::string entry_series(bool bonded) {
  std::string text = "time_s,cumulative_mass_kg,cumulative_volume_m3,entry_rate_kg_s\n";
  const double start = bonded ? 3.0 : 2.0, rate = bonded ? 1000.0 : 2000.0, total = bonded ? 4000.0 : 6000.0;
  for (int step = 0; step <= 20; ++step) {
    const double time = 0.5 * step;
    const double mass = std::clamp((time - start) * rate, 0.0, total);
    const bool entering = time >= start && mass < total;
    text += fmt::format("{},{},{},{}\n", time, mass, mass / 2650.0, entering ? rate : 0.0);
  }
  return text;
}

std::string final_balls(bool bonded) {
  std::string text = "id,x_m,y_m,z_m,radius_m,mass_kg,state\n";
  const int wet = bonded ? 4 : 6;
  for (int ball = 0; ball < 20; ++ball) {
    const char* state = ball < wet ? "water" : ball < 18 ? "rest" : "removed";
    const double x = ball < wet ? west + 175.0 : west + 120.0 + 3.0 * (ball % 5);
    text += fmt::format("{},{},{},5,1.5,1000,{}\n", ball, x, north - 40.0 - 4.0 * (ball / 5), state);
  }
  return text;
}

std::string trajectories() {
  std::string text = "time_s,id,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,spin_x_rad_s,spin_y_rad_s,spin_z_rad_s,radius_m,contacts\n";
  for (const double time : {0.0, 2.0, 4.0})
    for (int ball = 0; ball < 20; ++ball)
      text += fmt::format("{},{},{},{},30,1,0,0,0,0,0,1.5,1\n", time, ball, west + 40.0 + 30.0 * time + 3.0 * (ball % 5),
                          north - 50.0 - 4.0 * (ball / 5));
  return text;
}

std::string energy() {
  std::string text = "time_s,kinetic_translation_J,kinetic_rotation_J,potential_J,elastic_J,dissipated_friction_J,removed_J,total_J\n";
  for (int step = 0; step <= 10; ++step) {
    const double time = step, released = 1.0e7 * (1.0 - std::exp(-0.5 * time));
    const double kinetic = released * std::exp(-0.3 * time), dissipated = released - kinetic;
    text += fmt::format("{},{},{},{},0,{},0,{}\n", time, 0.9 * kinetic, 0.1 * kinetic, 5.0e7 - released, dissipated, 5.0e7);
  }
  return text;
}

}  // namespace

double fake_dtm_elevation(int column, int row) {
  return 59.25 - 1.5 * column + 0.002 * (72.5 - 5.0 * row) * (72.5 - 5.0 * row);
}

std::filesystem::path write_fake_dtm(const std::filesystem::path& file) {
  std::filesystem::create_directories(file.parent_path());
  talus::test::RasterLayout layout{west, north, cell, fake_dtm_width, fake_dtm_height, "EPSG:32633"};
  talus::test::write_geotiff(file.string(), layout, [](double x, double y) {
    return fake_dtm_elevation(static_cast<int>(std::floor((x - west) / cell)), static_cast<int>(std::floor((north - y) / cell)));
  });
  return file;
}

std::filesystem::path write_fake_run(const std::filesystem::path& parent, const std::string& name, bool bonded,
                                     const std::filesystem::path& dtm) {
  const auto directory = parent / name;
  write_text(directory / "summary.json", summary(bonded));
  write_text(directory / "resolved_config.toml",
             fmt::format("[scene]\nname = \"{}\"\n\n[terrain]\ndtm = \"{}\"\n\n[water]\nlevel = 10.0\n", name, dtm.string()));
  write_text(directory / "water_entry_events.csv", entry_events(bonded));
  write_text(directory / "water_entry_series.csv", entry_series(bonded));
  write_text(directory / "final_balls.csv", final_balls(bonded));
  write_text(directory / "energy.csv", energy());
  if (bonded) write_text(directory / "bonds_intact.csv", "time_s,intact_bonds\n0,60\n2,60\n4,52\n6,45\n10,41\n");
  else write_text(directory / "trajectories.csv", trajectories());
  return directory;
}

}  // namespace talus::pipeline::testing
