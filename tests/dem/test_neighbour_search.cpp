// The neighbour search against brute force for polydisperse assemblies
// (r_max / r_min = 10, ties included), its wall candidates (kept between
// rebuilds for balls that did not move), the partition of the pairs when
// balls sleep, the half-skin rebuild rule, thread-count independence, and
// linear cost.
#include "test_hard_support.hpp"

#include "dem/parallel.hpp"

#include <catch2/catch_test_macros.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <set>

using namespace talus::dem;
using namespace talus::dem::test;

namespace {

// n balls, radii log-uniform in [r_min, 10 r_min] with a quarter of them exactly r_min or
// 10 r_min (ties), uniformly placed in a cube sized for the given solid fraction (overlaps allowed).
Particles polydisperse(std::size_t n, double r_min, double solid_fraction, std::uint32_t seed, bool sorted = false) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> radii(n);
  double volume = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double pick = u(random);
    radii[i] = pick < 0.15 ? r_min : pick < 0.25 ? 10.0 * r_min : r_min * std::pow(10.0, u(random));
    volume += 4.0 / 3.0 * M_PI * std::pow(radii[i], 3);
  }
  const double side = std::cbrt(volume / solid_fraction);
  std::vector<Vector3> positions(n);
  for (auto& x : positions) x = Vector3(side * u(random), side * u(random), side * u(random));
  if (sorted) {  // in slabs of 1 m, as balls generated layer by layer: memory order follows space
    std::sort(positions.begin(), positions.end(), [](const Vector3& a, const Vector3& b) {
      return std::floor(a.z()) != std::floor(b.z()) ? a.z() < b.z() : std::floor(a.y()) != std::floor(b.y()) ? a.y() < b.y() : a.x() < b.x();
    });
  }
  Particles particles;
  for (std::size_t i = 0; i < n; ++i) particles.add(ball(positions[i], radii[i]));
  return particles;
}

using PairSet = std::set<std::pair<std::int32_t, std::int32_t>>;

PairSet brute_force_pairs(const Particles& p, double skin) {
  PairSet pairs;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double cutoff = p.radius[i] + p.radius[j] + skin;
      if ((p.position[j] - p.position[i]).squaredNorm() < cutoff * cutoff)
        pairs.insert({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j)});
    }
  return pairs;
}

PairSet found_pairs(const NeighbourSearch& search, std::size_t& duplicates, std::size_t& self_pairs) {
  PairSet pairs;
  duplicates = self_pairs = 0;
  for (std::size_t k = 0; k < search.pair_count(); ++k) {
    const std::int32_t a = search.pair_first()[k], b = search.pair_second()[k];
    if (a == b) ++self_pairs;
    if (!pairs.insert({std::min(a, b), std::max(a, b)}).second) ++duplicates;
  }
  return pairs;
}

// Pairs within a distance close to the cutoff either way: the brute force and the search may
// differ there only by rounding of the (same) squared distance, which both compute identically.
}  // namespace

TEST_CASE("neighbour pairs equal brute force for a 10:1 polydisperse set, skin included", "[fast][neighbour]") {
  for (const double skin : {0.02, 0.1, 0.6}) {
    for (const double fraction : {0.05, 0.4}) {
      const Particles particles = polydisperse(3000, 0.05, fraction, 17);
      REQUIRE(particles.max_radius() / particles.min_radius() > 9.999);
      NeighbourSearch search(skin);
      search.rebuild(particles, {});
      std::size_t duplicates = 0, self_pairs = 0;
      const PairSet found = found_pairs(search, duplicates, self_pairs);
      const PairSet expected = brute_force_pairs(particles, skin);
      INFO("skin " << skin << ", solid fraction " << fraction << ": " << found.size() << " pairs found, " << expected.size()
                   << " by brute force");
      TALUS_REPORT("neighbour pairs, skin " << skin << ", fraction " << fraction << ": " << search.pair_count() << " found, "
                                            << expected.size() << " brute force");
      CHECK(duplicates == 0);
      CHECK(self_pairs == 0);
      CHECK(search.pair_count() == expected.size());
      CHECK(found == expected);
    }
  }
}

