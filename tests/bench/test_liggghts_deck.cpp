// The LIGGGHTS deck of a benchmark scene (bench/liggghts_deck.cpp) must be the
// same scene, or the side-by-side figures of bench/liggghts_side_by_side.sh
// compare different work: every ball with its diameter, density and position,
// the contact coefficients as Talus resolves them, the walls, the refusals of
// what LIGGGHTS' hooke/stiffness cannot express; and, where LIGGGHTS is
// installed, a two-ball drop onto a mesh floor that both codes must run to the
// same end state (the deck's translation of stiffness, damping, gravity, mesh
// and time step checked against Talus itself).
#include "bench/scenes.hpp"
#include "support/scratch_directory.hpp"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <string>

using namespace talus;
using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

std::string text_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// The numbers after `key` on the deck line that has it (`fix mN all property/global KEY peratomtypepair 2 a b c d`).
std::vector<double> pair_values(const std::string& deck, const std::string& key) {
  const std::size_t at = deck.find("property/global " + key + " peratomtypepair 2 ");
  REQUIRE(at != std::string::npos);
  std::istringstream line(deck.substr(at, deck.find('\n', at) - at));
  std::string word;
  for (int skip = 0; skip < 4; ++skip) line >> word;
  std::vector<double> values(4);
  for (double& v : values) line >> v;
  return values;
}

}  // namespace

TEST_CASE("LIGGGHTS deck: the slope's balls and contact coefficients are Talus's", "[bench][fast]") {
  const test::ScratchDirectory directory("liggghts-deck");
  bench::BenchmarkOptions options;
  options.scale = 0.2;
  const bench::Scene scene = bench::make_slope_scene(options, bench::RollingModel::sag_effect);
  bench::write_liggghts_deck(scene, options, directory.path());

  // Every ball, in order: diameter, density (from mass and radius) and position to 1e-12 relative.
  std::ifstream data(directory.path() / "balls.data");
  std::string line;
  std::size_t atoms = 0;
  while (std::getline(data, line) && line != "Atoms") {
    if (line.find(" atoms") != std::string::npos) atoms = std::stoul(line);
  }
  REQUIRE(atoms == scene.particles.size());
  std::getline(data, line);  // the blank line after the section name
  for (std::size_t i = 0; i < atoms; ++i) {
    REQUIRE(std::getline(data, line));
    std::istringstream fields(line);
    std::size_t id = 0;
    int type = 0;
    double diameter = 0, density = 0, x = 0, y = 0, z = 0;
    fields >> id >> type >> diameter >> density >> x >> y >> z;
    REQUIRE(id == i + 1);
    REQUIRE(type == 1);
    REQUIRE_THAT(diameter, WithinRel(2.0 * scene.particles.radius[i], 1e-12));
    REQUIRE_THAT(density, WithinRel(2650.0, 1e-12));
    REQUIRE((dem::Vector3(x, y, z) - scene.particles.position[i]).norm() < 1e-12 * scene.particles.position[i].norm());
  }

  const std::string deck = text_of(directory.path() / "in.talus");
  // Contact stiffnesses: two balls of 1e9 / 8e8 N/m in series, the walls' 5e8 / 4e8 N/m.
  const auto kn = pair_values(deck, "kn"), kt = pair_values(deck, "kt");
  REQUIRE_THAT(kn[0], WithinRel(5e8, 1e-12));
  REQUIRE_THAT(kn[1], WithinRel(5e8, 1e-12));
  REQUIRE_THAT(kt[0], WithinRel(4e8, 1e-12));
  REQUIRE_THAT(kt[3], WithinRel(4e8, 1e-12));
  // The dashpot C = 2 beta sqrt(k m*) (paper Eq. 7) as LIGGGHTS' gamma m*: 2 beta sqrt(k / m*) at the mean mass.
  double mean_mass = 0;
  for (double m : scene.particles.mass) mean_mass += m / static_cast<double>(scene.particles.size());
  const double beta = dem::damping_ratio_from_restitution(0.5);
  const auto gamman = pair_values(deck, "gamman");
  REQUIRE_THAT(gamman[0], WithinRel(2.0 * beta * std::sqrt(5e8 / (0.5 * mean_mass)), 1e-12));
  REQUIRE_THAT(gamman[1], WithinRel(2.0 * beta * std::sqrt(5e8 / mean_mass), 1e-12));
  // Rolling resistance by sag u at the mean radius: mu_r = 0.4 c_rr / (0.6 r - u), on walls only.
  double mean_radius = 0;
  for (double r : scene.particles.radius) mean_radius += r / static_cast<double>(scene.particles.size());
  const double u = bench::bench_sag, c_rr = std::sqrt(2.0 * mean_radius * u - u * u);
  const auto rolling = pair_values(deck, "coefficientRollingFriction");
  REQUIRE(rolling[0] == 0.0);
  REQUIRE_THAT(rolling[1], WithinRel(0.4 * c_rr / (0.6 * mean_radius - u), 1e-12));
  REQUIRE_THAT(deck, ContainsSubstring("timestep 0.0001") && ContainsSubstring("neighbor 0.1") &&
                         ContainsSubstring("mesh n_meshes 2 meshes slope runout") && ContainsSubstring("rolling_friction cdt") &&
                         ContainsSubstring("run 20000"));
  REQUIRE(std::filesystem::exists(directory.path() / "slope.stl"));
  REQUIRE(std::filesystem::exists(directory.path() / "runout.stl"));
}

