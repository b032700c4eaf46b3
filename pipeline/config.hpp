// The typed scene configuration the rest of Talus works with, and the entry
// points that read it from a TOML file plus --set overrides. Everything in
// SceneConfig has been validated against pipeline/config_schema.cpp and has
// its defaults filled in; std::optional marks keys (and tables) that may be
// absent. Deliberately free of toml++: the parser stays inside .cpp files.
// Units SI throughout.
#pragma once

#include "pipeline/errors.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace talus::pipeline {

using Float3 = std::array<double, 3>;

struct SceneInfo {
  std::string name;
  std::optional<std::string> description;
};

struct TimeConfig {
  double duration = 0.0;             // s
  std::optional<double> dt;          // s; absent: safety_factor × critical step
  double safety_factor = 0.2;        // fraction of the critical step
};

struct OutputConfig {
  std::filesystem::path directory;   // run directory (relative to the working directory unless absolute)
  double trajectory_interval = 0.0;  // s, 0 = off
  double energy_interval = 0.01;     // s, 0 = off
  double snapshot_interval = 1.0;    // s, 0 = off
  double deposit_cell_size = 0.0;    // m, 0 = the largest ball diameter
  double checkpoint_interval = 0.0;  // s, 0 = only when interrupted
  // Not a scene key: where the stage cache (meshes, packed releases) lives; empty: .talus-cache
  // beside the run directory. The accuracy study gives a run of a knob that re-packs the release
  // a cache of its own, so that every setting of it pays for its packing.
  std::filesystem::path stage_cache;
};

// When the run-out ends before the duration (see [stop] in configs/README.md).
struct StopConfig {
  bool when_settled = true;  // stop once every ball is at rest or removed
  double rest_speed = 0.05;  // m/s, translational speed below which a ball may be at rest
  double rest_time = 1.0;    // s, how long it must stay below rest_speed
};

// Sleeping balls (see [sleep] in configs/README.md).
struct SleepConfig {
  bool enabled = false;
  double speed = 0.05;      // m/s
  double time = 1.0;        // s
  double wake_speed = 0.1;  // m/s
};

struct DomainConfig {
  Float3 min{};  // m
  Float3 max{};  // m
};

struct NeighbourConfig {
  double skin = 0.1;  // m, absolute
  std::uint32_t sort_interval = 20;  // rebuilds between spatial sorts of the balls; 0: never
};

struct MaterialConfig {
  std::string name;
  double density = 0.0;                   // kg/m³
  std::optional<double> normal_stiffness; // N/m, overrides contact.ball_ball (linear law)
  std::optional<double> shear_stiffness;  // N/m
  std::optional<double> youngs_modulus;   // Pa, overrides contact.ball_ball (Hertz law)
  std::optional<double> poisson_ratio;
};

enum class NormalLaw { Linear, Hertz };
enum class TangentialLaw { CoulombSpring, Mindlin, None };

struct ContactParameters {
  std::optional<double> normal_stiffness;  // N/m; ball_ball: of one ball, ball_wall: of the contact
  std::optional<double> shear_stiffness;   // N/m
  double friction = 0.5;                   // Coulomb μ
  std::optional<double> youngs_modulus;    // Pa; ball_wall: the walls'
  std::optional<double> poisson_ratio;
};

struct ContactConfig {
  NormalLaw normal = NormalLaw::Linear;
  TangentialLaw tangential = TangentialLaw::CoulombSpring;
  ContactParameters ball_ball;
  ContactParameters ball_wall;
};

struct GravityConfig {
  Float3 acceleration{0.0, 0.0, -9.81};  // m/s²
};

// Exactly one of normal_ratio and restitution is set.
struct ViscousDampingParameters {
  std::optional<double> normal_ratio;  // β_n, fraction of critical damping
  std::optional<double> restitution;   // e of a normal impact
  double shear_ratio = 0.0;            // β_s
};

enum class ViscousNormalMode { Full, NoTension };

struct ViscousDampingConfig {
  std::optional<ViscousDampingParameters> ball_ball;  // absent: no ball–ball damping
  std::optional<ViscousDampingParameters> ball_wall;
  ViscousNormalMode normal_mode = ViscousNormalMode::Full;
  bool shear_damping_during_slip = true;
};