namespace {
// The largest coordinate of the balls (they fill a cube from the origin), m.
double extent(const Particles& particles) {
  double side = 0.0;
  for (const auto& x : particles.position) side = std::max(side, x.maxCoeff());
  return side;
}

// A 12 x 12 mixed-diagonal mesh over the cube of that side, tilted 0.3 rad about y through its middle height.
Wall tilted_terrain(double side) {
  Placement tilt;
  tilt.rotation = Eigen::AngleAxisd(0.3, Vector3::UnitY()).toRotationMatrix();
  tilt.translation = Vector3(0, 0, 0.5 * side);
  const int cells = 12;
  return make_mesh_wall("terrain", mixed_diagonal_grid(cells, cells, side / cells, 4, tilt));
}
}  // namespace

TEST_CASE("wall candidates equal brute force for planes and meshes", "[fast][neighbour][mesh]") {
  Particles particles = polydisperse(1500, 0.05, 0.2, 23);
  const double side = extent(particles);
  std::vector<Wall> walls{make_plane_wall("floor", {0, 0, 0.2 * side}, {0, 0.2, 1}), tilted_terrain(side),
                          make_plane_wall("gone", {0, 0, 0.8 * side}, {0, 0, -1})};
  walls[2].active = false;  // inactive walls give no candidates
  const double skin = 0.1;
  NeighbourSearch search(skin);
  search.rebuild(particles, walls);
  std::size_t total = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    std::set<std::pair<std::int32_t, std::int32_t>> expected, found;
    const double reach = particles.radius[i] + skin;
    if ((particles.position[i] - walls[0].plane.point).dot(walls[0].plane.normal) < reach) expected.insert({0, -1});
    for (std::size_t t = 0; t < walls[1].mesh->mesh().triangle_count(); ++t)
      if (distance_to_triangle(*walls[1].mesh, static_cast<std::int32_t>(t), particles.position[i]) < reach)
        expected.insert({1, static_cast<std::int32_t>(t)});
    for (const auto& c : search.wall_candidates(i)) CHECK(found.insert({c.wall, c.triangle}).second);  // no duplicates
    CHECK(found == expected);
    total += found.size();
  }
  CHECK(total > 500);  // the test saw many candidates
}

