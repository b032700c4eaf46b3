// Fake run directories for the report tests: a small GeoTIFF DTM of a valley
// falling east into water at 10 m, and two runs ("unbonded", "bonded") with
// synthetic files of the run-directory contract, with known numbers.
#pragma once

#include <filesystem>
#include <string>

namespace talus::pipeline::testing {

// The DTM: 40 × 30 cells of 5 m from (500000, 6000150), EPSG:32633,
// z = 59.25 − 1.5 column + 0.002 (72.5 − 5 row)² m (60 − 0.3 x' + 0.002 (y' − 75)² at cell centres, x', y' from the
// south-west corner); never within 0.01 m of the water level 10 m at a cell centre.
constexpr int fake_dtm_width = 40, fake_dtm_height = 30;
double fake_dtm_elevation(int column, int row);
std::filesystem::path write_fake_dtm(const std::filesystem::path& file);

// Writes run directory `name` under `parent`; the bonded run has bonds_intact.csv
// and no trajectories.csv. Entered mass: 6000 kg (unbonded), 4000 kg (bonded).
std::filesystem::path write_fake_run(const std::filesystem::path& parent, const std::string& name, bool bonded,
                                     const std::filesystem::path& dtm);

}  // namespace talus::pipeline::testing
