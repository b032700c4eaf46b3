// The small terrain of the terrain-driven run tests (pipeline and coupling):
// a 30 % slope falling to the east on a 48 x 24 grid of 5 m cells in UTM 33N,
// as ESRI ASCII grids with their .prj, and a detachment up to 8 m below it in
// a block near the top (8 m deep at the head scarp, daylighting downslope: a
// 50 % sliding plane), so the released mass can slide out. Also the scene
// sections that the tests running on it share.
#pragma once

#include <optional>
#include <sstream>
#include <string>

namespace talus::test {

inline const std::string utm_33_north_prj =
    "PROJCS[\"WGS_1984_UTM_Zone_33N\",GEOGCS[\"GCS_WGS_1984\",DATUM[\"D_WGS_1984\","
    "SPHEROID[\"WGS_1984\",6378137.0,298.257223563]],PRIMEM[\"Greenwich\",0.0],"
    "UNIT[\"Degree\",0.0174532925199433]],PROJECTION[\"Transverse_Mercator\"],"
    "PARAMETER[\"False_Easting\",500000.0],PARAMETER[\"False_Northing\",0.0],"
    "PARAMETER[\"Central_Meridian\",15.0],PARAMETER[\"Scale_Factor\",0.9996],"
    "PARAMETER[\"Latitude_Of_Origin\",0.0],UNIT[\"Meter\",1.0]]";

inline constexpr int slope_columns = 48, slope_rows = 24;
inline constexpr double slope_cell = 5.0, slope_west = 500000.0, slope_south = 6000000.0;  // m

// z = 0.3 (240 m - x) + offset; with `detachment`, lowered by 12 - column m in the release block.
inline std::string slope_grid(bool detachment, double offset = 0.0) {
  std::ostringstream text;
  text << "ncols " << slope_columns << "\nnrows " << slope_rows << "\nxllcorner " << slope_west << "\nyllcorner " << slope_south
       << "\ncellsize " << slope_cell << "\nNODATA_value -9999\n";
  for (int row = 0; row < slope_rows; ++row)
    for (int column = 0; column < slope_columns; ++column) {
      double z = 0.3 * (slope_columns * slope_cell - (column + 0.5) * slope_cell) + offset;
      if (detachment && column >= 4 && column < 12 && row >= 8 && row < 16) z -= 12.0 - column;  // m
      text << z << (column + 1 < slope_columns ? " " : "\n");
    }
  return text.str();
}

// The TOML sections the slope's run tests share, after each test's own [scene], [time] and [output]:
// rock of 2650 kg/m3, contact stiffnesses of 4e8 / 3e8 N/m, gravity, a wall restitution of 0.5, the
// rasters terrain.EXT and detachment.EXT meshed at 0.2 m, and a release of 12 balls of 1.5-2 m.
// A ball-ball friction left out takes the scene default. Each test appends its own tables after it.
inline std::string slope_scene_sections(double ball_wall_friction, std::optional<double> ball_ball_friction,
                                        const std::string& raster_extension = "asc") {
  std::ostringstream text;
  text << "[[material]]\nname = \"rock\"\ndensity = 2650.0\n"
       << "[contact.ball_ball]\nnormal_stiffness = 4e8\nshear_stiffness = 3e8\n";
  if (ball_ball_friction) text << "friction = " << *ball_ball_friction << "\n";
  text << "[contact.ball_wall]\nnormal_stiffness = 4e8\nshear_stiffness = 3e8\nfriction = " << ball_wall_friction << "\n"
       << "[effects.gravity]\n[effects.viscous_damping.ball_wall]\nrestitution = 0.5\n"
       << "[terrain]\ndtm = \"terrain." << raster_extension << "\"\ndetachment = \"detachment." << raster_extension
       << "\"\nmesh_tolerance = 0.2\n"
       << "[release]\nr_min = 1.5\nr_max = 2.0\nball_count = 12\n";
  return text.str();
}

}  // namespace talus::test