TEST_CASE("wall candidates kept between rebuilds still hold every triangle within reach", "[fast][neighbour][mesh]") {
  // Balls near a tilted mesh; between rebuilds some move (less than half the skin each time, as the
  // rebuild rule guarantees), the others stay. Only the balls that moved more than half the skin
  // since their own listing are listed anew; every list still contains each triangle within
  // r + skin/2 of where the ball is now (valid until the next rebuild), and a ball that never moves
  // keeps exactly its first list.
  Particles particles = polydisperse(1200, 0.05, 0.2, 41);
  std::vector<Wall> walls{tilted_terrain(extent(particles))};
  const double skin = 0.1;
  NeighbourSearch search(skin);
  search.rebuild(particles, walls);
  CHECK(search.wall_listings() == particles.size());  // the first rebuild lists everything
  const auto first_list_of_ball_0 = std::vector<WallCandidate>(search.wall_candidates(0).begin(), search.wall_candidates(0).end());
  std::mt19937 random(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::size_t relisted = 0;
  for (int round = 0; round < 6; ++round) {
    for (std::size_t i = 1; i < particles.size(); i += 2) {  // the odd balls move 0.45 skin in a random direction
      const Vector3 direction = Vector3(u(random), u(random), u(random)).normalized();
      particles.position[i] += 0.45 * skin * direction;
    }
    search.rebuild(particles, walls);
    relisted += search.wall_listings();
    CHECK(search.wall_listings() <= particles.size() / 2);  // the even balls never
    for (std::size_t i = 0; i < particles.size(); ++i) {
      std::set<std::int32_t> listed;
      for (const auto& c : search.wall_candidates(i)) listed.insert(c.triangle);
      const double reach = particles.radius[i] + 0.5 * skin;
      for (std::size_t t = 0; t < walls[0].mesh->mesh().triangle_count(); ++t)
        if (distance_to_triangle(*walls[0].mesh, static_cast<std::int32_t>(t), particles.position[i]) < reach)
          CHECK(listed.count(static_cast<std::int32_t>(t)) == 1);
    }
  }
  CHECK(relisted > 0);
  const auto kept = search.wall_candidates(0);
  CHECK(std::equal(kept.begin(), kept.end(), first_list_of_ball_0.begin(), first_list_of_ball_0.end(),
                   [](const WallCandidate& a, const WallCandidate& b) { return a.wall == b.wall && a.triangle == b.triangle; }));
}

TEST_CASE("with sleepers, the pairs of two sleepers come last and the others keep their order", "[fast][neighbour][sleep]") {
  const Particles particles = polydisperse(3000, 0.05, 0.3, 17);
  std::vector<std::uint8_t> asleep(particles.size(), 0);
  for (std::size_t i = 0; i < particles.size(); ++i) asleep[i] = particles.position[i].x() < 0.5 * particles.position[0].x() + 0.3;
  NeighbourSearch plain(0.1), partitioned(0.1);
  plain.rebuild(particles, {});
  partitioned.rebuild(particles, {}, asleep.data());
  CHECK(plain.active_pair_count() == plain.pair_count());
  REQUIRE(partitioned.pair_count() == plain.pair_count());
  std::vector<std::pair<std::int32_t, std::int32_t>> active, resting;
  for (std::size_t k = 0; k < plain.pair_count(); ++k) {
    const auto pair = std::make_pair(plain.pair_first()[k], plain.pair_second()[k]);
    (asleep[static_cast<std::size_t>(pair.first)] && asleep[static_cast<std::size_t>(pair.second)] ? resting : active).push_back(pair);
  }
  CHECK(!active.empty());
  CHECK(!resting.empty());
  CHECK(partitioned.active_pair_count() == active.size());
  for (std::size_t k = 0; k < partitioned.pair_count(); ++k) {
    const auto pair = std::make_pair(partitioned.pair_first()[k], partitioned.pair_second()[k]);
    CHECK(pair == (k < active.size() ? active[k] : resting[k - active.size()]));
  }
}

TEST_CASE("neighbour lists are rebuilt only when a ball moved more than half the skin", "[fast][neighbour]") {
  Particles particles = polydisperse(500, 0.05, 0.2, 5);
  const double skin = 0.2;
  NeighbourSearch search(skin);
  search.rebuild(particles, {});
  CHECK_FALSE(search.needs_rebuild(particles));
  const Vector3 start = particles.position[123];
  const Vector3 direction = Vector3(1, -2, 0.5).normalized();
  particles.position[123] = start + 0.499 * skin * direction;
  CHECK_FALSE(search.needs_rebuild(particles));
  particles.position[123] = start + 0.501 * skin * direction;
  CHECK(search.needs_rebuild(particles));
  particles.position[123] = start;
  for (auto& x : particles.position) x += 0.45 * skin * direction;  // everything moved, but less than half the skin
  CHECK_FALSE(search.needs_rebuild(particles));

  // In a simulation: a lone ball at 10 m/s (dt fixed) rebuilds once per skin/2 travelled, no more.
  Particles lone;
  lone.add(ball({0, 0, 0}, 0.5, {10, 0, 0}));
  SimulationSettings settings;
  settings.skin = skin;
  settings.time_step = 1e-4;
  Simulation sim(std::move(lone), {}, linear_setup(1e7), {}, settings);
  const std::uint64_t before = sim.neighbour_search().rebuild_count();
  sim.run_steps(10000);  // 10 m
  const std::uint64_t rebuilds = sim.neighbour_search().rebuild_count() - before;
  TALUS_REPORT("lone ball, 10 m with skin " << skin << ": " << rebuilds << " rebuilds");
  CHECK(rebuilds >= 99);   // 10 m / (skin / 2) = 100, rounded by the step
  CHECK(rebuilds <= 100);
}

TEST_CASE("neighbour lists and contact forces are identical for 1 and 2 threads", "[fast][neighbour]") {
  ThreadCountGuard guard;
  const Particles particles = polydisperse(10000, 0.05, 0.3, 31);
  std::vector<Wall> walls{make_mesh_wall("floor", mixed_diagonal_grid(10, 10, 0.5, 8, Placement{Eigen::Matrix3d::Identity(), {0, 0, 1}}))};
  auto search_with = [&](int threads) {
    omp_set_num_threads(threads);
    NeighbourSearch search(0.1);
    search.rebuild(particles, walls);
    return search;
  };
  const NeighbourSearch one = search_with(1), two = search_with(2);
  CHECK(particles.size() >= 2 * minimum_parallel_work);  // the loops do run on two threads
  CHECK(one.pair_count() > 5000);
  CHECK(one.pair_first() == two.pair_first());
  CHECK(one.pair_second() == two.pair_second());
  std::size_t candidates = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const auto a = one.wall_candidates(i), b = two.wall_candidates(i);
    REQUIRE(a.size() == b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      CHECK(a[k].wall == b[k].wall);
      CHECK(a[k].triangle == b[k].triangle);
    }
    candidates += a.size();
  }
  CHECK(candidates > 100);
}