struct LocalDampingConfig {
  double coefficient = 0.7;  // α
};

enum class RollingResistanceLaw { Sag, RollingSpring };

struct RollingResistanceConfig {
  RollingResistanceLaw law = RollingResistanceLaw::Sag;
  std::optional<double> sag;          // m, set for law Sag
  std::optional<double> coefficient;  // μ_r, set for law RollingSpring
};

enum class WaterEntryRule { Centre, LowestPoint };

// Water entry into the scene's [water] body (coupling/, issue 5).
struct WaterEffectConfig {
  WaterEntryRule entry_rule = WaterEntryRule::Centre;
  bool continue_under_water = false;  // after_entry = "continue": buoyancy and drag, no removal
  double drag_coefficient = 0.47;     // C_d, continue only
  double water_density = 1000.0;      // kg/m³, continue only
  std::optional<double> cell_size;    // m, source grid; absent: the terrain cell size
  double output_interval = 1.0;       // s
  bool dtopo = false;                 // write water_entry.dtopo
};

enum class BondLaw { Contact, Parallel };

struct ContactBondConfig {
  double tensile_strength = 0.0;          // N
  double shear_strength = 0.0;            // N
  std::optional<double> normal_stiffness; // N/m of the bonded pair; absent: from contact.ball_ball
  std::optional<double> shear_stiffness;  // N/m
};

struct ParallelBondConfig {
  double radius_multiplier = 1.0;
  double normal_stiffness = 0.0;   // Pa/m
  double shear_stiffness = 0.0;    // Pa/m
  double tensile_strength = 0.0;   // Pa
  double cohesive_strength = 0.0;  // Pa
};

struct JointPlaneConfig {
  Float3 point{};   // m
  Float3 normal{};  // unit
};

struct BondsConfig {
  BondLaw law = BondLaw::Contact;
  std::optional<double> release_time;  // s; absent: the earliest wall removal time, else 0
  double gap_tolerance = 0.0;          // m
  std::optional<ContactBondConfig> contact;    // set for law Contact
  std::optional<ParallelBondConfig> parallel;  // set for law Parallel
  std::vector<std::vector<std::array<double, 2>>> polygons;  // m, x and y of each polygon's corners
  std::vector<JointPlaneConfig> joints;
};

// An effect is on exactly when its member is set.
struct EffectsConfig {
  std::optional<GravityConfig> gravity;
  std::optional<ViscousDampingConfig> viscous_damping;
  std::optional<LocalDampingConfig> local_damping;
  std::optional<RollingResistanceConfig> rolling_resistance;
  std::optional<WaterEffectConfig> water;
  std::optional<BondsConfig> bonds;
};

struct BallConfig {
  Float3 position{};           // m
  Float3 velocity{};           // m/s
  Float3 spin{};               // rad/s
  double radius = 0.0;         // m
  std::string material;        // a name in SceneConfig::materials
  std::size_t material_index = 0;  // its index there
};

enum class WallType { Plane, Mesh };

struct WallConfig {
  WallType type = WallType::Plane;
  std::string name;
  std::optional<Float3> point;                // m, plane only
  std::optional<Float3> normal;               // unit vector, plane only
  std::optional<std::filesystem::path> file;  // absolute, mesh only
  std::optional<double> removal_time;         // s; absent: never removed
};

struct TerrainConfig {
  std::filesystem::path dtm;                          // absolute
  std::optional<std::filesystem::path> detachment;    // absolute
  std::optional<std::filesystem::path> release_area;  // absolute
  std::optional<std::string> target_crs;              // EPSG code or WKT; absent: from the DTM
  bool fill_nodata = false;
  double release_threshold = 0.1;                     // m
  double negative_thickness_tolerance = 0.01;         // m
  double mesh_tolerance = 0.5;                        // m, vertical error of the sliding-surface TIN; 0: full resolution
  std::optional<std::array<double, 4>> area_of_interest;  // m, min_x, min_y, max_x, max_y in the target CRS
};