TEST_CASE("LIGGGHTS deck: the pile's planes become primitive walls and its settling a run of its own", "[bench][fast]") {
  const test::ScratchDirectory directory("liggghts-deck");
  bench::BenchmarkOptions options;
  options.scale = 0.1;
  const bench::Scene scene = bench::make_pile_scene(options, bench::RollingModel::sag_effect);
  bench::write_liggghts_deck(scene, options, directory.path());
  const std::string deck = text_of(directory.path() / "in.talus");
  // The five planes, each at its coordinate to rounding: the floor at z = 0, the sides at 0 and 25 sqrt(0.1) m.
  std::vector<std::pair<char, double>> planes;
  for (std::size_t at = deck.find("primitive type 2 "); at != std::string::npos; at = deck.find("primitive type 2 ", at + 1)) {
    std::istringstream words(deck.substr(at + std::string("primitive type 2 ").size()));
    std::string kind;
    double coordinate = -1;
    words >> kind >> coordinate;
    planes.emplace_back(kind[0], coordinate);
  }
  const double side = 25.0 * std::sqrt(0.1);
  const std::vector<std::pair<char, double>> expected{{'z', 0.0}, {'x', 0.0}, {'x', side}, {'y', 0.0}, {'y', side}};
  REQUIRE(planes.size() == expected.size());
  for (std::size_t k = 0; k < planes.size(); ++k) {
    REQUIRE(planes[k].first == expected[k].first);
    REQUIRE_THAT(planes[k].second, WithinAbs(expected[k].second, 1e-14));
  }
  REQUIRE_THAT(deck, ContainsSubstring("run 40000\nrun 20000"));
}

TEST_CASE("LIGGGHTS deck: what hooke/stiffness cannot express and a directory it cannot make are refused by name", "[bench][fast]") {
  const test::ScratchDirectory directory("liggghts-deck");
  bench::BenchmarkOptions hertz;
  hertz.scale = 0.05;
  hertz.contact_law = "hertz";
  REQUIRE_THROWS_WITH(bench::write_liggghts_deck(bench::make_pile_scene(hertz, bench::RollingModel::sag_effect), hertz, directory.path()),
                      ContainsSubstring("the normal law 'hertz'") && ContainsSubstring("supports the linear law"));
  bench::BenchmarkOptions spring;
  spring.scale = 0.05;
  REQUIRE_THROWS_WITH(bench::write_liggghts_deck(bench::make_pile_scene(spring, bench::RollingModel::rolling_spring), spring, directory.path()),
                      ContainsSubstring("the rolling spring"));
  // A directory that cannot be made (under a regular file) is named.
  const std::filesystem::path file = directory.write("a_file", "x"), below = file / "deck";
  REQUIRE_THROWS_WITH(bench::write_liggghts_deck(bench::make_pile_scene(spring, bench::RollingModel::sag_effect), spring, below),
                      ContainsSubstring("cannot create the LIGGGHTS deck directory " + below.string()));
}

namespace {

// Two like balls, one above the other, dropped onto the flat run-out mesh of the slope scene:
// they bounce on it and on each other (restitution 0.5), straight up and down.
bench::Scene two_ball_drop() {
  bench::BenchmarkOptions options;
  bench::Scene scene;
  scene.contact = bench::bench_contact_setup(options, bench::RollingModel::sag_effect);
  scene.effects = bench::bench_effects(options, bench::RollingModel::sag_effect);
  scene.walls.push_back(dem::make_mesh_wall("floor", bench::runout_mesh()));
  for (const double z : {1.0, 3.5}) {
    dem::BallDefinition ball;
    ball.position = dem::Vector3(200.0, 50.0, z);
    ball.radius = 0.5;
    scene.particles.add(ball);
  }
  scene.settings.time_step = 1e-4;
  scene.timed_steps = 15000;  // 1.5 s: several impacts of both kinds
  scene.description = "two balls dropped onto a mesh floor";
  return scene;
}

}  // namespace

TEST_CASE("LIGGGHTS deck: LIGGGHTS runs a two-ball drop onto a mesh to Talus's end state", "[bench][fast]") {
  if (std::system("command -v liggghts > /dev/null 2>&1") != 0) SKIP("LIGGGHTS is not installed (scripts/install-deps.sh --with-liggghts)");
  const test::ScratchDirectory directory("liggghts-run");
  bench::BenchmarkOptions options;
  bench::write_liggghts_deck(two_ball_drop(), options, directory.path());
  const std::string command = "cd '" + directory.path().string() +
                              "' && OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 liggghts -in in.talus -log none > out.txt 2>&1";
  REQUIRE(std::system(command.c_str()) == 0);
  const std::string out = text_of(directory.path() / "out.txt");
  const std::size_t at = out.find("end state: kinetic energy ");
  REQUIRE(at != std::string::npos);
  std::istringstream end(out.substr(at + std::string("end state: kinetic energy ").size()));
  double liggghts_energy = 0, liggghts_checksum = 0;
  std::string unit, position, checksum;
  end >> liggghts_energy >> unit >> position >> checksum >> liggghts_checksum;

  const bench::TimedRun talus = bench::time_scene(two_ball_drop(), options);
  // The same law, masses, gravity and velocity Verlet: the end states agree to rounding, far inside
  // the 1e-6 m and 1e-6 relative asked here (a dashpot off by the mean-mass rule, a stiffness not in
  // series or a time step lost would move them by centimetres).
  INFO(std::setprecision(15) << "Talus: " << talus.kinetic_energy << " J, " << talus.position_checksum << " m; LIGGGHTS: " << liggghts_energy << " J, "
                 << liggghts_checksum << " m");
  REQUIRE_THAT(liggghts_checksum, WithinAbs(talus.position_checksum, 1e-6));
  REQUIRE_THAT(liggghts_energy, WithinRel(talus.kinetic_energy, 1e-6) || WithinAbs(talus.kinetic_energy, 1e-6));
}
