// The content of the Talus scene schema: which tables and keys a scene file
// has, with types, defaults, units, ranges and documentation. Editing this
// file changes validation, the resolved config and configs/README.md at once
// (regenerate the latter with `talus validate --print-schema-markdown`).
#include "pipeline/config_schema.hpp"

#include "dem/bonds.hpp"

#include <utility>

// The tables below use designated initializers and leave out members whose
// defaults are meant; GCC would warn about each left-out member.
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

namespace talus::pipeline::schema {
namespace {

using enum ValueType;
using Float3Value = std::array<double, 3>;

std::vector<KeySpec> contact_parameter_keys(bool ball_wall) {
  const std::string side = ball_wall ? "the ball–wall contact" : "ONE ball";
  return {
      {.name = "normal_stiffness", .type = Float, .unit = "N/m", .minimum = above(0),
       .doc = ball_wall ? "Linear law: normal stiffness of the ball–wall contact itself."
                        : "Linear law: normal stiffness of ONE ball; a ball–ball contact is two "
                          "balls in series, k = k1·k2/(k1+k2)."},
      {.name = "shear_stiffness", .type = Float, .unit = "N/m", .minimum = above(0),
       .doc = "Linear law with coulomb_spring: shear stiffness of " + side +
              (ball_wall ? "." : " (in series like normal_stiffness).")},
      {.name = "friction", .type = Float, .default_value = 0.5, .minimum = at_least(0),
       .doc = "Coulomb friction coefficient μ of the " +
              std::string(ball_wall ? "ball–wall" : "ball–ball") + " contact."},
      {.name = "youngs_modulus", .type = Float, .unit = "Pa", .minimum = above(0),
       .doc = ball_wall ? "Hertz law: Young's modulus of the walls."
                        : "Hertz law: Young's modulus of the balls (a [[material]] may override it)."},
      {.name = "poisson_ratio", .type = Float, .minimum = at_least(0), .maximum = below(0.5),
       .doc = ball_wall ? "Hertz law: Poisson's ratio of the walls."
                        : "Hertz law: Poisson's ratio of the balls (a [[material]] may override it)."},
  };
}

std::vector<KeySpec> viscous_damping_keys() {
  return {
      {.name = "normal_ratio", .type = Float, .minimum = at_least(0), .maximum = below(1),
       .doc = "Normal damping as a fraction β_n of critical damping."},
      {.name = "restitution", .type = Float, .minimum = above(0), .maximum = at_most(1),
       .doc = "Normal damping given as the coefficient of restitution e of a normal impact."},
      {.name = "shear_ratio", .type = Float, .default_value = 0.0, .minimum = at_least(0),
       .maximum = below(1), .doc = "Shear damping as a fraction β_s of critical damping."},
  };
}

std::vector<TableSpec> general_tables() {
  return {
      {.path = "scene", .doc = "What the scene is called; the name is used in the default output directory.",
       .keys = {{.name = "name", .type = String, .default_value = std::string("scene"),
                 .doc = "Short name, used in file and directory names (no '/')."},
                {.name = "description", .type = String, .doc = "Free text for reports."}}},
      {.path = "time", .doc = "Length of the run and the time step.",
       .keys = {{.name = "duration", .type = Float, .unit = "s", .required = true, .minimum = above(0),
                 .doc = "Simulated time to run."},
                {.name = "dt", .type = Float, .unit = "s", .minimum = above(0),
                 .doc = "Explicit time step; must be below the stable limit computed at the start of the run."},
                {.name = "safety_factor", .type = Float, .default_value = 0.2, .minimum = above(0),
                 .maximum = at_most(1),
                 .doc = "Time step as a fraction of the critical step, used when dt is absent."}}},
      {.path = "output", .doc = "Where and how often the run writes its results.",
       .keys = {{.name = "directory", .type = OutputDirectory,
                 .default_value = std::string("runs/{scene.name}"),
                 .doc = "Run directory, relative to the working directory; `talus run -o` overrides it."},
                {.name = "trajectory_interval", .type = Float, .unit = "s", .default_value = 0.0,
                 .minimum = at_least(0), .doc = "Interval between trajectory records of every ball; 0 = off."},
                {.name = "energy_interval", .type = Float, .unit = "s", .default_value = 0.01,
                 .minimum = at_least(0), .doc = "Interval between energy-budget records; 0 = off."},
                {.name = "snapshot_interval", .type = Float, .unit = "s", .default_value = 1.0,
                 .minimum = at_least(0),
                 .doc = "Interval between ball snapshots in snapshots.h5 (positions, radii, velocities, ids; "
                        "snapshots.xdmf opens them in ParaView); 0 = off."},
                {.name = "checkpoint_interval", .type = Float, .unit = "s", .default_value = 0.0,
                 .minimum = at_least(0),
                 .doc = "Simulated time between checkpoints (checkpoint.h5 in the run directory, replaced "
                        "atomically each time); 0: only when the run is interrupted (Ctrl-C, SIGTERM). "
                        "`talus run --resume RUN_DIR` continues from the last one."},
                {.name = "deposit_cell_size", .type = Float, .unit = "m", .default_value = 0.0,
                 .minimum = at_least(0),
                 .doc = "Cell size of the grid on which summary.json's deposit_area_m2 counts the cells holding "
                        "the centre of a ball at rest; 0: the largest ball diameter."}}},
      {.path = "stop", .doc = "When the run ends before time.duration: once every ball is at rest, has entered the "
                              "water or has left the domain.",
       .keys = {{.name = "when_settled", .type = Boolean, .default_value = true,
                 .doc = "Stop once every ball is at rest, in the water or removed (never before the last [[wall]] "
                        "removal_time); false: always run to time.duration."},
                {.name = "rest_speed", .type = Float, .unit = "m/s", .default_value = 0.05, .minimum = above(0),
                 .doc = "A ball is at rest while its translational speed stays below this (spin is left out: "
                        "rotation about the contact normal is undamped)."},
                {.name = "rest_time", .type = Float, .unit = "s", .default_value = 1.0, .minimum = at_least(0),
                 .doc = "How long the speed must stay below rest_speed before the ball counts as at rest."}}},
      {.path = "domain", .presence = TablePresence::Optional,
       .doc = "Box outside which balls are removed (and counted); absent = no removal.",
       .keys = {{.name = "min", .type = Float3, .unit = "m", .required = true, .doc = "Lower corner."},
                {.name = "max", .type = Float3, .unit = "m", .required = true, .doc = "Upper corner."}}},
      {.path = "sleep", .doc = "Sleeping balls (dem/sleeping.hpp): a ball quiet for `time` (speed and rim speed "
                               "|omega| r below `speed`) stops being integrated and its contacts with other sleepers "
                               "and with walls are not evaluated, until something touches it (a contact with an awake "
                               "ball begins or ends, a ball touching it moves faster than `wake_speed` or is removed, a "
                               "wall is removed). Saves the time of deposited mass; its accuracy cost is in "
                               "bench/RESULTS.md (accuracy study). Always present: left out, it is off.",
       .keys = {{.name = "enabled", .type = Boolean, .default_value = false, .doc = "Let balls at rest sleep."},
                {.name = "speed", .type = Float, .unit = "m/s", .default_value = 0.05, .minimum = above(0),
                 .doc = "A ball is quiet while its speed and its rim speed |omega| r stay below this."},
                {.name = "time", .type = Float, .unit = "s", .default_value = 1.0, .minimum = at_least(0),
                 .doc = "How long a ball must stay quiet before it sleeps (checked every fifth of it)."},
                {.name = "wake_speed", .type = Float, .unit = "m/s", .default_value = 0.1, .minimum = above(0),
                 .doc = "An awake ball touching a sleeper faster than this (speed or rim speed) wakes it; at "
                        "least `speed`."}}},
      {.path = "neighbour", .doc = "Verlet neighbour list.",
       .keys = {{.name = "skin", .type = Float, .unit = "m", .default_value = 0.1, .minimum = above(0),
                 .doc = "Absolute skin distance: pairs closer than r1 + r2 + skin are listed; the list "
                        "is rebuilt once a ball has moved skin/2."},
                {.name = "sort_interval", .type = Integer, .default_value = std::int64_t{20}, .minimum = at_least(0),
                 .maximum = at_most(4294967295.0),  // the engine's 32-bit count
                 .doc = "The balls are put in spatial (Morton) order at every this-many-th rebuild, the first "
                        "included, so that balls near each other are near in memory (faster contact loops); 0: "
                        "never. Outputs name balls by id and list them in id order either way; the order of "
                        "summation, and so the rounding, changes with it (bench/RESULTS.md)."}}},
  };
}

std::vector<TableSpec> material_and_contact_tables() {
  return {
      {.path = "material", .presence = TablePresence::ArrayOfTables,
       .doc = "Ball materials; balls name one, the first is the default.",
       .keys = {{.name = "name", .type = String, .required = true, .doc = "Unique name balls refer to."},
                {.name = "density", .type = Float, .unit = "kg/m³", .required = true, .minimum = above(0),
                 .doc = "Density of the ball material."},
                {.name = "normal_stiffness", .type = Float, .unit = "N/m", .minimum = above(0),
                 .doc = "Linear law: overrides contact.ball_ball.normal_stiffness for balls of this material."},
                {.name = "shear_stiffness", .type = Float, .unit = "N/m", .minimum = above(0),
                 .doc = "Linear law: overrides contact.ball_ball.shear_stiffness for balls of this material."},
                {.name = "youngs_modulus", .type = Float, .unit = "Pa", .minimum = above(0),
                 .doc = "Hertz law: overrides contact.ball_ball.youngs_modulus."},
                {.name = "poisson_ratio", .type = Float, .minimum = at_least(0), .maximum = below(0.5),
                 .doc = "Hertz law: overrides contact.ball_ball.poisson_ratio."}}},
      {.path = "contact", .doc = "Contact laws; the parameters are set per contact kind in the sub-tables.",
       .keys = {{.name = "normal", .type = Choice, .default_value = std::string("linear"),
                 .choices = {"linear", "hertz"}, .doc = "Normal force law."},
                {.name = "tangential", .type = Choice, .default_value = std::string("coulomb_spring"),
                 .choices = {"coulomb_spring", "mindlin", "none"},
                 .doc = "Tangential force law, capped by Coulomb friction (see cross-checks for valid pairs)."}}},
      {.path = "contact.ball_ball", .doc = "Parameters of ball–ball contacts.",
       .keys = contact_parameter_keys(false)},
      {.path = "contact.ball_wall", .doc = "Parameters of ball–wall contacts (planes, meshes, terrain).",
       .keys = contact_parameter_keys(true)},
  };
}

std::vector<TableSpec> effect_tables() {
  return {
      {.path = "effects", .doc = "Optional physics; each effect is on when its sub-table is present."},
      {.path = "effects.gravity", .presence = TablePresence::Optional, .doc = "Uniform gravity.",
       .keys = {{.name = "acceleration", .type = Float3, .unit = "m/s²",
                 .default_value = Float3Value{0.0, 0.0, -9.81}, .doc = "Gravitational acceleration."}}},
      {.path = "effects.viscous_damping", .presence = TablePresence::Optional,
       .doc = "Viscous dashpots in parallel with the contact springs, per contact kind.",
       .keys = {{.name = "normal_mode", .type = Choice, .default_value = std::string("full"),
                 .choices = {"full", "no_tension"},
                 .doc = "no_tension: the damped normal force is never attractive."},
                {.name = "shear_damping_during_slip", .type = Boolean, .default_value = true,
                 .doc = "Keep the shear dashpot while the contact slides."}}},
      {.path = "effects.viscous_damping.ball_ball", .presence = TablePresence::Optional,
       .doc = "Damping of ball–ball contacts; absent = none.", .keys = viscous_damping_keys(),
       .exactly_one_of = {{{"normal_ratio", "restitution"}}}},
      {.path = "effects.viscous_damping.ball_wall", .presence = TablePresence::Optional,
       .doc = "Damping of ball–wall contacts; absent = none.", .keys = viscous_damping_keys(),
       .exactly_one_of = {{{"normal_ratio", "restitution"}}}},
      {.path = "effects.local_damping", .presence = TablePresence::Optional,
       .doc = "Cundall's local (non-viscous) damping of each ball's unbalanced force and moment.",
       .keys = {{.name = "coefficient", .type = Float, .default_value = 0.7, .minimum = at_least(0),
                 .maximum = below(1), .doc = "Damping coefficient α."}}},
      {.path = "effects.rolling_resistance", .presence = TablePresence::Optional,
       .doc = "Resistance to rolling at ball–wall and ball–ball contacts.",
       .keys = {{.name = "law", .type = Choice, .required = true, .choices = {"sag", "rolling_spring"},
                 .doc = "sag: constant resisting moment from a contact sag; rolling_spring: elastic-plastic spring."},
                {.name = "sag", .type = Float, .unit = "m", .required = true, .minimum = at_least(0),
                 .applies_when = Condition{"law", "sag"},
                 .doc = "Offset of the normal force ahead of the contact point."},
                {.name = "coefficient", .type = Float, .required = true, .minimum = at_least(0),
                 .applies_when = Condition{"law", "rolling_spring"},
                 .doc = "Rolling resistance coefficient μ_r."}}},
      {.path = "effects.water", .presence = TablePresence::Optional,
       .doc = "Water entry into the [water] body of a [terrain] scene: each ball's entry is an event "
              "(water_entry_events.csv), binned into the tsunami source water_entry.nc (and water_entry.dtopo "
              "for GeoClaw) on a grid and interval; see README.md, \"Water entry and tsunami source\".",
       .keys = {{.name = "entry_rule", .type = Choice, .default_value = std::string("centre"),
                 .choices = {"centre", "lowest_point"},
                 .doc = "A ball enters when its centre (centre) or its lowest point, centre - radius "
                        "(lowest_point), is at or below the water level over a cell of the water body."},
                {.name = "after_entry", .type = Choice, .default_value = std::string("remove"),
                 .choices = {"remove", "continue"},
                 .doc = "remove: the ball leaves the run on entry (removed_balls.csv reason \"water\"), as the "
                        "paper counts mass reaching the water; continue: it goes on under buoyancy and quadratic drag "
                        "and settles on the bed."},
                {.name = "drag_coefficient", .type = Float, .default_value = 0.47, .minimum = at_least(0),
                 .applies_when = Condition{"after_entry", "continue"},
                 .doc = "Drag coefficient C_d of the force 1/2 rho_w C_d A |v| v (A = pi r², times the submerged "
                        "fraction); 0.47 is a sphere's at high Reynolds number."},
                {.name = "water_density", .type = Float, .unit = "kg/m³", .default_value = 1000.0,
                 .minimum = above(0), .applies_when = Condition{"after_entry", "continue"},
                 .doc = "Density rho_w of the water, for buoyancy and drag (1025 for sea water)."},
                {.name = "cell_size", .type = Float, .unit = "m", .minimum = above(0),
                 .doc = "Cell size of the source grid, aligned on the terrain grid's north-west corner and covering "
                        "the water body; absent: the terrain cell size."},
                {.name = "output_interval", .type = Float, .unit = "s", .default_value = 1.0, .minimum = above(0),
                 .doc = "Time step of the source grid and series (water_entry.nc, .dtopo, water_entry_series.csv)."},
                {.name = "dtopo", .type = Boolean, .default_value = false,
                 .doc = "Also write water_entry.dtopo, GeoClaw dtopo type 3: cumulative thickness of entered "
                        "solid per cell."}}},
  };
}

// Bonds between balls (dem/bonds.hpp): the law's name from the engine's registry, its parameters in the
// sub-table named after it, where they are made (gap, polygons, joint planes) and when (the release).
std::vector<TableSpec> bond_tables() {
  return {
      {.path = "effects.bonds", .presence = TablePresence::Optional,
       .doc = "Bonds between the balls in contact at the release, so the mass starts as blocks that break up (paper "
              "3.1). The law's parameters are in the sub-table of its name.",
       .keys = {{.name = "law", .type = Choice, .default_value = std::string("contact"), .choices = dem::bond_law_names(),
                 .doc = "contact: PFC's contact bond (strengths in N); parallel: Potyondy & Cundall's parallel bond "
                        "(a cement disc carrying force and moment, strengths in Pa)."},
                {.name = "release_time", .type = Float, .unit = "s", .minimum = at_least(0),
                 .doc = "When the bonds are made. Absent: at the release, i.e. the earliest [[wall]] removal_time, "
                        "else t = 0 (terrain scenes start at the release)."},
                {.name = "gap_tolerance", .type = Float, .unit = "m", .default_value = 0.0, .minimum = at_least(0),
                 .doc = "Pairs whose surfaces are at most this far apart are bonded (touching and overlapping pairs always)."}}},
      {.path = "effects.bonds.contact", .presence = TablePresence::Optional,
       .doc = "Contact bond: while intact it carries the pair's whole interaction (normal spring in tension and "
              "compression, shear spring without slip); broken, the pair is an ordinary frictional contact.",
       .keys = {{.name = "tensile_strength", .type = Float, .unit = "N", .required = true, .minimum = above(0),
                 .doc = "Tensile normal force at which the bond breaks (the paper: 1e9)."},
                {.name = "shear_strength", .type = Float, .unit = "N", .required = true, .minimum = above(0),
                 .doc = "Shear force at which the bond breaks (the paper: 1e9)."},
                {.name = "normal_stiffness", .type = Float, .unit = "N/m", .minimum = above(0),
                 .doc = "Normal stiffness of the bonded pair; absent: the linear ball–ball contact's, two balls of "
                        "contact.ball_ball.normal_stiffness in series (k/2)."},
                {.name = "shear_stiffness", .type = Float, .unit = "N/m", .minimum = above(0),
                 .doc = "Shear stiffness of the bonded pair; absent: contact.ball_ball.shear_stiffness / 2, else the "
                        "bond's normal_stiffness."}}},
      {.path = "effects.bonds.parallel", .presence = TablePresence::Optional,
       .doc = "Parallel bond (Potyondy & Cundall 2004): a disc of radius radius_multiplier × min(r_a, r_b) in parallel "
              "with the contact; breaks when σ = −F_n/A + |M_b|R/I reaches tensile_strength or τ = |F_s|/A + |M_t|R/J "
              "reaches cohesive_strength.",
       .keys = {{.name = "radius_multiplier", .type = Float, .default_value = 1.0, .minimum = above(0),
                 .doc = "Disc radius as a multiple of the smaller ball's radius."},
                {.name = "normal_stiffness", .type = Float, .unit = "Pa/m", .required = true, .minimum = above(0),
                 .doc = "Normal stiffness per unit area of the disc."},
                {.name = "shear_stiffness", .type = Float, .unit = "Pa/m", .required = true, .minimum = above(0),
                 .doc = "Shear stiffness per unit area of the disc."},
                {.name = "tensile_strength", .type = Float, .unit = "Pa", .required = true, .minimum = above(0),
                 .doc = "Largest tensile stress σ before the bond breaks."},
                {.name = "cohesive_strength", .type = Float, .unit = "Pa", .required = true, .minimum = above(0),
                 .doc = "Largest shear stress τ before the bond breaks."}}},
      {.path = "effects.bonds.polygon", .presence = TablePresence::ArrayOfTables,
       .doc = "Areas to bond: with polygons, a pair is bonded only when both centres are inside the same one (by x "
              "and y), so separate polygons make separate blocks; none: everywhere.",
       .keys = {{.name = "vertices", .type = PointList2, .unit = "m", .required = true,
                 .doc = "Corners [x, y] in order (either orientation), at least three."}}},
      {.path = "effects.bonds.joint", .presence = TablePresence::ArrayOfTables,
       .doc = "Joint planes: pairs whose centres lie on opposite sides of one are not bonded, so the mass starts as "
              "several blocks.",
       .keys = {{.name = "point", .type = Float3, .unit = "m", .required = true, .doc = "A point on the plane."},
                {.name = "normal", .type = Float3, .required = true, .nonzero = true,
                 .doc = "The plane's normal (either sense); normalised on reading."}}},
  };
}

std::vector<TableSpec> scene_content_tables() {
  return {
      {.path = "ball", .presence = TablePresence::ArrayOfTables,
       .doc = "Explicit balls (verification scenes).",
       .keys = {{.name = "position", .type = Float3, .unit = "m", .required = true, .doc = "Centre."},
                {.name = "velocity", .type = Float3, .unit = "m/s", .default_value = Float3Value{0, 0, 0},
                 .doc = "Initial velocity."},
                {.name = "spin", .type = Float3, .unit = "rad/s", .default_value = Float3Value{0, 0, 0},
                 .doc = "Initial angular velocity."},
                {.name = "radius", .type = Float, .unit = "m", .required = true, .minimum = above(0),
                 .doc = "Radius."},
                {.name = "material", .type = String, .default_value = std::string("{material[0].name}"),
                 .doc = "Name of a [[material]]; default: the first one."}}},
      {.path = "wall", .presence = TablePresence::ArrayOfTables,
       .doc = "Explicit walls: infinite planes or triangle meshes.",
       .keys = {{.name = "type", .type = Choice, .required = true, .choices = {"plane", "mesh"},
                 .doc = "Kind of wall."},
                {.name = "name", .type = String, .default_value = std::string("wall{index}"),
                 .doc = "Unique name for logs and output; default wall0, wall1, ..."},
                {.name = "point", .type = Float3, .unit = "m", .required = true,
                 .applies_when = Condition{"type", "plane"}, .doc = "A point on the plane."},
                {.name = "normal", .type = Float3, .required = true, .nonzero = true,
                 .applies_when = Condition{"type", "plane"},
                 .doc = "Normal pointing to the side the balls are on; normalised on reading."},
                {.name = "file", .type = InputFile, .required = true, .applies_when = Condition{"type", "mesh"},
                 .doc = "STL, PLY, OFF or OBJ file, relative to the config file's folder."},
                {.name = "removal_time", .type = Float, .unit = "s", .minimum = at_least(0),
                 .doc = "The wall is deleted at this time (a release gate); absent = never."}}},
      {.path = "terrain", .presence = TablePresence::Optional,
       .doc = "Run-out scene: terrain and failure geometry (used by later stages).",
       .keys = {{.name = "dtm", .type = InputFile, .required = true,
                 .doc = "Digital terrain model raster (any format GDAL reads; elevations in metres)."},
                {.name = "detachment", .type = InputFile,
                 .doc = "Raster of the detachment (sliding) surface under the unstable mass."},
                {.name = "release_area", .type = InputFile,
                 .doc = "Polygon of the release area (GeoPackage, Shapefile, GeoJSON, ...); absent: the cells "
                        "where the detachment lies more than release_threshold below the DTM."},
                {.name = "target_crs", .type = String,
                 .doc = "Projected metric CRS all inputs are brought to (\"EPSG:32633\" or WKT); absent: the "
                        "DTM's own if projected in metres, else the UTM zone of its centre."},
                {.name = "fill_nodata", .type = Boolean, .default_value = false,
                 .doc = "Fill nodata holes of the rasters (GDAL FillNodata) instead of refusing them."},
                {.name = "release_threshold", .type = Float, .unit = "m", .default_value = 0.1,
                 .minimum = at_least(0),
                 .doc = "Derived release area: detachment at least this far below the DTM."},
                {.name = "negative_thickness_tolerance", .type = Float, .unit = "m", .default_value = 0.01,
                 .minimum = at_least(0),
                 .doc = "Detachment above the DTM inside the release area by more than this is an error."},
                {.name = "mesh_tolerance", .type = Float, .unit = "m", .default_value = 0.5,
                 .minimum = at_least(0),
                 .doc = "Vertical error bound of the sliding-surface wall mesh (greedy TIN); 0: full raster "
                        "resolution. The release area is always meshed at full resolution."}}},
      {.path = "terrain.area_of_interest", .presence = TablePresence::Optional,
       .doc = "Bounding box in the target CRS that clips every input; absent: the whole DTM.",
       .keys = {{.name = "min_x", .type = Float, .unit = "m", .required = true, .doc = "West edge."},
                {.name = "min_y", .type = Float, .unit = "m", .required = true, .doc = "South edge."},
                {.name = "max_x", .type = Float, .unit = "m", .required = true, .doc = "East edge (> min_x)."},
                {.name = "max_y", .type = Float, .unit = "m", .required = true, .doc = "North edge (> min_y)."}}},
      {.path = "water", .presence = TablePresence::Optional, .doc = "Run-out scene: still water body.",
       .keys = {{.name = "level", .type = Float, .unit = "m", .required = true,
                 .doc = "Elevation of the still water surface."},
                {.name = "mask_polygon", .type = InputFile,
                 .doc = "Polygon limiting the water body (any vector format GDAL reads)."},
                {.name = "mask_raster", .type = InputFile,
                 .doc = "Raster limiting the water body to its nonzero cells."},
                {.name = "bathymetry", .type = InputFile,
                 .doc = "Raster of the bed under the water, used where it has values (else the DTM)."}}},
      {.path = "release", .presence = TablePresence::Optional,
       .doc = "Run-out scene: the released rock mass as randomly sized balls.",
       .keys = {{.name = "r_min", .type = Float, .unit = "m", .required = true, .minimum = above(0),
                 .doc = "Smallest ball radius."},
                {.name = "r_max", .type = Float, .unit = "m", .required = true, .minimum = above(0),
                 .doc = "Largest ball radius."},
                {.name = "ball_count", .type = Integer, .required = true, .minimum = above(0),
                 .doc = "Number of balls."},
                {.name = "material", .type = String, .default_value = std::string("{material[0].name}"),
                 .doc = "Name of a [[material]]; default: the first one."},
                {.name = "seed", .type = Integer, .default_value = std::int64_t{1}, .minimum = at_least(0),
                 .doc = "Seed of the random radii and placement (same seed, same balls)."},
                {.name = "settling_steps", .type = Integer, .default_value = std::int64_t{200000}, .minimum = above(0),
                 .doc = "Most steps of each settling round of the packing (under gravity with local damping); a "
                        "round that reaches it ends unsettled, and the log says 'step limit' with the kinetic energy "
                        "left."},
                {.name = "settling_safety_factor", .type = Float, .default_value = 0.2, .minimum = above(0), .maximum = at_most(1),
                 .doc = "Time step of the packing's settling, as a fraction of its critical step (its own stiff "
                        "contacts). A larger one settles the heap in fewer steps; the accuracy study's "
                        "`settling_safety_factor` knob measures what it changes."}}},
  };
}

// Named variants of the scene, run by `talus run` each in its own subdirectory
// (pipeline/config_scenarios.cpp reads them before the scene is validated).
std::vector<TableSpec> scenario_tables() {
  return {
      {.path = "scenario", .presence = TablePresence::ArrayOfTables,
       .doc = "Named variants of the scene: with one or more [[scenario]] entries `talus run` runs every "
              "scenario (in parallel processes where cores allow), each in RUN_DIR/NAME; the base scene "
              "alone is not run (add a scenario without overrides for it).",
       .keys = {{.name = "name", .type = String, .required = true,
                 .doc = "Unique name, used as the subdirectory (no '/')."},
                {.name = "overrides", .type = KeyTable,
                 .doc = "Keys to change, as with --set: { \"contact.ball_wall.friction\" = 0.6, "
                        "\"release.seed\" = 2 }; checked like the file."},
                {.name = "sweep", .type = KeyTable,
                 .doc = "Lists of values, one run per combination: { \"contact.ball_wall.friction\" = [0.4, "
                        "0.5] } runs NAME-0.4 and NAME-0.5 (values joined by '-', keys in alphabetical order)."}}},
  };
}

std::vector<std::string> cross_check_texts() {
  return {
      "scene.name is not empty and contains no '/' or '\\\\'.",
      "time.dt, when given, is at most time.duration (and below the stable limit, checked when the run starts).",
      "contact.normal and contact.tangential form a valid pair: linear + coulomb_spring, linear + none, "
      "hertz + mindlin or hertz + none.",
      "Linear law: contact.ball_ball.normal_stiffness is given unless every [[material]] sets normal_stiffness; "
      "likewise shear_stiffness when tangential = \"coulomb_spring\". contact.ball_wall.normal_stiffness "
      "(and shear_stiffness with coulomb_spring) are given when the scene has a [[wall]] or [terrain].",
      "Hertz law: every [[material]] has youngs_modulus and poisson_ratio, its own or from contact.ball_ball; "
      "contact.ball_wall.youngs_modulus and poisson_ratio are given when the scene has a [[wall]] or [terrain].",
      "[[material]] names are unique; [[wall]] names are unique.",
      "[[ball]] and [release] need at least one [[material]]; their material names one.",
      "domain.min is below domain.max on every axis.",
      "release.r_min <= release.r_max.",
      "sleep.wake_speed >= sleep.speed.",
      "Exactly one of normal_ratio and restitution in each effects.viscous_damping sub-table.",
      "[effects.water] needs a [terrain] scene with a [water] body.",
      "[[scenario]]: names, after sweep expansion, are unique and contain no '/'; sweep values are non-empty "
      "arrays; every override key is a scene key, checked like the file (errors name the override's line).",
      "Input files exist; an error names the path as written and as resolved against the config file's folder.",
      "effects.bonds: the sub-table of the chosen law ([effects.bonds.contact] or [effects.bonds.parallel]) is given "
      "and the other is absent. Without contact.normal = \"linear\", [effects.bonds.contact] gives normal_stiffness.",
      "Warnings only: an effects.bonds.release_time that is not before time.duration (no bonds are made); parameters the chosen contact laws ignore (e.g. youngs_modulus with the linear law), and a "
      "[[wall]] removal_time that is not before time.duration.",
  };
}

Schema build_schema() {
  Schema result;
  for (auto group : {general_tables(), material_and_contact_tables(), effect_tables(), bond_tables(), scene_content_tables(),
                     scenario_tables()}) {
    for (auto& table : group) result.tables.push_back(std::move(table));
  }
  result.cross_checks = cross_check_texts();
  return result;
}

}  // namespace

const Schema& scene_schema() {
  static const Schema schema = build_schema();
  return schema;
}

}  // namespace talus::pipeline::schema