struct WaterConfig {
  double level = 0.0;  // m
  std::optional<std::filesystem::path> mask_polygon;  // absolute
  std::optional<std::filesystem::path> mask_raster;   // absolute
  std::optional<std::filesystem::path> bathymetry;    // absolute
};

struct ReleaseConfig {
  double r_min = 0.0;  // m
  double r_max = 0.0;  // m
  std::int64_t ball_count = 0;
  std::string material;
  std::size_t material_index = 0;
  std::uint64_t seed = 1;
  std::int64_t settling_steps = 200000;  // most steps per settling round of the packing
  double settling_safety_factor = 0.2;   // the packing's time step, as a fraction of its critical step
};

struct SceneConfig {
  std::filesystem::path source_file;  // the config file as given
  std::string resolved_toml;          // the scene with defaults filled in: resolved_config.toml
  std::vector<std::string> warnings;  // "FILE:LINE:COLUMN: warning: ..." lines
  // Where each value came from, by dotted key ("time.dt", "ball[2].radius"):
  // "FILE:LINE:COLUMN" or "--set KEY=VALUE". Defaults have no entry.
  std::map<std::string, std::string, std::less<>> locations;

  // [[scenario]] names after sweep expansion, in file order (empty: no scenarios),
  // and the one applied to this config, if any.
  std::vector<std::string> scenario_names;
  std::optional<std::string> scenario;

  SceneInfo scene;
  TimeConfig time;
  OutputConfig output;
  StopConfig stop;
  SleepConfig sleep;
  std::optional<DomainConfig> domain;
  NeighbourConfig neighbour;
  std::vector<MaterialConfig> materials;
  ContactConfig contact;
  EffectsConfig effects;
  std::vector<BallConfig> balls;
  std::vector<WallConfig> walls;
  std::optional<TerrainConfig> terrain;
  std::optional<WaterConfig> water;
  std::optional<ReleaseConfig> release;
};

// One problem found in a config: location is "FILE:LINE:COLUMN", "FILE" or
// "--set KEY=VALUE". ConfigError lists them in file order, overrides last.
struct ConfigDiagnostic {
  std::string location;
  std::string message;
  std::size_t line = 0;    // 1-based; 0 when the location has no position
  std::size_t column = 0;  // 1-based; 0 when the location has no position
  std::string text() const { return location + ": error: " + message; }
};

// All the problems of one config at once; what() is their text, one a line.
class ConfigError : public InputError {
 public:
  explicit ConfigError(std::vector<ConfigDiagnostic> diagnostics);
  const std::vector<ConfigDiagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<ConfigDiagnostic> diagnostics_;
};

// Reads, overrides (each "KEY=VALUE", see configs/README.md), validates and
// converts a scene file. Throws ConfigError listing every problem, or
// InputError when the file cannot be read.
// With `scenario`, the named [[scenario]]'s overrides are applied first
// (before `overrides`); an unknown name is a ConfigError listing the names.
SceneConfig load_scene_config(const std::filesystem::path& file, const std::vector<std::string>& overrides = {},
                              const std::optional<std::string>& scenario = std::nullopt);

// The same for a scene given as text; source_name stands for the file in
// messages and its folder is the base of relative input paths.
SceneConfig parse_scene_config(std::string_view text, const std::filesystem::path& source_name,
                               const std::vector<std::string>& overrides = {},
                               const std::optional<std::string>& scenario = std::nullopt);

// The stable-step cross-check, called once the critical step is known: when
// time.dt is not below critical_dt (s), the message "LOCATION: time.dt = ...
// must be below the stable limit ... s ..." (LOCATION as in `locations`).
std::optional<std::string> validate_time_step(const SceneConfig& config, double critical_dt);

// The step to integrate with: time.dt, or safety_factor × critical_dt (s).
double effective_time_step(const SceneConfig& config, double critical_dt);

// One line for `talus validate`: counts of balls, walls and materials, laws, effects.
std::string summarize(const SceneConfig& config);

// The key-by-key reference (configs/README.md).
std::string config_reference_markdown();

}  // namespace talus::pipeline
