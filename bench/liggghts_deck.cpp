// A benchmark scene written as a LIGGGHTS-PUBLIC 3.8 input deck, so that the
// open peer the throughput issue measures Talus against runs the same scene on
// the same machine in the same half hour (bench/liggghts_side_by_side.sh), and
// the figures compare as ratios instead of against numbers recorded elsewhere.
//
// What is translated, and how (LIGGGHTS names in brackets):
// - balls: atom type 1, diameter, density from mass and radius, position and
//   velocity [read_data, atom_style granular]; walls: atom type 2, a mesh as
//   ASCII STL [fix mesh/surface], an axis-aligned plane as a primitive wall
//   [wall/gran primitive xplane|yplane|zplane];
// - linear normal and Coulomb shear springs [model hooke/stiffness, tangential
//   history]: the contact stiffnesses as Talus resolves them (two balls' in
//   series, a wall's as given), friction, the dashpots capped together with
//   the spring as both codes do;
// - the dashpots C = 2 beta sqrt(k m*) (paper Eq. 7): LIGGGHTS takes one
//   gamma per type pair with C = gamma m*, so gamma = 2 beta sqrt(k / m*) at the
//   scene's mean ball mass (m* = m/2 between balls, m at a wall): the same
//   restitution for the mean ball, within 20 % in C for radii 0.4-0.6 m;
// - rolling resistance by sag on walls (paper Eqs. 9-16): a constant torque
//   0.4 r c_rr N / (0.6 r - u) against the rolling spin, which is LIGGGHTS'
//   constant directional torque [rolling_friction cdt] on the wall contacts
//   with mu_r = 0.4 c_rr / (0.6 r - u) at the mean radius;
// - gravity, time step, Verlet skin (checked every step [neigh_modify delay
//   0]), the domain (balls leaving it are lost, as Talus removes them), the
//   settling and timed runs; LIGGGHTS' own atom sorting is left at its default.
// Anything else (Hertz laws, the rolling spring, planes not on an axis) is
// refused with a message naming what the deck supports.
#include "bench/scenes.hpp"