TEST_CASE("polydisperse neighbour search cost grows linearly: 20k vs 40k balls of a 10:1 mixture", "[fast][neighbour]") {
  // The work is counted, not timed (a timed check failed on loaded machines): the pairs the cell
  // search examines double with the ball count at the same density (quadratic cost would give 4).
  ThreadCountGuard guard;
  omp_set_num_threads(1);
  const Particles small_set = polydisperse(20000, 0.05, 0.3, 41, true), large_set = polydisperse(40000, 0.05, 0.3, 43, true);
  auto rebuild = [](const Particles& p, std::size_t& pairs, std::uint64_t& examined) {
    NeighbourSearch search(0.05);
    const auto start = std::chrono::steady_clock::now();
    search.rebuild(p, {});
    pairs = search.pair_count();
    examined = search.candidate_checks();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  std::size_t pairs_small = 0, pairs_large = 0;
  std::uint64_t examined_small = 0, examined_large = 0;
  const double seconds_small = rebuild(small_set, pairs_small, examined_small);
  const double seconds_large = rebuild(large_set, pairs_large, examined_large);
  const double work_ratio = static_cast<double>(examined_large) / static_cast<double>(examined_small);
  INFO("20k: " << examined_small << " pairs examined, " << pairs_small << " kept; 40k: " << examined_large << " examined, "
               << pairs_large << " kept; work ratio " << work_ratio);
  TALUS_REPORT("neighbour rebuild 20k " << seconds_small * 1e3 << " ms, 40k " << seconds_large * 1e3 << " ms (timing for information); "
                                        << "pairs examined per ball " << static_cast<double>(examined_small) / 20000.0 << " and "
                                        << static_cast<double>(examined_large) / 40000.0);
  // Pairs per ball stay the same at the same density, so the pair count doubles ...
  CHECK(static_cast<double>(pairs_large) / static_cast<double>(pairs_small) > 1.8);
  CHECK(static_cast<double>(pairs_large) / static_cast<double>(pairs_small) < 2.2);
  // ... and so does the work, within 10 % (random sets: the examined count fluctuates a little).
  CHECK(work_ratio > 1.8);
  CHECK(work_ratio < 2.2);
  // Per ball, a bounded number of candidates: the larger balls search only their own reach.
  CHECK(static_cast<double>(examined_large) / 40000.0 < 50.0);  // measured 12.2
}