#ifndef TALUS_BENCH_WITHOUT_MESH_IO
#include "mesh/mesh_io.hpp"
#endif

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace talus::bench {

namespace {

constexpr double series(double a, double b) { return a * b / (a + b); }

// Throws unless LIGGGHTS' hooke/stiffness with tangential history is the same law.
void check_translatable(const Scene& scene, const BenchmarkOptions& options) {
  const auto refuse = [](const std::string& what) {
    throw std::invalid_argument("the LIGGGHTS deck supports the linear law with the Coulomb spring, rolling resistance by sag and "
                                "axis-aligned planes; this scene has " + what);
  };
  if (scene.contact.normal_law != "linear") refuse("the normal law '" + scene.contact.normal_law + "'");
  if (scene.contact.tangential_law != "coulomb_spring") refuse("the tangential law '" + scene.contact.tangential_law + "'");
  if (scene.contact.rolling_spring) refuse("the rolling spring");
  for (const auto& effect : scene.effects)
    if (effect->name() != "gravity" && effect->name() != "rolling_resistance") refuse("the effect '" + effect->name() + "'");
  if (!scene.contact.materials.empty()) refuse("per-material contact properties");
  if (!scene.contact.shear_damping_during_slip) refuse("no shear damping during slip");
  if (options.zero_damping_ratios) refuse("--zero-damping-ratios");
  if (scene.particles.empty()) refuse("no balls");
  for (const dem::Wall& wall : scene.walls)
    if (!wall.active || std::isfinite(wall.removal_time)) refuse("a wall removed during the run ('" + wall.name + "')");
}

struct MeanBall {
  double mass = 0, radius = 0;  // kg, m
};

MeanBall mean_ball(const dem::Particles& p) {
  MeanBall mean;
  for (std::size_t i = 0; i < p.size(); ++i) {
    mean.mass += p.mass[i];
    mean.radius += p.radius[i];
  }
  mean.mass /= static_cast<double>(p.size());
  mean.radius /= static_cast<double>(p.size());
  return mean;
}

// The box LIGGGHTS needs: the scene's domain, or else everything in it with 2 m to spare.
dem::Box deck_box(const Scene& scene) {
  if (scene.settings.domain) return *scene.settings.domain;
  const dem::Particles& p = scene.particles;
  dem::Box box{p.position[0], p.position[0]};
  const auto include = [&box](const dem::Vector3& point, double margin) {
    box.low = box.low.cwiseMin(point - dem::Vector3::Constant(margin));
    box.high = box.high.cwiseMax(point + dem::Vector3::Constant(margin));
  };
  for (std::size_t i = 0; i < p.size(); ++i) include(p.position[i], p.radius[i]);
  for (const dem::Wall& wall : scene.walls) {
    if (wall.kind == dem::Wall::Kind::plane) include(wall.plane.point, 0.0);
    else
      for (const dem::Vector3& vertex : wall.mesh->mesh().vertices) include(vertex, 0.0);
  }
  include(box.low, 2.0);
  include(box.high, 2.0);
  return box;
}

void write_data_file(const dem::Particles& p, const dem::Box& box, const std::filesystem::path& file) {
  std::FILE* out = std::fopen(file.c_str(), "w");
  if (!out) throw std::invalid_argument("cannot write the LIGGGHTS deck file " + file.string());
  std::fprintf(out, "LIGGGHTS data file written by talus bench\n\n%zu atoms\n2 atom types\n\n", p.size());
  std::fprintf(out, "%.17g %.17g xlo xhi\n%.17g %.17g ylo yhi\n%.17g %.17g zlo zhi\n\nAtoms\n\n", box.low.x(), box.high.x(), box.low.y(),
               box.high.y(), box.low.z(), box.high.z());
  for (std::size_t i = 0; i < p.size(); ++i) {  // id type diameter density x y z
    const double density = p.mass[i] / (4.0 / 3.0 * std::numbers::pi * std::pow(p.radius[i], 3));
    std::fprintf(out, "%zu 1 %.17g %.17g %.17g %.17g %.17g\n", i + 1, 2.0 * p.radius[i], density, p.position[i].x(), p.position[i].y(),
                 p.position[i].z());
  }
  std::fprintf(out, "\nVelocities\n\n");
  for (std::size_t i = 0; i < p.size(); ++i)  // id vx vy vz wx wy wz
    std::fprintf(out, "%zu %.17g %.17g %.17g %.17g %.17g %.17g\n", i + 1, p.velocity[i].x(), p.velocity[i].y(), p.velocity[i].z(),
                 p.spin[i].x(), p.spin[i].y(), p.spin[i].z());
  if (std::fclose(out) != 0) throw std::invalid_argument("cannot write the LIGGGHTS deck file " + file.string());
}

// The wall fixes' geometry words: mesh fixes (written here, with their STL files) or one primitive.
std::vector<std::string> wall_geometries(const std::vector<dem::Wall>& walls, const std::filesystem::path& directory,
                                         std::ostringstream& script) {
  std::vector<std::string> geometries;
  std::string meshes;
  int mesh_count = 0;
  for (const dem::Wall& wall : walls) {
    if (wall.kind == dem::Wall::Kind::mesh) {
#ifdef TALUS_BENCH_WITHOUT_MESH_IO
      throw std::invalid_argument("the LIGGGHTS deck's mesh walls need the STL writer, which this build leaves out");
#else
      mesh::write_ascii_stl(wall.mesh->mesh(), (directory / (wall.name + ".stl")).string(), wall.name);
      script << "fix " << wall.name << " all mesh/surface file " << wall.name << ".stl type 2\n";
      meshes += " " + wall.name;
      ++mesh_count;
#endif
      continue;
    }
    const dem::Vector3& n = wall.plane.normal;
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    if (std::abs(std::abs(n[axis]) - 1.0) > 1e-12)
      throw std::invalid_argument("the LIGGGHTS deck takes planes on the axes only; wall '" + wall.name + "' is not");
    std::ostringstream primitive;
    primitive.precision(17);
    primitive << "primitive type 2 " << "xyz"[axis] << "plane " << wall.plane.point[axis];
    geometries.push_back(primitive.str());
  }
  if (mesh_count > 0) geometries.push_back("mesh n_meshes " + std::to_string(mesh_count) + " meshes" + meshes);
  return geometries;
}

// With two ranks, which horizontal axis to cut: the one whose mid-plane parts the balls most evenly
// (LIGGGHTS cuts the box into equal slabs); the others get one rank each.
std::string decomposition(const dem::Particles& p, const dem::Box& box) {
  std::size_t best_axis = 0, best_difference = p.size() + 1;
  for (std::size_t axis = 0; axis < 2; ++axis) {
    const double middle = 0.5 * (box.low[static_cast<Eigen::Index>(axis)] + box.high[static_cast<Eigen::Index>(axis)]);
    std::size_t below = 0;
    for (std::size_t i = 0; i < p.size(); ++i) below += p.position[i][static_cast<Eigen::Index>(axis)] < middle;
    const std::size_t difference = below > p.size() - below ? 2 * below - p.size() : p.size() - 2 * below;
    if (difference < best_difference) best_difference = difference, best_axis = axis;
  }
  return best_axis == 0 ? "processors * 1 1" : "processors 1 * 1";
}

std::string pair_matrix(double ball_ball, double ball_wall) {
  std::ostringstream row;
  row.precision(17);
  row << "peratomtypepair 2 " << ball_ball << " " << ball_wall << " " << ball_wall << " " << ball_wall;
  return row.str();
}

}  // namespace

void write_liggghts_deck(const Scene& scene, const BenchmarkOptions& options, const std::filesystem::path& directory) {
  check_translatable(scene, options);
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) throw std::invalid_argument("cannot create the LIGGGHTS deck directory " + directory.string() + ": " + error.message());
  const dem::ContactSetup& c = scene.contact;
  const MeanBall mean = mean_ball(scene.particles);
  const dem::Box box = deck_box(scene);
  write_data_file(scene.particles, box, directory / "balls.data");

  const double kn_ball = series(c.ball_ball.normal_stiffness, c.ball_ball.normal_stiffness);
  const double kt_ball = series(c.ball_ball.shear_stiffness, c.ball_ball.shear_stiffness);
  const double kn_wall = c.ball_wall.normal_stiffness, kt_wall = c.ball_wall.shear_stiffness;
  const double mass_ball = 0.5 * mean.mass, mass_wall = mean.mass;  // m*, kg
  const auto gamma = [&](double ratio, double stiffness, double mass) { return c.viscous_damping ? 2.0 * ratio * std::sqrt(stiffness / mass) : 0.0; };
  // The scenes' rolling resistance by sag has bench_sag (bench_effects).
  const bool sag = std::any_of(scene.effects.begin(), scene.effects.end(), [](const auto& e) { return e->name() == "rolling_resistance"; });
  const double r = mean.radius, u = bench_sag;
  const double rolling_friction = sag ? 0.4 * std::sqrt(2.0 * r * u - u * u) / (0.6 * r - u) : 0.0;

  std::ostringstream script;
  script.precision(17);
  script << "# " << scene.description << "\n# written by talus bench --liggghts-deck; run: liggghts -in in.talus (or mpirun -np 2)\n"
         << "atom_style granular\natom_modify map array\nboundary f f f\nnewton off\ncommunicate single vel yes\nunits si\n"
         << decomposition(scene.particles, box) << "\nread_data balls.data\n"
         << "neighbor " << scene.settings.skin << " bin\nneigh_modify delay 0\n"
         << "fix m1 all property/global kn " << pair_matrix(kn_ball, kn_wall) << "\n"
         << "fix m2 all property/global kt " << pair_matrix(kt_ball, kt_wall) << "\n"
         << "fix m3 all property/global gamman "
         << pair_matrix(gamma(c.ball_ball.normal_damping_ratio, kn_ball, mass_ball), gamma(c.ball_wall.normal_damping_ratio, kn_wall, mass_wall)) << "\n"
         << "fix m4 all property/global gammat "
         << pair_matrix(gamma(c.ball_ball.shear_damping_ratio, kt_ball, mass_ball), gamma(c.ball_wall.shear_damping_ratio, kt_wall, mass_wall)) << "\n"
         << "fix m5 all property/global coefficientFriction " << pair_matrix(c.ball_ball.friction, c.ball_wall.friction) << "\n"
         << "fix m6 all property/global coefficientRollingFriction " << pair_matrix(0.0, rolling_friction) << "\n";
  const std::string limit = c.dashpot_mode == dem::NormalDashpotMode::no_tension ? " limitForce on" : "";
  const std::string model = "model hooke/stiffness tangential history";
  script << "pair_style gran " << model << limit << "\npair_coeff * *\n"
         << "timestep " << scene.settings.time_step << "\n"
         << "fix gravity all gravity " << bench_gravity << " vector 0 0 -1\n";
  const std::vector<std::string> geometries = wall_geometries(scene.walls, directory, script);
  for (std::size_t w = 0; w < geometries.size(); ++w)
    script << "fix wall" << w << " all wall/gran " << model << (sag ? " rolling_friction cdt" : "") << limit << " " << geometries[w] << "\n";
  script << "fix integrate all nve/sphere\n"
         << "compute sum all reduce sum x y z\nvariable checksum equal c_sum[1]+c_sum[2]+c_sum[3]\n"
         << "compute kinetic all ke\nvariable kinetic equal c_kinetic\n"
         << "thermo_style custom step atoms c_kinetic cpu\nthermo 10000\nthermo_modify lost ignore norm no\n";
  // The end state, printed during the last step (between runs the computes are not current).
  const long timed_steps = options.steps > 0 ? options.steps : scene.timed_steps;
  const long last_step = std::max(scene.settle_steps, 0L) + timed_steps;
  script << "fix end_state all print " << last_step << " \"end state: kinetic energy ${kinetic} J, position checksum ${checksum} m\"\n";
  if (scene.settle_steps > 0) script << "run " << scene.settle_steps << "\n";
  script << "run " << timed_steps << "\n";
  // The input is written last, under a temporary name renamed when complete: a deck without
  // in.talus is an unfinished one.
  const std::filesystem::path input = directory / "in.talus", partial = directory / "in.talus.partial";
  {
    std::ofstream file(partial);
    file << script.str();
    if (!file.flush()) throw std::invalid_argument("cannot write the LIGGGHTS deck file " + partial.string());
  }
  std::filesystem::rename(partial, input);
}

}  // namespace talus::bench
